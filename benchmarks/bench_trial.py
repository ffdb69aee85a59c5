"""
Wall time of one 600 s trial of the embedded runner and of the learner on its bag.

The trial is timed with and without recording, each the best of ``--repeats`` runs (the
machine may be shared). Prints figures; asserts nothing. Run with
``.venv/bin/python benchmarks/bench_trial.py [--compression zstd] [--repeats N] [--no-bag]
[--collect] [--kernels K] [--loop L]`` (MCAP chunk compression; ``--no-bag`` times only the
trial without a bag, what a Monte Carlo campaign flies; ``--collect`` keeps each trial in
memory, as it does; ``--kernels`` and ``--loop`` as for ``run_trial``; the first trial of the
process, the only one that samples the route, is reported apart), or
with ``--campaign`` for the flights of one Monte Carlo trial on the seed's route, each with
``collect`` as ``montecarlo.sh`` flies them: ARC, LARC k = 1 on the profile learned in
memory from ARC's trial, RC and PID, then ARC and LARC k = 1 again (the first flight of a
process on a route is the only one that samples it).
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path
import tempfile
import time

from ilc_learner.learning import learn, learn_from_trial
from ilc_learner.trial import read_trial, Trial
from ilc_learner.update import DEFAULT_GAIN, QFilter
from larc_bringup.lockstep_runner import LOOPS, run_trial
from larc_bringup.trial_inputs import load_trial_inputs, TrialSettings
from larc_common import kernels
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader

CONFIG = Path(__file__).resolve().parents[1] / 'config'


def main() -> None:
    """Print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--compression', choices=('none', 'zstd'), default='none')
    parser.add_argument('--repeats', type=int, default=1,
                        help='runs of each trial; the fastest is reported (default 1)')
    parser.add_argument('--no-bag', action='store_true',
                        help='time only the trial without a bag')
    parser.add_argument('--collect', action='store_true',
                        help='keep the trial in memory as a campaign does (collect=True)')
    parser.add_argument('--campaign', action='store_true',
                        help="time a Monte Carlo trial's flights (collect, no bag)")
    parser.add_argument('--kernels', choices=('interpreted', 'compiled', 'auto'),
                        default='interpreted',
                        help="the cores' backend (larc_common.kernels; default "
                             'interpreted)')
    parser.add_argument('--loop', choices=LOOPS, default='auto',
                        help="run_trial's loop: auto (one kernel when compiled), objects or "
                             'kernel (default auto)')
    args = parser.parse_args()
    print(f'kernels: {kernels.use(args.kernels)}, loop: {args.loop}')
    loop = args.loop
    compression = args.compression
    settings = dict(sim_config=CONFIG / 'auv_sim.yaml',
                    guidance_config=CONFIG / 'larc_guidance.yaml',
                    controller_config=CONFIG / 'larc_dynamics_ctrl.yaml')
    if args.campaign:
        campaign(TrialSettings(**settings))  # type: ignore[arg-type]
        return
    # The first flight of a process on a route samples it; the others take its references
    # from the route's table (lockstep_runner.RouteReferences), so both are reported.
    first, *others = [run_trial(TrialSettings(**settings),  # type: ignore[arg-type]
                                collect=args.collect, loop=loop)
                      for _ in range(max(2, args.repeats))]
    bare = min(others, key=lambda result: result.wall_s)
    print(f'600 s trial, no bag, first on the route: {first.wall_s:6.2f} s')
    print(f'600 s trial, no bag:      {bare.wall_s:6.2f} s  '
          f'({bare.real_time_factor:5.0f}x real time, {bare.wall_s / bare.steps * 1e6:.1f} '
          'us per step of plant + guidance + controller)')
    if args.no_bag:
        return
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / 'arc'
        recorded = min((run_trial(TrialSettings(bag=bag, compression=compression,
                                                overwrite=True,
                                                **settings),  # type: ignore[arg-type]
                                  collect=args.collect, loop=loop)
                        for _ in range(args.repeats)), key=lambda result: result.wall_s)
        print(f'600 s trial, full bag:    {recorded.wall_s:6.2f} s  '
              f'({recorded.real_time_factor:5.0f}x real time); recording '
              f'{recorded.record_s:.2f} s for {recorded.messages} messages')
        with Reader(bag) as reader:
            size = sum(p.stat().st_size for p in bag.iterdir())
            print(f'bag ({compression}): {reader.message_count} messages, {size / 1e6:.1f} MB')
        with (bag / 'arc.mcap').open('rb') as stream:
            summary = make_reader(stream).get_summary()
        assert summary is not None
        chunks = len(summary.chunk_indexes)
        # What a recorder killed by SIGKILL loses at most: its open chunk.
        print(f'{chunks} chunks: {600.0 / chunks:.2f} s of trial per chunk')
        start = time.perf_counter()
        trial = read_trial(bag)
        read_s = time.perf_counter() - start
        print(f'learner read: {read_s:.2f} s ({2 * trial.t.size / read_s:.0f} odometry + '
              'reference messages per second)')
        start = time.perf_counter()
        learn(bag, Path(tmp) / 'k1.profile.csv', previous_path=None,
              config=CONFIG / 'larc_guidance.yaml', gain=0.35, q_filter=QFilter('unity'),
              dt=0.01, force=False)
        print(f'one learning update, bag to profile: {time.perf_counter() - start:.2f} s')


def campaign(arc: TrialSettings) -> None:
    """Print the wall time of each flight of a Monte Carlo trial, ``collect=True``, no bag."""
    trajectory = load_trial_inputs(arc).trajectory
    flights: list[tuple[str, float]] = []

    def fly(label: str, settings: TrialSettings) -> Trial:
        start = time.perf_counter()
        result = run_trial(settings, collect=True)
        flights.append((label, time.perf_counter() - start))
        assert result.trial is not None
        return result.trial

    for round_ in ('', ' again'):
        trial = fly('ARC' + round_, arc)
        # The update between ARC and LARC k = 1, at the seed's gain (what it costs, not the
        # campaign's gain: the flights cost the same at any).
        start = time.perf_counter()
        profile, _ = learn_from_trial(trial, trajectory, None, gain=DEFAULT_GAIN,
                                      q_filter=QFilter('unity'), dt=0.01)
        flights.append(('learn k = 1 in memory' + round_, time.perf_counter() - start))
        fly('LARC k = 1' + round_, replace(arc, profile=profile))
        if not round_:
            fly('RC', replace(arc, controller_type='rc'))
            fly('PID', replace(arc, controller_type='pid'))
    for label, wall_s in flights:
        print(f'{label:28s} {wall_s:6.2f} s')


if __name__ == '__main__':
    main()
