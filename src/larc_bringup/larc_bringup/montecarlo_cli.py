"""``larc_montecarlo`` (``scripts/montecarlo.sh``): a Monte Carlo robustness campaign."""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
import sys
import time
from typing import Any

from ilc_learner.update import DEFAULT_LEAD_S
from larc_bringup.cli import repository_config
from larc_bringup.executors import campaign_executor
from larc_bringup.montecarlo import (
    CampaignSpec,
    check_campaign,
    CONTROLLERS,
    LEARNING_GAIN,
    run_campaign,
    summarize,
)
from larc_bringup.montecarlo_report import OUTPUTS, write_report
from larc_bringup.progress import CampaignProgress
from larc_common import kernels
from larc_common.errors import UserError
from larc_common.files import check_output_directory, OutputExistsError

LOG_NAME = 'montecarlo.log'
BAGS = 'bags'


def build_parser() -> argparse.ArgumentParser:
    """Return the command line of ``montecarlo.sh``."""
    parser = argparse.ArgumentParser(
        prog='montecarlo.sh', description='Monte Carlo campaign: N trials, each drawing its '
        'vehicle, disturbance, odometry noise, loop latency, initial offset and cage from '
        '--seed, and flying ARC, LARC k = 1..K (each learning from the previous trial), RC '
        'and PID on the embedded runner. Writes DIR/montecarlo.json, montecarlo.md, '
        'montecarlo.log and two PNG figures.',
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('--trials', type=int, required=True, help='number of trials N')
    parser.add_argument('--seed', type=int, default=0, help='campaign seed S')
    parser.add_argument('--iterations', type=int, default=3,
                        help='learning iterations K of LARC')
    parser.add_argument('--controllers', default=','.join(CONTROLLERS),
                        help='comma-separated subset of larc, arc, rc, pid (larc implies arc)')
    parser.add_argument('--out', type=Path, required=True, help='output directory DIR')
    parser.add_argument('--workers', type=int, default=os.cpu_count() or 1,
                        help='local worker processes (ignored with --scheduler)')
    parser.add_argument('--scheduler', default=None, metavar='ADDRESS',
                        help='run on the Dask distributed cluster at ADDRESS '
                             '(tcp://host:8786) instead of local processes')
    parser.add_argument('--config-dir', type=Path, default=repository_config(),
                        help='auv_sim.yaml, larc_guidance.yaml and larc_dynamics_ctrl.yaml '
                             'the draws vary around')
    parser.add_argument('--window-start', type=float, default=100.0, metavar='T0',
                        help="metrics window from T0 to the route's end [s] (the seed: "
                             'the disturbance onset)')
    parser.add_argument('--gain', type=float, default=LEARNING_GAIN,
                        help='learning gain L_s (see larc_bringup.montecarlo.LEARNING_GAIN; '
                             'compare.sh learns with 0.7)')
    parser.add_argument('--lead', type=float, default=DEFAULT_LEAD_S, metavar='S',
                        help='phase lead of the learning function [s]')
    parser.add_argument('--bags', action='store_true',
                        help="keep every flight's bag and profile under DIR/bags "
                             '(about 120 MB per 600 s flight)')
    parser.add_argument('--latency-known', action='store_true',
                        help="configure the controllers for each trial's drawn latency (ARC "
                             'and RC predict it, PID is rated for it); default: unknown to '
                             'them, like the drawn damping')
    parser.add_argument('--kernels', choices=('auto', *kernels.BACKENDS), default='auto',
                        help="the cores' backend: compiled by numba or interpreted, the same "
                             'numbers either way; auto: compiled when numba imports '
                             '(larc_common.kernels)')
    parser.add_argument('--quiet', action='store_true', help='no progress line')
    parser.add_argument('--force', action='store_true',
                        help='overwrite the outputs of an earlier campaign in DIR')
    return parser


def _trial_line(entry: dict[str, Any]) -> str:
    results = entry['results']
    parts = ['{} {:.4f}'.format(name, results[name]['mae']) for name in ('ARC', 'RC', 'PID')
             if name in results]
    parts += ['LARC k={k} {mae:.4f}'.format(**row) for row in results.get('LARC', [])]
    failed = ''.join('; {controller} failed: {reason}'.format(**failure)
                     for failure in entry['failed'])
    return ('trial {index}: total MAE '.format(**entry) + ', '.join(parts) + failed
            + ' ({wall_s:.1f} s)'.format(**entry))


def _kernels(requested: str) -> tuple[str, str]:
    """
    Switch this process to ``--kernels``; return the backend and how the run names it.

    ``auto`` falls back to the interpreted kernels, saying why; ``compiled`` raises
    KernelError instead. Workers forked from here start on the same backend.
    """
    if requested == 'auto':
        try:
            kernels.use('compiled')
        except kernels.KernelError as exc:
            return kernels.use('interpreted'), f'interpreted kernels ({exc})'
        return 'compiled', 'compiled kernels (numba)'
    backend = kernels.use(requested)
    return backend, f'{backend} kernels' + (' (numba)' if backend == 'compiled' else '')


def main(argv: list[str] | None = None) -> int:
    """Run the campaign; exit 1 with one line on bad input, 2 on a bad option."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.trials < 1:
        parser.error(f'--trials must be at least 1, got {args.trials}')
    if args.iterations < 0:
        parser.error(f'--iterations must be >= 0, got {args.iterations}')
    if args.workers < 1:
        parser.error(f'--workers must be at least 1, got {args.workers}')
    if not (math.isfinite(args.window_start) and args.window_start >= 0.0):
        parser.error(f'--window-start must be a time >= 0 s, got {args.window_start:g}')
    if not 0.0 < args.gain <= 2.0:
        parser.error(f'--gain must be in (0, 2], got {args.gain:g}')
    if not (math.isfinite(args.lead) and 0.0 <= args.lead <= 5.0):
        parser.error(f'--lead must be a time in 0-5 s, got {args.lead:g}')
    if not 0 <= args.seed < 2**32:
        parser.error(f'--seed must be in [0, 2^32), got {args.seed}')
    chosen = tuple(name.strip().lower() for name in args.controllers.split(',')
                   if name.strip())
    if not chosen or set(chosen) - set(CONTROLLERS):
        parser.error(f'--controllers takes larc, arc, rc, pid; got {args.controllers!r}')
    out: Path = args.out
    try:
        backend, described = _kernels(args.kernels)
    except kernels.KernelError as exc:
        print(f'montecarlo: {exc}', file=sys.stderr)
        return 1
    spec = CampaignSpec(config_dir=args.config_dir.resolve(), seed=args.seed,
                        iterations=args.iterations, controllers=chosen,
                        window_start=args.window_start, gain=args.gain, lead=args.lead,
                        bags=(out / BAGS).resolve() if args.bags else None,
                        latency_known=args.latency_known, kernels=backend)
    start = time.perf_counter()
    try:
        check_output_directory(out, overwrite=True)
        for name in (*OUTPUTS, LOG_NAME) + ((BAGS,) if args.bags else ()):
            if (out / name).exists() and not args.force:
                raise OutputExistsError(f'{out / name} exists; pass --force to overwrite it '
                                        'or choose another --out')
        if args.bags and (out / BAGS).exists():
            raise OutputExistsError(f'{out / BAGS} exists and bags are never overwritten; '
                                    'remove it or choose another --out')
        duration = check_campaign(spec)
        with campaign_executor(args.workers, args.scheduler) as (executor, where):
            out.mkdir(parents=True, exist_ok=True)  # once the executor is up
            log = (out / LOG_NAME).open('w', encoding='utf-8')
            print(f'montecarlo: {args.trials} trials of a {duration:.0f} s route on {where}, '
                  f'{described}', file=sys.stderr, flush=True)
            progress = CampaignProgress(sys.stderr, log) if not args.quiet else None
            failed = 0

            def on_trial(entry: dict[str, Any], done: int, total: int) -> None:
                nonlocal failed
                failed += bool(entry['failed'])
                if progress is not None:
                    progress.trial(_trial_line(entry), done, total,
                                   time.perf_counter() - start, failed)
                else:
                    print(_trial_line(entry), file=log, flush=True)

            try:
                entries = run_campaign(spec, args.trials, executor, on_trial=on_trial)
            finally:
                if progress is not None:
                    progress.close()
                log.close()
        summary = summarize(entries, args.iterations)
        document = {'seed': args.seed, 'settings': spec.describe(), 'executor': where,
                    'wall_s': time.perf_counter() - start, 'trials': entries,
                    'summary': summary}
        written = write_report(document, out, overwrite=args.force)
    except UserError as exc:
        print(f'montecarlo: {exc}', file=sys.stderr)
        return 1
    learning = {row['k']: row for row in summary['learning']}
    for k, row in learning.items():
        mae, mse = row['median_reduction_mae'], row['median_reduction_mse']
        if mae is not None and mse is not None:
            beats, trials = 100.0 * row['beats_arc_fraction'], row['trials']
            print(f'LARC k = {k}: median reduction against ARC {100 * mae:.1f} % (MAE), '
                  f'{100 * mse:.1f} % (MSE); beats ARC in {beats:.0f} % of {trials} trials')
    wall = document['wall_s']
    print(f'{args.trials} trials in {wall:.1f} s; wrote '
          + ', '.join(str(path) for path in written))
    return 0


if __name__ == '__main__':
    sys.exit(main())
