"""
``learn``: the next ILC feedforward profile from a recorded trial (seed eq. (4)).

Between inspection runs: record the run, ``learn`` from its bag, fly the next run with the
profile it writes. Runs anywhere (no ROS needed) and as ``ros2 run ilc_learner learn``.
"""

from __future__ import annotations

import argparse
from datetime import datetime, timezone
from pathlib import Path
import sys
import time

from ilc_learner.metrics import DEFAULT_WINDOW, trial_metrics
from ilc_learner.trial import BagError, read_trial, Trial
from ilc_learner.update import DEFAULT_GAIN, DEFAULT_LEAD_S, next_feedforward, Q_FILTERS, QFilter
from larc_common import topics
from larc_common.files import OutputExistsError
from larc_common.params import load_parameters, ParameterError
from larc_guidance.config import build_trajectory, GUIDANCE_NODE, GUIDANCE_SCHEMA
from larc_guidance.profile import (
    FeedforwardProfile,
    load_profile,
    ProfileError,
    ProfileMetadata,
    save_profile,
)
from larc_guidance.trajectory import Trajectory, TrajectoryError
import numpy as np

REFERENCE_TOLERANCE_M = 1e-3
FEEDFORWARD_TOLERANCE_M = 1e-4


class LearnError(ValueError):
    """The inputs do not fit together; the message says what to change."""


def check_trial(trial: Trial, trajectory: Trajectory, previous: FeedforwardProfile | None,
                *, coverage_slack: float) -> None:
    """Refuse a trial that is too short, flew another route, or another feedforward."""
    if trial.t[0] < 0.0 or trial.t[-1] > trajectory.duration:
        outside = float(trial.t[0] if trial.t[0] < 0.0 else trial.t[-1])
        raise LearnError(f'{trial.source}: {topics.REFERENCE.name} reaches trial time '
                         f'{outside:.2f} s, outside the route [0, {trajectory.duration:.2f}] s '
                         f'of trajectory {trajectory.trajectory_id}: learn with the guidance '
                         'configuration the trial was flown with')
    if trial.t[0] > coverage_slack or trial.t[-1] < trajectory.duration - coverage_slack:
        raise LearnError(f'{trial.source} covers trial time {trial.t[0]:.2f}-'
                         f'{trial.t[-1]:.2f} s, but the route lasts {trajectory.duration:.2f}'
                         ' s; learn only from complete trials')
    picks = np.linspace(0, trial.t.size - 1, 25).astype(int)
    expected = np.array([trajectory.sample(float(trial.t[k])).position for k in picks])
    deviation = float(np.max(np.abs(expected - trial.reference_position[picks])))
    if deviation > REFERENCE_TOLERANCE_M:
        raise LearnError(f'the reference in {trial.source} does not follow trajectory '
                         f'{trajectory.trajectory_id} (up to {deviation:.3f} m apart): learn '
                         'with the guidance configuration the trial was flown with')
    if not trial.has_feedforward:
        return
    applied = (np.zeros_like(trial.feedforward) if previous is None else np.column_stack(
        [np.interp(trial.t, previous.times, previous.offsets[:, k], left=0.0, right=0.0)
         for k in range(3)]))
    mismatch = float(np.max(np.abs(applied - trial.feedforward)))
    if mismatch > FEEDFORWARD_TOLERANCE_M:
        hint = ('pass the profile it was flown with as --previous' if previous is None
                else 'the --previous profile is not the one this trial was flown with')
        raise LearnError(f'{trial.source} was flown with a different feedforward (up to '
                         f'{mismatch:.4f} m apart): {hint}')


