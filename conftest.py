"""
Repository-wide pytest setup: the shared helpers of test/ and the ``slow`` marker.

Tests marked ``slow`` (whole trials, node graphs over DDS, linters) run only with
``--run-slow``, which ``scripts/test.sh`` and so CI pass; a developer's plain ``pytest``
skips them with that reason, so the default run stays quick.
"""

from pathlib import Path
import sys

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / 'test'))


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption('--run-slow', action='store_true',
                     help='also run the tests marked slow (scripts/test.sh does)')


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption('--run-slow'):
        return
    skip = pytest.mark.skip(reason='slow: pass --run-slow (scripts/test.sh does)')
    for item in items:
        if 'slow' in item.keywords:
            item.add_marker(skip)
