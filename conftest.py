"""
Repository-wide pytest setup: the shared helpers of test/, the ``slow`` marker, kernels.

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


@pytest.fixture(autouse=True)
def _interpreted_kernels_after_each_test():
    """
    Put the interpreted kernels back after a test that switched them.

    A process runs one kernel backend at a time (``larc_common.kernels``); a campaign run in
    the test process, or a test of the compiled kernels, leaves it compiled.
    """
    yield
    from larc_common import kernels
    if kernels.backend() != 'interpreted':
        kernels.use('interpreted')
