"""
``learn``: the next ILC feedforward profile from a recorded trial (seed eq. (4)).

Between inspection runs: record the run, ``learn`` from its bag, fly the next run with the
profile it writes. Runs anywhere (no ROS needed) and as ``ros2 run ilc_learner learn``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import time

from ilc_learner.learning import learn
from ilc_learner.trial import TrialTopics
from ilc_learner.update import DEFAULT_GAIN, DEFAULT_LEAD_S, Q_FILTERS, QFilter
from larc_common.errors import UserError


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
    parser.add_argument('--config', type=Path, required=True,
                        help='guidance parameter file the trial was flown with: the route '
                             "(the seed's is config/larc_guidance.yaml)")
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
    parser.add_argument('--namespace', default='',
                        help='namespace the bag recorded the topics under (NS: /NS/auv/odometry, '
                             '/NS/auv/reference); default: the one topic ending in '
                             '/auv/odometry, ... (docs/vehicle_bags.md)')
    parser.add_argument('--odometry-topic', default=None,
                        help="the driver's nav_msgs/Odometry topic, if not auv/odometry "
                             '(odom_ned/base_link_fsd or REP-105 odom/base_link)')
    parser.add_argument('--reference-topic', default=None,
                        help='the trajectory_msgs/MultiDOFJointTrajectory reference topic, if '
                             'not auv/reference')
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
                                 force=args.force, lead=args.lead,
                                 names=TrialTopics(args.namespace, args.odometry_topic,
                                                   args.reference_topic))
    except UserError as exc:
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
