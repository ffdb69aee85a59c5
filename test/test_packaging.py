"""
Packaging of the workspace, checked the way colcon and rosdep read it.

colcon falls back to a plain Python package when a package.xml does not parse, and builds it
without complaint; these checks make such a break fail the test run instead.
"""

import configparser
from pathlib import Path
import re

from catkin_pkg.package import parse_package
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = sorted(p.parent for p in (ROOT / 'src').glob('*/package.xml'))
EXPECTED = {'auv_sim_node', 'ilc_learner', 'larc_bringup', 'larc_common', 'larc_dynamics_ctrl',
            'larc_guidance', 'larc_recording'}


def test_the_workspace_has_the_expected_packages_and_links_to_src() -> None:
    assert {p.name for p in PACKAGES} == EXPECTED
    assert (ROOT / 'ros2_ws' / 'src').resolve() == (ROOT / 'src').resolve()


@pytest.mark.parametrize('package_dir', PACKAGES, ids=lambda p: p.name)
def test_package_xml_is_valid_format_3_ament_python(package_dir: Path) -> None:
    package = parse_package(str(package_dir / 'package.xml'))
    package.validate()
    assert package.package_format == 3
    assert package.name == package_dir.name
    assert package.get_build_type() == 'ament_python'
    assert package.licenses and package.maintainers


@pytest.mark.parametrize('package_dir', PACKAGES, ids=lambda p: p.name)
def test_setup_files_match_the_package(package_dir: Path) -> None:
    name = package_dir.name
    setup_py = (package_dir / 'setup.py').read_text(encoding='utf-8')
    assert f"package_name = '{name}'" in setup_py
    assert 'tests_require' not in setup_py  # ignored by setuptools >= 72: colcon runs no tests
    assert "extras_require={'test': ['pytest']}" in setup_py
    assert (package_dir / 'resource' / name).is_file()
    assert (package_dir / name / '__init__.py').is_file()
    config = configparser.ConfigParser()
    config.read(package_dir / 'setup.cfg')
    # Without these, `ros2 run` finds no executables.
    assert config['develop']['script_dir'] == f'$base/lib/{name}'
    assert config['install']['install_scripts'] == f'$base/lib/{name}'


@pytest.mark.parametrize('package_dir', PACKAGES, ids=lambda p: p.name)
def test_console_scripts_point_at_existing_functions(package_dir: Path) -> None:
    setup_py = (package_dir / 'setup.py').read_text(encoding='utf-8')
    for script, module, function in re.findall(r"'(\w+) = ([\w.]+):(\w+)'", setup_py):
        source = package_dir.joinpath(*module.split('.')).with_suffix('.py')
        assert re.search(rf'^def {function}\(', source.read_text(encoding='utf-8'), re.M), (
            f'{script}: {module}:{function} not found')


# Modules that come from ROS 2 packages (rosdep keys are the package names), not from PyPI.
ROS_MODULES = re.compile(r'^(rclpy|rcl_interfaces|builtin_interfaces|tf2_ros|ament_index_python'
                         r'|launch|launch_ros|launch_testing|launch_testing_ros|\w+_msgs)$')


def _ros_imports(files: list[Path]) -> set[str]:
    import ast

    found = set()
    for path in files:
        text = path.read_text(encoding='utf-8')
        # Message classes imported by name at run time ('nav_msgs/msg/Odometry').
        found.update(re.findall(r"'(\w+_(?:msgs|interfaces))/msg/\w+'", text))
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                names = [node.module]
            else:
                continue
            found.update(n.split('.')[0] for n in names if ROS_MODULES.match(n.split('.')[0]))
    return found


@pytest.mark.parametrize('package_dir', PACKAGES, ids=lambda p: p.name)
def test_every_ros_package_imported_is_declared(package_dir: Path) -> None:
    # rosdep installs only what package.xml declares; an import that arrives transitively
    # today breaks when the other package drops it.
    package = parse_package(str(package_dir / 'package.xml'))
    run = {d.name for d in package.exec_depends}
    test = run | {d.name for d in package.test_depends}
    sources = [*(package_dir / package_dir.name).rglob('*.py'),
               *(package_dir / 'launch').glob('*.py')]
    missing_run = _ros_imports(sources) - run
    missing_test = _ros_imports(list((package_dir / 'test').glob('*.py'))) - test
    assert not missing_run, f'{package_dir.name}: add <exec_depend> for {sorted(missing_run)}'
    assert not missing_test, f'{package_dir.name}: add <test_depend> for {sorted(missing_test)}'
