"""The trial's node graph: one plan for run_sil.sh and the launch file, and rcl honouring it."""

import ast
import math
from pathlib import Path

from larc_bringup.stack import overrides_document, plan_stack, StackSettings
from larc_common.params import ParameterError
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[3]
CONFIG = ROOT / 'config'
LAUNCH = ROOT / 'src' / 'larc_bringup' / 'launch' / 'larc_sil.launch.py'


def _plan(**kwargs):
    return {p.name: p for p in plan_stack(StackSettings(config_dir=CONFIG,
                                                        bag=Path('/tmp/bag'), **kwargs))}


def test_sim_trial_runs_every_node_on_sim_time_in_lockstep():
    plan = _plan(profile=Path('k1.csv'), controller_type='rc')
    assert list(plan) == ['auv_sim_node', 'trajectory_publisher', 'ffc_los_guidance',
                          'larc_controller', 'larc_recorder']
    sim = plan['auv_sim_node'].overrides
    assert sim['use_sim_time'] is False and sim['lockstep'] is True
    on_sim_time = [p for p in plan.values() if p.overrides.get('use_sim_time')]
    assert len(on_sim_time) == 4
    # One /clock subscription per node on sim time (its time source), plus the trajectory
    # publisher's clock-following one and the recorder's recording one.
    assert sim['start_after_clock_subscribers'] == len(on_sim_time) + 2
    # Guidance, controller and recorder read the odometry; the controller answers it.
    assert sim['start_after_subscribers'] == 3 and sim['start_after_command_publishers'] == 1
    assert plan['ffc_los_guidance'].overrides['profile'] == 'k1.csv'
    assert plan['ffc_los_guidance'].overrides['max_reference_age'] == 0.0
    assert plan['larc_controller'].overrides['controller_type'] == 'rc'
    assert plan['trajectory_publisher'].role == 'done'
    # The plant waits for the stack: the last references may wait for their readers.
    assert plan['trajectory_publisher'].overrides['exit_after_readers'] is True
    assert plan['auv_sim_node'].role == 'simulator'
    assert plan['larc_recorder'].role == 'recorder'
    assert plan['larc_recorder'].overrides['output'] == '/tmp/bag'
    recorder = plan['larc_recorder'].overrides
    assert recorder['subscribe_last'] == ('auv/odometry',)
    # Every topic some node of this trial publishes, the gated one aside.
    assert set(recorder['connect_first']) == {
        '/clock', 'auv/disturbance', 'auv/wrench_command', 'auv/reference', 'auv/path',
        'auv/velocity_setpoint', 'auv/acceleration_setpoint', 'auv/guidance/feedforward',
        'auv/guidance/path_error', 'auv/guidance/attitude_error',
        'auv/controller/parameter_estimates', '/diagnostics'}


def test_real_time_trial_keeps_the_files_pairing_limit():
    plan = _plan(real_time_factor=2.0)
    assert plan['auv_sim_node'].overrides['lockstep'] is False
    assert plan['auv_sim_node'].overrides['real_time_factor'] == 2.0
    assert 'max_reference_age' not in plan['ffc_los_guidance'].overrides
    # On the wall clock the plant would fly on while the trajectory publisher waited.
    assert plan['trajectory_publisher'].overrides['exit_after_readers'] is False


def test_the_trials_latency_goes_to_the_simulator_in_its_own_types(tmp_path):
    plan = _plan(sim_overrides={'command_delay_steps': 2, 'actuator_time_constant': 0.05})
    sim = plan['auv_sim_node'].overrides
    assert sim['command_delay_steps'] == 2 and sim['actuator_time_constant'] == 0.05
    # rclpy refuses an integer for a double parameter and a double for an integer one.
    document = overrides_document(plan['auv_sim_node'])['/auv_sim_node']['ros__parameters']
    assert type(document['command_delay_steps']) is int
    assert type(document['actuator_time_constant']) is float
    for name, process in plan.items():
        if name != 'auv_sim_node':
            assert 'command_delay_steps' not in process.overrides
    assert 'custom_data' not in plan['larc_recorder'].overrides  # rcl cannot type []
    stated = _plan(bag_custom_data={'auv_sim_node.command_delay_steps': '2'})
    assert stated['larc_recorder'].overrides['custom_data'] == (
        'auv_sim_node.command_delay_steps=2',)