def learn(bag: Path, out: Path, *, previous_path: Path | None, config: Path | None,
          gain: float, q_filter: QFilter, dt: float, force: bool,
          lead: float = DEFAULT_LEAD_S, window: tuple[float, float] = DEFAULT_WINDOW
          ) -> tuple[FeedforwardProfile, dict[str, float]]:
    """Learn the next profile from ``bag`` and write it to ``out``; return it and metrics."""
    if out.exists() and not force:
        raise OutputExistsError(f'{out} exists; pass --force to overwrite it or choose '
                                'another --out')
    trajectory = build_trajectory(load_parameters(GUIDANCE_SCHEMA, config, GUIDANCE_NODE))
    previous = None
    if previous_path is not None:
        previous = load_profile(previous_path)
        previous.require_trajectory(trajectory.trajectory_id, source=str(previous_path))
    trial = read_trial(bag, duration=trajectory.duration)
    check_trial(trial, trajectory, previous, coverage_slack=max(0.05, 5.0 * dt))
    metrics = trial_metrics(trial, window) if trial.t[-1] >= window[0] else {}
    times, offsets = next_feedforward(trial, previous, duration=trajectory.duration,
                                      gain=gain, q_filter=q_filter, dt=dt, lead=lead)
    path_mae = np.mean(np.abs(trial.path_error), axis=0)
    recorded = {'path_mae_along': float(path_mae[0]), 'path_mae_cross': float(path_mae[1]),
                'path_mae_normal': float(path_mae[2])}
    for kind in ('mae', 'mse'):
        for name, value in metrics.get(kind, {}).items():
            recorded[f'{kind}_{name}'] = value
    profile = FeedforwardProfile(times, offsets, ProfileMetadata(
        iteration=1 if previous is None else previous.metadata.iteration + 1,
        trajectory_id=trajectory.trajectory_id, source_bag=str(bag), learning_gain=gain,
        learning_lead=lead, q_filter=q_filter.describe(),
        created=datetime.now(timezone.utc).isoformat(timespec='seconds'),
        metrics=recorded))
    save_profile(out, profile, overwrite=force)
    return profile, recorded


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser (every option documented in --help)."""
    parser = argparse.ArgumentParser(
        prog='learn', description=__doc__.split('\n\n')[0],
        epilog='Exit status: 0 on success, 1 when an input is unusable (nothing is written), '
               '2 on bad options.',
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('bag', type=Path,
                        help='rosbag2 directory of the trial (MCAP or sqlite3) with '
                             '/auv/odometry and /auv/reference')
    parser.add_argument('--out', type=Path, required=True,
                        help='profile file to write (never overwritten without --force)')
    parser.add_argument('--previous', type=Path, default=None,
                        help='profile the trial was flown with; omit for iteration 0 (ARC)')
    parser.add_argument('--config', type=Path, default=None,
                        help='guidance parameter file the trial was flown with (for the '
                             "route); default: the seed's route")
    parser.add_argument('--gain', type=float, default=DEFAULT_GAIN,
                        help='learning gain L_s of eq. (4) (the seed prints 0.35; see '
                             'ilc_learner.update)')
    parser.add_argument('--lead', type=float, default=DEFAULT_LEAD_S,
                        help='phase lead of the learning function L(s) = L_s e^(s lead) [s]; '
                             '0 is the plain P-type law of eq. (4)')
    parser.add_argument('--q-filter', choices=Q_FILTERS, default='unity',
                        help="unity: the seed's pole with unit DC gain; seed: "
                             'Q(s) = 1/(0.8 s + 11) as printed (DC gain 1/11)')
    parser.add_argument('--dt', type=float, default=0.01,
                        help='time step of the profile grid [s]')
    parser.add_argument('--force', action='store_true', help='overwrite --out if it exists')
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not (0.0 < args.gain <= 2.0):
        parser.error(f'--gain must be in (0, 2], got {args.gain}')
    if not (0.0 <= args.lead <= 10.0):
        parser.error(f'--lead must be in [0, 10] s, got {args.lead}')
    if not (0.0 < args.dt <= 1.0):
        parser.error(f'--dt must be in (0, 1] s, got {args.dt}')
    start = time.perf_counter()
    try:
        profile, metrics = learn(args.bag, args.out, previous_path=args.previous,
                                 config=args.config, gain=args.gain,
                                 q_filter=QFilter(args.q_filter), dt=args.dt,
                                 force=args.force, lead=args.lead)
    except (BagError, LearnError, ProfileError, ParameterError, TrajectoryError,
            OutputExistsError) as exc:
        print(f'learn: {exc}', file=sys.stderr)
        return 1
    print(f'learned iteration {profile.metadata.iteration} from {args.bag} in '
          f'{time.perf_counter() - start:.2f} s: path MAE along/cross/normal '
          + '/'.join(f'{metrics[key]:.4f}' for key in ('path_mae_along', 'path_mae_cross',
                                                       'path_mae_normal')) + ' m')
    print(f'wrote {args.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
