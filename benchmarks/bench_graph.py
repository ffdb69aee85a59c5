"""
Wall time of one trial through the ROS 2 node graph in lockstep, and where its CPU goes.

Flies the seed's route shortened to ``--duration`` seconds (default 60: a 20 s spiral and
the rest helix, as the system tests fly it) through :func:`larc_bringup.graph.run_graph`,
each node its own process, in a DDS domain of its own, in lockstep or with
``--real-time-factor F`` on the wall clock, and prints the real-time factor, each process's
CPU time per control step, and the odometry-to-wrench latency and late steps the simulator
counted. Prints figures; asserts nothing. Run with
``.venv/bin/python benchmarks/bench_graph.py [--duration S] [--real-time-factor F]``.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import shutil
import tempfile

from larc_bringup.graph import run_graph
from larc_bringup.stack import CONFIG_FILES, StackSettings

CONFIG = Path(__file__).resolve().parents[1] / 'config'


def main() -> None:
    """Print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--duration', type=float, default=60.0, help='route length [s]')
    parser.add_argument('--domain', type=int, default=99, help='ROS_DOMAIN_ID to run in')
    parser.add_argument('--real-time-factor', type=float, default=None,
                        help='the simulator on the wall clock at this speed (default: lockstep)')
    args = parser.parse_args()
    os.environ['ROS_DOMAIN_ID'] = str(args.domain)
    spiral = min(20.0, args.duration / 3.0)
    with tempfile.TemporaryDirectory() as tmp:
        config = Path(tmp) / 'config'
        config.mkdir()
        for name in CONFIG_FILES:
            shutil.copy(CONFIG / name, config / name)
        guidance = (config / 'larc_guidance.yaml').read_text()
        for old, new in (('spiral_duration: 150.0', f'spiral_duration: {spiral!r}'),
                         ('spiral_turn_rate: 0.12566370614359174', 'spiral_turn_rate: 0.14'),
                         ('helix_duration: 450.0',
                          f'helix_duration: {args.duration - spiral!r}'),
                         ('depth_span: 19.55', 'depth_span: 1.74')):
            guidance = guidance.replace(old, new)
        (config / 'larc_guidance.yaml').write_text(guidance)
        result = run_graph(StackSettings(config_dir=config, bag=Path(tmp) / 'bag',
                                         real_time_factor=args.real_time_factor),
                           say=lambda line: None)
        steps = round(args.duration / 0.01)
        pace = ('lockstep' if args.real_time_factor is None
                else f'real-time factor {args.real_time_factor:g}')
        print(f'{args.duration:.0f} s route in the graph, {pace}, recorder on: '
              f'{result.wall_s:.1f} s wall ({args.duration / result.wall_s:.2f}x real time, '
              f'{result.wall_s / steps * 1e3:.2f} ms per step)')
        for name, seconds in result.cpu_s.items():
            print(f'  {name:22s} {seconds:6.1f} s CPU  {seconds / steps * 1e3:5.2f} ms per step')
        if result.timing is not None:
            print(f'  {result.timing.line()}')


if __name__ == '__main__':
    main()
