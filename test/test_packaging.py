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


# The vehicle runs these packages; the bag libraries belong to larc_recording alone.
VEHICLE_PACKAGES = ('larc_common', 'auv_sim_node', 'larc_guidance', 'larc_dynamics_ctrl')
BAG_MODULES = ('rosbags', 'mcap', 'larc_recording')
_IMPORT_ALL_BLOCKED = """
import importlib
import importlib.abc
import pkgutil
import sys

blocked, packages = sys.argv[1].split(','), sys.argv[2].split(',')
with_nodes = sys.argv[3] == 'nodes'


class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in blocked:
            raise ModuleNotFoundError(f'{name} is blocked by the test', name=name)
        return None


sys.meta_path.insert(0, Block())
for package in packages:
    for info in pkgutil.walk_packages(importlib.import_module(package).__path__,
                                      package + '.'):
        is_node = info.name.endswith('_node') or info.name.endswith('.rclpy_adapters')
        if with_nodes or not is_node:
            importlib.import_module(info.name)
            print(info.name)
"""


def _import_all_without_bag_modules(nodes: bool) -> list[str]:
    import subprocess
    import sys

    result = subprocess.run(
        [sys.executable, '-c', _IMPORT_ALL_BLOCKED, ','.join(BAG_MODULES),
         ','.join(VEHICLE_PACKAGES), 'nodes' if nodes else 'cores'],
        capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr[-3000:]
    return result.stdout.split()


def test_the_vehicle_cores_import_without_rosbags_mcap_or_larc_recording() -> None:
    imported = _import_all_without_bag_modules(nodes=False)
    assert {'larc_common.frames', 'larc_common.conversions', 'auv_sim_node.plant',
            'larc_guidance.ffc_los', 'larc_dynamics_ctrl.controller'} <= set(imported)


def test_the_vehicle_nodes_import_without_rosbags_mcap_or_larc_recording() -> None:
    pytest.importorskip('rclpy', reason='the nodes need rclpy from the ROS 2 Jazzy wheels')
    imported = _import_all_without_bag_modules(nodes=True)
    assert {'larc_common.rclpy_adapters', 'auv_sim_node.sim_node', 'larc_guidance.guidance_node',
            'larc_guidance.trajectory_publisher_node',
            'larc_dynamics_ctrl.controller_node'} <= set(imported)


@pytest.mark.parametrize('package', VEHICLE_PACKAGES)
def test_no_vehicle_module_imports_a_bag_module_anywhere(package: str) -> None:
    # Function-level imports too: the blocked import above sees module level only.
    import ast

    for path in (ROOT / 'src' / package / package).rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                names = [node.module]
            else:
                continue
            bad = [n for n in names if n.split('.')[0] in BAG_MODULES]
            assert not bad, f'{path.relative_to(ROOT)}:{node.lineno} imports {bad}'
