"""
One learning iteration: a recorded trial in, the next ILC feedforward profile out (seed eq. (4)).

:func:`learn_from_trial` checks that the trial flew the route with the previous profile and
computes the update (:func:`ilc_learner.update.next_feedforward`) into a profile with the
trial's metrics, in memory; :func:`learn` does it from a bag to a profile file. No ROS
needed; ``learn`` (:mod:`ilc_learner.cli`) is its command line.
"""

from __future__ import annotations

from datetime import datetime, timezone
from pathlib import Path

from ilc_learner.metrics import DEFAULT_WINDOW, trial_metrics
from ilc_learner.trial import CONTRACT_TOPICS, read_trial, Trial, TrialTopics
from ilc_learner.update import DEFAULT_LEAD_S, next_feedforward, QFilter
from larc_common import topics
from larc_common.errors import UserError
from larc_common.files import check_output_file
from larc_common.params import load_parameters
from larc_guidance.config import build_trajectory, GUIDANCE_NODE, GUIDANCE_SCHEMA
from larc_guidance.profile import FeedforwardProfile, load_profile, ProfileMetadata, save_profile
from larc_guidance.trajectory import Trajectory
import numpy as np

REFERENCE_TOLERANCE_M = 1e-3
"""Largest distance [m] between the recorded reference and the route for the same route."""
FEEDFORWARD_TOLERANCE_M = 1e-4
"""Largest difference [m] between the recorded and the previous profile's feedforward."""


class LearnError(UserError, ValueError):
    """The inputs do not fit together; the message says what to change."""


def check_trial(trial: Trial, trajectory: Trajectory, previous: FeedforwardProfile | None,
                *, coverage_slack: float) -> None:
    """
    Refuse a trial that is too short, flew another route, or another feedforward.

    ``coverage_slack`` [s] is how far from the route's start and end the trial may begin and
    end.

    Raises
    ------
    LearnError
        With what to change (the guidance configuration, ``--previous``, a complete trial).

    """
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


PROFILE_TABLE_FORMAT = '%.9g'
"""How :func:`larc_guidance.profile.save_profile` writes the profile table's numbers."""


def as_saved(values: np.ndarray) -> np.ndarray:
    """
    Return ``values`` as a profile file holds them: written as ``%.9g``, read back.

    A profile learned in memory and flown in the next trial then flies as the file that
    :func:`learn` writes and the next trial loads: a campaign without files gives the
    numbers of one with them, bit for bit.
    """
    held = [float(PROFILE_TABLE_FORMAT % value) for value in np.asarray(values).ravel()]
    return np.array(held).reshape(np.shape(values))


