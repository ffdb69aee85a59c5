"""Every benchmark script still imports what it measures (they print figures, so CI runs none)."""

import importlib.util
from pathlib import Path

import pytest

BENCHMARKS = sorted((Path(__file__).resolve().parents[1] / 'benchmarks').glob('bench_*.py'))


def test_there_are_benchmarks() -> None:
    assert len(BENCHMARKS) >= 6


@pytest.mark.parametrize('script', BENCHMARKS, ids=lambda path: path.name)
def test_benchmark_imports_and_has_a_main(script: Path) -> None:
    spec = importlib.util.spec_from_file_location(f'benchmark_{script.stem}', script)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # runs the imports, not the benchmark
    assert callable(module.main)