def test_a_vehicle_trial_refuses_a_simulator_latency():
    for overrides in ({'command_delay_steps': 2}, {'faults.drop': 0.05}):
        with pytest.raises(ParameterError, match='a command delay, an actuator lag or '
                                                 'odometry faults are simulator settings'):
            _plan(vehicle=True, sim_overrides=overrides)


def test_vehicle_trial_has_no_simulator_and_waits_for_the_driver():
    plan = _plan(vehicle=True)
    assert 'auv_sim_node' not in plan
    assert all(p.overrides.get('use_sim_time', False) is False for p in plan.values())
    trajectory = plan['trajectory_publisher'].overrides
    assert trajectory['trial_start'] < 0.0 and trajectory['odometry_timeout'] > 0.0
    static = [p for p in plan.values() if p.executable == 'static_transform_publisher']
    assert [p.requires for p in static] == [('tf2_ros',), ('tf2_ros',)]
    assert [p.name for p in static] == ['odom_to_odom_ned', 'base_link_to_base_link_fsd']
    # The ENU -> NED and FLU -> FSD half turns, as numbers tf2_ros parses back exactly.
    half = repr(math.sqrt(0.5))
    assert [p.arguments for p in static] == [
        ('--frame-id', 'odom', '--child-frame-id', 'odom_ned', '--qx', half, '--qy', half,
         '--qz', '0.0', '--qw', '0.0'),
        ('--frame-id', 'base_link', '--child-frame-id', 'base_link_fsd', '--qx', '1.0',
         '--qy', '0.0', '--qz', '0.0', '--qw', '0.0')]
    assert list(plan)[-1] == 'larc_recorder'
    recorder = plan['larc_recorder'].overrides
    assert recorder['subscribe_last'] == ('auv/reference',)
    connect_first = set(recorder['connect_first'])
    assert 'auv/odometry' in connect_first  # the driver's
    assert not connect_first & {'/clock', 'auv/disturbance', 'auv/reference', '/tf'}
    assert 'auv/controller/parameter_estimates' not in set(
        _plan(vehicle=True, controller_type='pid')['larc_recorder'].overrides['connect_first'])


def test_unknown_controller_is_refused():
    with pytest.raises(ValueError, match='mpc'):
        _plan(controller_type='mpc')


def test_launch_file_starts_exactly_the_plan():
    """The launch file builds its nodes from plan_stack only, field for field."""
    tree = ast.parse(LAUNCH.read_text(encoding='utf-8'))
    imports = {alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
               and node.module == 'larc_bringup.stack' for alias in node.names}
    assert {'plan_stack', 'StackSettings'} <= imports
    nodes = [call for call in ast.walk(tree) if isinstance(call, ast.Call)
             and isinstance(call.func, ast.Name) and call.func.id in ('Node', 'ExecuteProcess')]
    assert len(nodes) == 1, 'one Node(...) for every planned process, nothing started aside'
    fields = {kw.arg: ast.unparse(kw.value) for kw in nodes[0].keywords}
    for name in ('package', 'executable', 'name'):
        assert fields[name] == f'process.{name}'
    assert 'process.params_files' in fields['parameters']
    assert 'process.overrides' in fields['parameters']
    assert fields['arguments'] == 'list(process.arguments)'
    loops = [node for node in ast.walk(tree) if isinstance(node, ast.For)
             and 'plan_stack' in ast.unparse(node.iter)]
    assert len(loops) == 1 and nodes[0] in list(ast.walk(loops[0]))


def _declared(tmp_path, extra_args, name='trajectory_publisher'):
    rclpy = pytest.importorskip('rclpy', reason='rcl parameter precedence needs rclpy')
    context = rclpy.Context()
    rclpy.init(args=['--ros-args', '--params-file', str(CONFIG / 'larc_guidance.yaml'),
                     *extra_args], context=context)
    try:
        node = rclpy.create_node(name, context=context)
        try:
            return node.declare_parameter('exit_when_complete', False).value
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def test_node_qualified_overrides_win_over_the_shipped_file(tmp_path):
    process = _plan()['trajectory_publisher']
    path = tmp_path / 'overrides.yaml'
    path.write_text(yaml.safe_dump(overrides_document(process)), encoding='utf-8')
    assert _declared(tmp_path, ['--params-file', str(path)]) is True


def test_a_plain_p_override_loses_to_the_files_node_section(tmp_path):
    """Why the plan writes a node-qualified file: rcl prefers the node section to -p."""
    assert _declared(tmp_path, ['-p', 'exit_when_complete:=true']) is False
