"""The ``slow`` marker: skipped in a plain run with its reason, run with ``--run-slow``."""

from pathlib import Path
import shutil
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]


def run_pytest(tmp_path: Path, *args: str) -> str:
    shutil.copy(ROOT / 'conftest.py', tmp_path / 'conftest.py')
    (tmp_path / 'pytest.ini').write_text('[pytest]\nmarkers =\n    slow: slow\n',
                                         encoding='utf-8')
    (tmp_path / 'test_marked.py').write_text(
        'import pytest\n\n\n@pytest.mark.slow\ndef test_slow():\n    pass\n\n\n'
        'def test_quick():\n    pass\n', encoding='utf-8')
    result = subprocess.run([sys.executable, '-m', 'pytest', '-rs', '-p', 'no:cacheprovider',
                             *args], cwd=tmp_path, capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def test_plain_run_skips_slow_tests_and_says_how_to_run_them(tmp_path: Path) -> None:
    out = run_pytest(tmp_path)
    assert '1 passed, 1 skipped' in out
    assert 'slow: pass --run-slow' in out


def test_run_slow_runs_them(tmp_path: Path) -> None:
    assert '2 passed' in run_pytest(tmp_path, '--run-slow')