def learn_from_trial(trial: Trial, trajectory: Trajectory, previous: FeedforwardProfile | None,
                     *, gain: float, q_filter: QFilter, dt: float, lead: float = DEFAULT_LEAD_S,
                     window: tuple[float, float] = DEFAULT_WINDOW, source_bag: str | None = None
                     ) -> tuple[FeedforwardProfile, dict[str, float]]:
    """
    Learn the next profile from ``trial`` and return it with its metrics; nothing is written.

    Parameters
    ----------
    trial
        The trial (:func:`ilc_learner.trial.read_trial`, or collected by the embedded
        runner).
    trajectory
        The route the trial was flown on.
    previous
        The profile the trial was flown with, or None for iteration 0.
    gain, q_filter, lead
        Learning gain ``L_s``, Q-filter and phase lead [s] of eq. (4)
        (:func:`ilc_learner.update.next_feedforward`).
    dt
        Time step of the profile grid [s].
    window
        Trial time [s] over which the recorded Table 3 metrics are computed.
    source_bag
        What the profile's metadata names as its source; None: ``trial.source``.

    Returns
    -------
    tuple
        The profile, its times and offsets as its file holds them (:func:`as_saved`), and
        the metrics recorded in it by name (path MAE [m], and the ``mae_*`` / ``mse_*`` of
        the window when the trial reaches it).

    Raises
    ------
    LearnError
        For a trial that is incomplete, flew another route or another feedforward
        (:func:`check_trial`).
    larc_guidance.profile.ProfileError
        If ``previous`` was learned on another route.

    """
    if previous is not None:
        previous.require_trajectory(trajectory.trajectory_id,
                                    source=f'the previous profile (iteration '
                                           f'{previous.metadata.iteration})')
    # Odometry slower than the references starts up to a period after the first one and
    # ends up to a period before the route's end: 1.5 periods allow half a period of jitter.
    period = float(np.median(np.diff(trial.t)))
    check_trial(trial, trajectory, previous, coverage_slack=max(0.05, 5.0 * dt, 1.5 * period))
    metrics = trial_metrics(trial, window) if trial.t[-1] >= window[0] else {}
    times, offsets = next_feedforward(trial, previous, duration=trajectory.duration,
                                      gain=gain, q_filter=q_filter, dt=dt, lead=lead)
    path_mae = np.mean(np.abs(trial.path_error), axis=0)
    recorded = {'path_mae_along': float(path_mae[0]), 'path_mae_cross': float(path_mae[1]),
                'path_mae_normal': float(path_mae[2])}
    for kind in ('mae', 'mse'):
        for name, value in metrics.get(kind, {}).items():
            recorded[f'{kind}_{name}'] = value
    profile = FeedforwardProfile(as_saved(times), as_saved(offsets), ProfileMetadata(
        iteration=1 if previous is None else previous.metadata.iteration + 1,
        trajectory_id=trajectory.trajectory_id,
        source_bag=trial.source if source_bag is None else source_bag, learning_gain=gain,
        learning_lead=lead, q_filter=q_filter.describe(),
        created=datetime.now(timezone.utc).isoformat(timespec='seconds'),
        metrics=recorded))
    return profile, recorded


def learn(bag: Path, out: Path, *, previous_path: Path | None, config: Path,
          gain: float, q_filter: QFilter, dt: float, force: bool,
          lead: float = DEFAULT_LEAD_S, window: tuple[float, float] = DEFAULT_WINDOW,
          names: TrialTopics = CONTRACT_TOPICS) -> tuple[FeedforwardProfile, dict[str, float]]:
    """
    Learn the next profile from ``bag``, write it to ``out`` and return it with its metrics.

    :func:`learn_from_trial` on the bag's trial, the profile written to ``out``.

    Parameters
    ----------
    bag
        The trial's rosbag2 directory.
    out
        Profile file to write.
    force
        Overwrite ``out`` if it exists.
    previous_path
        The profile the trial was flown with, or None for iteration 0.
    config
        Guidance parameter file the trial was flown with (the route).
    gain, q_filter, lead, dt, window
        As for :func:`learn_from_trial`.
    names
        Where the bag holds the trial's topics (a vehicle's namespace or topic names).

    Returns
    -------
    tuple
        The profile written (as ``out`` holds it), and the metrics recorded in it by name.

    Raises
    ------
    larc_common.files.OutputExistsError, larc_common.files.OutputPathError
        If ``out`` exists and ``force`` is false, or cannot be written (checked first).
    ilc_learner.trial.BagError, LearnError, larc_guidance.profile.ProfileError
        For a bag, a trial or a previous profile that cannot be learned from.
    larc_common.params.ParameterError
        For a bad guidance parameter file.

    """
    check_output_file(out, overwrite=force)
    trajectory = build_trajectory(load_parameters(GUIDANCE_SCHEMA, config, GUIDANCE_NODE))
    previous = None
    if previous_path is not None:
        previous = load_profile(previous_path)
        previous.require_trajectory(trajectory.trajectory_id, source=str(previous_path))
    trial = read_trial(bag, duration=trajectory.duration, names=names)
    profile, recorded = learn_from_trial(trial, trajectory, previous, gain=gain,
                                         q_filter=q_filter, dt=dt, lead=lead, window=window,
                                         source_bag=str(bag))
    save_profile(out, profile, overwrite=force)
    return profile, recorded
