"""
The controller node as a process in a live ROS 2 graph, on sim time: lockstep and watchdog.

The test process plays simulator and guidance: it publishes ``/clock``, the odometry and both
setpoints with one stamp per step, and reads the wrench commands and ``/diagnostics``. Each
test has a ROS domain of its own (see test/ros_graph_helpers.py at the repository root).
"""

from pathlib import Path

from larc_common import conversions as cv
from larc_common import topics
from larc_common.state import VehicleState
from larc_dynamics_ctrl.config import NODE_NAME, SCHEMA
import pytest

pytestmark = pytest.mark.slow  # whole trials or nodes over DDS: seconds each

rclpy = pytest.importorskip(
    'rclpy', reason='the node graph needs rclpy and the Jazzy message packages: run '
    'scripts/setup.sh')


# After rclpy's skip: the helpers import rclpy (the repository's conftest.py puts test/
# on the path).
graph = pytest.importorskip('ros_graph_helpers')
msgs = cv.message_types_from_rclpy()
CONTROLLER_FILE = graph.CONFIG / 'larc_dynamics_ctrl.yaml'
STEP_NS = 10_000_000  # 100 Hz of sim time
NS = 1_000_000_000


def _time(ns: int):
    return msgs.Time(sec=ns // NS, nanosec=ns % NS)


class _Loop:
    """Simulator and guidance for the controller: one stamp of clock, odometry, setpoints."""

    def __init__(self, ros) -> None:
        self.ros = ros
        self.clock = ros.publisher(topics.CLOCK, msgs.Clock)
        self.odometry = ros.publisher(topics.ODOMETRY, msgs.Odometry)
        self.velocity = ros.publisher(topics.VELOCITY_SETPOINT, msgs.TwistStamped)
        self.acceleration = ros.publisher(topics.ACCELERATION_SETPOINT, msgs.AccelStamped)
        self.wrenches = ros.subscribe(topics.WRENCH_COMMAND, msgs.WrenchStamped)
        self.diagnostics = ros.subscribe(topics.DIAGNOSTICS, msgs.DiagnosticArray)

    def connect(self) -> None:
        self.ros.wait_matched(self.clock, self.odometry, self.velocity, self.acceleration,
                              self.wrenches, self.diagnostics)

    def tick(self, ns: int) -> None:
        self.clock.publish(msgs.Clock(clock=_time(ns)))

    def step(self, ns: int) -> object:
        """Publish the clock and the inputs stamped ``ns``; return the command of that stamp."""
        self.tick(ns)
        t = ns * 1e-9
        odometry = cv.odometry_msg(msgs, VehicleState(t=t, eta=(0.0, 0.0, 5.0, 0.0, 0.0),
                                                      nu=(1.2, 0.0, 0.0, 0.0, 0.05)))
        acceleration = cv.acceleration_setpoint_msg(msgs, t, 0.0, 0.0, 0.0)
        velocity = cv.velocity_setpoint_msg(msgs, t, 1.35, 0.0, 0.1)
        for message in (odometry, acceleration, velocity):
            message.header.stamp = _time(ns)
        # In guidance's order: odometry, then the acceleration, then the velocity setpoint.
        self.odometry.publish(odometry)
        self.acceleration.publish(acceleration)
        self.velocity.publish(velocity)
        self.ros.spin_until(lambda: any(cv.nanoseconds(w.header.stamp) == ns
                                        for w in self.wrenches),
                            f'the wrench command stamped {ns} ns', graph.REPLY_TIMEOUT_S)
        (command,) = [w for w in self.wrenches if cv.nanoseconds(w.header.stamp) == ns]
        return command


def _level(array) -> bytes:
    (status,) = array.status
    return status.level


def _value(array, key: str) -> str:
    (status,) = array.status
    (value,) = [kv.value for kv in status.values if kv.key == key]
    return value


def _is_zero(wrench) -> bool:
    w = wrench.wrench
    return (w.force.x, w.torque.y, w.torque.z) == (0.0, 0.0, 0.0)


def test_watchdog_zeroes_the_wrench_on_stale_odometry_and_control_resumes(
        tmp_path: Path) -> None:
    stale = graph.shipped_parameter('larc_dynamics_ctrl.yaml', NODE_NAME, 'stale_timeout')
    stale_ns = round(stale * NS)
    # The watchdog timer runs every stale_timeout / 2 of the node's clock (sim time) and
    # zeroes the command once no step happened for stale_timeout: by then, one period late
    # at most.
    bound_ns = round(1.5 * stale * NS)
    sim_time = graph.params_file(tmp_path, NODE_NAME, {'use_sim_time': True})
    ok, error = msgs.DiagnosticStatus.OK, msgs.DiagnosticStatus.ERROR
    with graph.RosGraph(tmp_path, domain=210) as ros:
        ros.start('larc_controller', CONTROLLER_FILE, sim_time)
        loop = _Loop(ros)
        loop.connect()

        # The clock alone wakes the watchdog: no odometry yet, so a zero command, WARN.
        ticks = iter(range(10 * NS, 20 * NS, STEP_NS))

        def tick() -> bool:
            loop.tick(next(ticks))
            ros.spin_for(0.01)
            return bool(loop.wrenches and loop.diagnostics)

        ros.spin_until(tick, 'the command and status before any odometry',
                       graph.REPLY_TIMEOUT_S)
        waiting = loop.wrenches[0]
        assert _is_zero(waiting)
        assert _level(loop.diagnostics[0]) == msgs.DiagnosticStatus.WARN
        start_ns = next(ticks)
        steps = [start_ns + k * STEP_NS for k in range(100)]  # 1 s of sim time
        for ns in steps:
            command = loop.step(ns)
            assert command.header.frame_id == 'base_link_fsd'
            # Below the surge setpoint: thrust forward, and yaw towards r_d.
            assert command.wrench.force.x > 0.0 and command.wrench.torque.z > 0.0, ns
        ros.spin_until(lambda: any(_level(d) == ok for d in loop.diagnostics),
                       'an OK diagnostic while controlling', graph.REPLY_TIMEOUT_S)

        # Odometry (and with it guidance) stops; the clock runs on to the bound and holds.
        last_ns = steps[-1]
        wrenches_before, diagnostics_before = len(loop.wrenches), len(loop.diagnostics)
        ns = last_ns
        while ns < last_ns + bound_ns:
            ns = min(ns + STEP_NS, last_ns + bound_ns)
            loop.tick(ns)
            ros.spin_for(0.01)
        ros.spin_until(lambda: len(loop.wrenches) > wrenches_before
                       and any(_level(d) == error for d in loop.diagnostics[diagnostics_before:]),
                       f'a zero wrench by {bound_ns * 1e-9:g} s of sim time after the last '
                       'odometry, and an ERROR diagnostic', graph.REPLY_TIMEOUT_S)
        watchdog = loop.wrenches[wrenches_before:]
        assert all(_is_zero(w) for w in watchdog)
        # Not before the odometry is stale_timeout old (exactly that old counts as stale
        # where the float seconds of the stamps round up), and by the bound.
        assert last_ns + stale_ns <= cv.nanoseconds(watchdog[0].header.stamp) <= (
            last_ns + bound_ns)
        (report,) = [d for d in loop.diagnostics[diagnostics_before:] if _level(d) == error]
        assert float(_value(report, 'odometry_age_s')) >= stale

        # Odometry and setpoints are back: control resumes by itself, and says so.
        wrenches_before, diagnostics_before = len(loop.wrenches), len(loop.diagnostics)
        for k in range(1, 31):
            command = loop.step(ns + k * STEP_NS)
            assert not _is_zero(command)
        assert len(loop.wrenches) == wrenches_before + 30  # one command per odometry
        ros.spin_until(lambda: any(_level(d) == ok for d in loop.diagnostics[diagnostics_before:]),
                       'an OK diagnostic after the resumption', graph.REPLY_TIMEOUT_S)


def test_declared_parameters_have_descriptions_and_ranges(tmp_path: Path) -> None:
    with graph.RosGraph(tmp_path, domain=211) as ros:
        ros.start('larc_controller', CONTROLLER_FILE)
        names = [spec.name for spec in SCHEMA]
        descriptors = ros.describe_parameters(NODE_NAME, names)
    assert set(descriptors) == set(names)
    for spec in SCHEMA:
        assert descriptors[spec.name].description == spec.description != '', spec.name
    (stale_range,) = descriptors['stale_timeout'].floating_point_range
    stale = graph.shipped_parameter('larc_dynamics_ctrl.yaml', NODE_NAME, 'stale_timeout')
    assert 0.0 < stale_range.from_value <= stale <= stale_range.to_value
    assert descriptors['controller_type'].type == graph.ParameterType.PARAMETER_STRING
    assert 'arc' in descriptors['controller_type'].description


def test_unknown_controller_type_exits_1_with_one_line(tmp_path: Path) -> None:
    override = graph.params_file(tmp_path, NODE_NAME, {'controller_type': 'mpc'})
    result = graph.run_to_exit('larc_controller', CONTROLLER_FILE, override,
                               tmp_path=tmp_path, domain=212)
    assert result.returncode == 1, result.stderr
    (line,) = result.stderr.splitlines()
    assert line.startswith(f'{NODE_NAME}: controller_type ')
    assert "'mpc'" in line
    assert 'Traceback' not in result.stdout + result.stderr


def test_a_file_without_the_period_a_limit_and_a_coefficient_names_all_three(
        tmp_path: Path) -> None:
    unsafe = graph.shipped_without(tmp_path, 'larc_dynamics_ctrl.yaml', 'control_period',
                                   'vehicle.tau1_max', 'model.d_q.nominal')
    result = graph.run_to_exit('larc_controller', unsafe, tmp_path=tmp_path, domain=213)
    assert result.returncode == 1, result.stderr
    (line,) = result.stderr.splitlines()
    assert line.startswith(f'{NODE_NAME}: node {NODE_NAME} lacks 3 parameters without a '
                           'default: control_period, model.d_q.nominal, vehicle.tau1_max; ')
    assert 'Traceback' not in result.stdout + result.stderr


def test_the_node_logs_which_parameters_took_their_defaults(tmp_path: Path) -> None:
    lean = graph.shipped_without(tmp_path, 'larc_dynamics_ctrl.yaml', 'stale_timeout',
                                 'estimates_period')
    with graph.RosGraph(tmp_path, domain=214) as ros:
        node = ros.start('larc_controller', lean)
        said = f'2 of {len(SCHEMA)} parameters took their defaults: stale_timeout, ' \
               'estimates_period'
        ros.spin_until(lambda: said in node.output, 'the defaults line', graph.REPLY_TIMEOUT_S)
        # The defaults are what the node runs with, and what it reports to the graph.
        assert 'zero wrench after 0.2 s without odometry' in node.output
