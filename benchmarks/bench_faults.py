"""
How odometry faults degrade tracking: total MAE and MSE of the seed scenario, fault by fault.

Flies the embedded runner (the lockstep graph's loop, same fault draws) once per fault row and
seed, reads each bag as the learner does and prints a Markdown table of the totals against the
fault-free trial, with what the faults did. Prints figures; asserts nothing. Run with
``.venv/bin/python benchmarks/bench_faults.py [--seeds 3] [--config-dir DIR --window T0 T1]``;
the table of auv_sim_node's doc/faults.md is its output.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import statistics
import tempfile

from ilc_learner.metrics import DEFAULT_WINDOW, trial_metrics
from ilc_learner.trial import read_trial
from larc_bringup.lockstep_runner import run_trial
from larc_bringup.trial_inputs import TrialSettings
from larc_common.params import ParamValue

CONFIG = Path(__file__).resolve().parents[1] / 'config'

ROWS: list[tuple[str, str, dict[str, ParamValue]]] = [
    ('none', '', {}),
    ('drop 5 %', '--odometry-drop 0.05', {'faults.drop': 0.05}),
    ('drop 10 %', '--odometry-drop 0.1', {'faults.drop': 0.1}),
    ('drop 20 %', '--odometry-drop 0.2', {'faults.drop': 0.2}),
    ('drop 30 %', '--odometry-drop 0.3', {'faults.drop': 0.3}),
    ('drop 40 %', '--odometry-drop 0.4', {'faults.drop': 0.4}),
    ('drop 50 %', '--odometry-drop 0.5', {'faults.drop': 0.5}),
    ('delay 5 %, 1 step', '--odometry-delay 0.05 --odometry-delay-steps 1',
     {'faults.delay': 0.05, 'faults.delay_steps': 1}),
    ('delay 5 %, 2 steps', '--odometry-delay 0.05 --odometry-delay-steps 2',
     {'faults.delay': 0.05, 'faults.delay_steps': 2}),
    ('duplicate 5 %', '--odometry-duplicate 0.05', {'faults.duplicate': 0.05}),
    ('drop + delay (2) + duplicate, 5 % each',
     '--odometry-drop 0.05 --odometry-delay 0.05 --odometry-delay-steps 2 '
     '--odometry-duplicate 0.05',
     {'faults.drop': 0.05, 'faults.delay': 0.05, 'faults.delay_steps': 2,
      'faults.duplicate': 0.05}),
    ('outage 0.4 s at 300 s', '--odometry-outage 300 0.4',
     {'faults.outage_start': 300.0, 'faults.outage_duration': 0.4}),
]


def main() -> None:
    """Print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--seeds', type=int, default=3, help='fault seeds per row (0, 1, ...)')
    parser.add_argument('--config-dir', type=Path, default=CONFIG)
    parser.add_argument('--window', type=float, nargs=2, default=list(DEFAULT_WINDOW))
    args = parser.parse_args()
    window = (args.window[0], args.window[1])
    config: Path = args.config_dir
    files = dict(sim_config=config / 'auv_sim.yaml',
                 guidance_config=config / 'larc_guidance.yaml',
                 controller_config=config / 'larc_dynamics_ctrl.yaml')
    print(f'config {config}, metrics window {window[0]:g}-{window[1]:g} s, seeds '
          f'0-{args.seeds - 1} (mean, and the range over seeds)\n')
    print('| faults | run_sil.sh options | total MAE | vs none | total MSE | vs none | '
          'odometry faults (seed 0) |')
    print('|---|---|---|---|---|---|---|')
    baseline: tuple[float, float] | None = None
    with tempfile.TemporaryDirectory() as tmp:
        for label, options, overrides in ROWS:
            maes, mses, counts = [], [], ''
            # An outage alone draws nothing: one trial is all its seeds.
            random = any(not name.startswith('faults.outage') for name in overrides)
            for seed in range(args.seeds if random else 1):
                bag = Path(tmp) / f'{len(maes)}-{label}'
                result = run_trial(TrialSettings(
                    bag=bag, overwrite=True, sim_overrides={**overrides, 'faults.seed': seed},
                    **files))  # type: ignore[arg-type]
                metrics = trial_metrics(read_trial(bag), window)
                maes.append(metrics['mae']['total'])
                mses.append(metrics['mse']['total'])
                if seed == 0 and result.faults is not None:
                    counts = result.faults.summary().removeprefix('odometry faults: ')
            mae, mse = statistics.fmean(maes), statistics.fmean(mses)
            if baseline is None:
                baseline = (mae, mse)

            def cell(values: list[float], mean: float) -> str:
                spread = f' ({min(values):.4f}-{max(values):.4f})' if len(values) > 1 else ''
                return f'{mean:.4f}{spread}'
            def change(value: float, base: float) -> str:
                # + 0.0: a mean of equal values one ulp off would print as -0.0 %.
                return f'{round(100.0 * (value / base - 1.0), 1) + 0.0:+.1f} %'
            print(f'| {label} | `{options or "(none)"}` | {cell(maes, mae)} | '
                  f'{change(mae, baseline[0])} | {cell(mses, mse)} | {change(mse, baseline[1])} '
                  f'| {counts or "-"} |', flush=True)


if __name__ == '__main__':
    main()
