"""
Issue 11, item 4: the comparison under a loop latency (2 steps late, 0.05 s actuator lag).

On the 60 s route of the system tests, disturbed from t = 0, as ``compare.sh`` flies it with
and without ``--command-delay 2 --actuator-time-constant 0.05``; every figure is recomputed
from the bags. The seed's gains limit-cycle on the actuator limits at that latency; the
gains of ``config/latency_rated`` (``larc_dynamics_ctrl.tuning.latency_rated``) keep every
loop within 1.5x of its zero-latency error and off the limits.
"""

import json
from pathlib import Path
import shutil

from ilc_learner.metrics import trial_metrics
from ilc_learner.trial import read_trial
from larc_bringup.cli import compare_main
from larc_bringup.report import read_commands
import numpy as np
import pytest

pytestmark = pytest.mark.slow  # eight trials on the 60 s route

CONFIG = Path(__file__).resolve().parents[1] / 'config'
LATENCY = ['--command-delay', '2', '--actuator-time-constant', '0.05']
NAMES = ('LARC', 'ARC', 'RC', 'PID')
WINDOW = (5.0, 60.0)
RATIO = 1.5  # the issue's bound on total MAE under latency over total MAE without


@pytest.fixture(scope='module')
def flown(short_configs, tmp_path_factory) -> dict[tuple[str, bool], Path]:
    """Return the comparison's output directory per (gains, latency)."""
    root = tmp_path_factory.mktemp('latency')
    rated = root / 'rated_config'
    shutil.copytree(short_configs['dir'], rated)
    shutil.copy(CONFIG / 'latency_rated' / 'larc_dynamics_ctrl.yaml', rated)
    outs = {}
    for gains, config in (('seed', short_configs['dir']), ('rated', rated)):
        for late in (False, True):
            out = root / f'{gains}_{"late" if late else "prompt"}'
            assert compare_main(['--out', str(out), '--config-dir', str(config), '--quiet',
                                 '--window', *map(str, WINDOW),
                                 *(LATENCY if late else [])]) == 0
            outs[gains, late] = out
    return outs


def _totals(out: Path, kind: str = 'mae') -> dict[str, float]:
    document = json.loads((out / 'table3.json').read_text())
    return {name: trial_metrics(read_trial(out / document['controllers'][name]['bag']),
                                WINDOW)[kind]['total'] for name in NAMES}


def _share_at_the_limit(out: Path, name: str, limit: float) -> float:
    """Return the share of steps a pitch or yaw command sits on its limit [-]."""
    _, commands = read_commands(out / 'bags' / name.lower())
    return float(np.mean(np.abs(commands[:, 1:]) >= limit * (1.0 - 1e-9)))


TAU_MAX = 1.5619  # [N m] pitch and yaw moment limits of config/auv_sim.yaml


def test_the_seed_gains_limit_cycle_on_the_actuator_limits_when_commands_are_late(flown):
    for name in NAMES:
        assert _share_at_the_limit(flown['seed', False], name, TAU_MAX) < 0.01
        assert _share_at_the_limit(flown['seed', True], name, TAU_MAX) > 0.3, name


def test_the_latency_rated_gains_fly_the_latency_within_the_issues_bound(flown):
    prompt, late = _totals(flown['rated', False]), _totals(flown['rated', True])
    print('latency-rated total MAE, prompt:', prompt, 'late:', late)
    for name in NAMES:
        assert late[name] <= RATIO * prompt[name], (name, prompt, late)
        assert _share_at_the_limit(flown['rated', True], name, TAU_MAX) < 0.01, name
    assert late['LARC'] < late['ARC']


@pytest.mark.xfail(strict=True, reason='issue 11 item 4 is open: at gains the latency allows, '
                   "the PID's integral action beats ARC and RC (doc/controller.md, section 8)")
def test_the_seed_order_holds_under_the_latency(flown):
    for kind in ('mae', 'mse'):
        totals = _totals(flown['rated', True], kind)
        assert [totals[name] for name in NAMES] == sorted(totals.values()), (kind, totals)
