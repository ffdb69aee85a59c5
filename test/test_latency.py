"""
Issue 11, item 4: the comparison under a loop latency (2 steps late, 0.05 s actuator lag).

On the 60 s route of the system tests, disturbed from t = 0, as ``compare.sh`` flies it
without a latency, with ``--command-delay 2 --actuator-time-constant 0.05`` (the controllers
configured for it: ARC and RC predict it, PID is rated for it), and with
``--latency-unknown`` too (the seed's gains flying a latency nobody told them of); every
figure is recomputed from the bags.
"""

import json
from pathlib import Path

from ilc_learner.metrics import trial_metrics
from ilc_learner.trial import read_trial
from larc_bringup.cli import compare_main
from larc_bringup.report import read_commands
import numpy as np
import pytest

pytestmark = pytest.mark.slow  # twelve trials on the 60 s route

LATENCY = ['--command-delay', '2', '--actuator-time-constant', '0.05']
NAMES = ('LARC', 'ARC', 'RC', 'PID')
WINDOW = (5.0, 60.0)
RATIO = 1.5  # the bound on total MAE under latency over total MAE without
TAU_MAX = 1.5619  # [N m] pitch and yaw moment limits of config/auv_sim.yaml
RUNS = {'prompt': [], 'known': LATENCY, 'unknown': [*LATENCY, '--latency-unknown']}


@pytest.fixture(scope='module')
def flown(short_configs, tmp_path_factory) -> dict[str, Path]:
    """Return the comparison's output directory per run of :data:`RUNS`."""
    root = tmp_path_factory.mktemp('latency')
    outs = {}
    for run, options in RUNS.items():
        out = root / run
        assert compare_main(['--out', str(out), '--config-dir', str(short_configs['dir']),
                             '--quiet', '--window', *map(str, WINDOW), *options]) == 0
        outs[run] = out
    return outs


def _totals(out: Path, kind: str = 'mae') -> dict[str, float]:
    document = json.loads((out / 'table3.json').read_text())
    return {name: trial_metrics(read_trial(out / document['controllers'][name]['bag']),
                                WINDOW)[kind]['total'] for name in NAMES}


def _share_at_the_limit(out: Path, name: str) -> float:
    """Return the share of steps a pitch or yaw command sits on its limit [-]."""
    _, commands = read_commands(out / 'bags' / name.lower())
    return float(np.mean(np.abs(commands[:, 1:]) >= TAU_MAX * (1.0 - 1e-9)))


def test_the_seed_gains_limit_cycle_on_a_latency_the_controllers_do_not_know(flown):
    for name in NAMES:
        assert _share_at_the_limit(flown['prompt'], name) < 0.01
        assert _share_at_the_limit(flown['unknown'], name) > 0.3, name
    plant = json.loads((flown['unknown'] / 'table3.json').read_text())['plant']
    assert (plant['command_delay_steps'], plant['controller_command_delay_steps']) == (2, 0)


def test_controllers_configured_for_the_latency_fly_it_within_the_bound_and_in_order(flown):
    prompt, late = _totals(flown['prompt']), _totals(flown['known'])
    print('total MAE, prompt:', prompt, 'late:', late)
    for name in NAMES:
        assert late[name] <= RATIO * prompt[name], (name, prompt, late)
        assert _share_at_the_limit(flown['known'], name) < 0.01, name
    for kind in ('mae', 'mse'):
        totals = _totals(flown['known'], kind)
        assert [totals[name] for name in NAMES] == sorted(totals.values()), (kind, totals)
    plant = json.loads((flown['known'] / 'table3.json').read_text())['plant']
    assert plant['controller_command_delay_steps'] == 2
    assert plant['controller_actuator_time_constant_s'] == 0.05
