"""
The seed's headline result on the full 600 s mission, as ``scripts/compare.sh`` gives it.

Table 3 of the seed: under the eq. (23) disturbance (from 100 s) and parametric uncertainty,
LARC has the lowest total MAE and MSE, then ARC, RC and PID, and one learning iteration cuts
ARC's totals by 34.2 % (MAE) and 55.6 % (MSE). This runs the real comparison (four trials,
full-rate bags, about 45 s) with the shipped parameter files and the CLI's defaults.
"""

import json
from pathlib import Path

from larc_bringup.cli import compare_main
from larc_bringup.report import reduction
import pytest

pytestmark = pytest.mark.slow  # whole trials or nodes over DDS: seconds each

SEED_MAE_CUT, SEED_MSE_CUT = 34.2, 55.6


def test_compare_reproduces_the_seed_ranking_and_learning_gain(tmp_path: Path) -> None:
    out = tmp_path / 'compare'
    assert compare_main(['--out', str(out), '--quiet']) == 0
    document = json.loads((out / 'table3.json').read_text())
    assert document['window_s'] == [100.0, 600.0]
    totals = {kind: [document['controllers'][name][kind]['total']
                     for name in ('LARC', 'ARC', 'RC', 'PID')] for kind in ('mae', 'mse')}
    print('total MAE (LARC, ARC, RC, PID):', totals['mae'])
    print('total MSE (LARC, ARC, RC, PID):', totals['mse'])
    for values in totals.values():
        assert values == sorted(values), totals
        assert len(set(values)) == 4
    assert reduction(totals['mae'][0], totals['mae'][1]) >= SEED_MAE_CUT
    assert reduction(totals['mse'][0], totals['mse'][1]) >= SEED_MSE_CUT
