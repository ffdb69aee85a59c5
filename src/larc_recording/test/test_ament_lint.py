"""ament's flake8 and pep257 linters, as `colcon test` runs them on a ROS 2 machine."""

from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1]

REASON = 'ament linters come with ROS 2 (ros-jazzy-ament-lint-auto); run on a Jazzy machine'


@pytest.mark.flake8
@pytest.mark.linter
@pytest.mark.slow
def test_flake8():
    main_with_errors = pytest.importorskip('ament_flake8.main', reason=REASON).main_with_errors
    rc, errors = main_with_errors(argv=[str(PACKAGE)])
    assert rc == 0, f'{len(errors)} code style errors:\n' + '\n'.join(errors)


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    main = pytest.importorskip('ament_pep257.main', reason=REASON).main
    assert main(argv=[str(PACKAGE)]) == 0, 'docstring style errors, see above'
