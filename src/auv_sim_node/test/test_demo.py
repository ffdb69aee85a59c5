"""The plant demo's command line: outputs, refusal to overwrite, bad input."""

import csv
from pathlib import Path
import re

from auv_sim_node.demo import main
import pytest

CONFIG = ['--config', str(Path(__file__).resolve().parents[3] / 'config' / 'auv_sim.yaml')]


@pytest.mark.slow
def test_demo_writes_trajectory_and_figure_and_reports_terminal_speed(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / 'demo'
    assert main([*CONFIG, '--duration', '60', '--out', str(out)]) == 0
    printed = capsys.readouterr().out
    speed, analytic = (float(x) for x in re.findall(r'(\d+\.\d+) m/s', printed)[:2])
    assert speed == pytest.approx(analytic, rel=1e-3)
    with (out / 'trajectory.csv').open() as stream:
        rows = list(csv.reader(stream))
    assert rows[0][:4] == ['t_s', 'x_m', 'y_m', 'z_m']
    assert len(rows) == 1 + 6000
    assert (out / 'plant_demo.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


@pytest.mark.slow
def test_demo_refuses_to_overwrite_and_rejects_bad_input(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / 'demo'
    assert main([*CONFIG, '--duration', '5', '--out', str(out)]) == 0
    before = (out / 'trajectory.csv').read_bytes()
    assert main([*CONFIG, '--duration', '6', '--out', str(out)]) == 1
    assert '--force' in capsys.readouterr().err
    assert (out / 'trajectory.csv').read_bytes() == before
    assert main([*CONFIG, '--duration', '6', '--out', str(out), '--force']) == 0
    bad = tmp_path / 'bad.yaml'
    bad.write_text('auv_sim_node:\n  ros__parameters:\n    dt: 1\n')
    assert main(['--config', str(bad), '--out', str(tmp_path / 'x')]) == 1
    assert 'write 1.0' in capsys.readouterr().err
    assert not (tmp_path / 'x').exists()
    with pytest.raises(SystemExit):
        main([*CONFIG, '--duration', '-1'])
