"""
The simulator node as a process in a live ROS 2 graph: its interface, errors and notices.

Real rclpy and DDS: the node runs as its console script with the shipped parameter file, a
probe node in the test process looks at the graph and talks to it. Each test has a ROS domain
of its own (see test/ros_graph_helpers.py at the repository root).
"""

import importlib.util
import itertools
import json
import math
from pathlib import Path

from auv_sim_node.config import NODE_NAME, SCHEMA
from larc_common import conversions as cv
from larc_common import topics
from larc_common.state import WrenchCommand
import pytest

pytestmark = pytest.mark.slow  # whole trials or nodes over DDS: seconds each

rclpy = pytest.importorskip(
    'rclpy', reason='the node graph needs rclpy and the Jazzy message packages: run '
    'scripts/setup.sh')


# After rclpy's skip: the helpers import rclpy (the repository's conftest.py puts test/
# on the path).
graph = pytest.importorskip('ros_graph_helpers')
msgs = cv.message_types_from_rclpy()
SIM_FILE = graph.CONFIG / 'auv_sim.yaml'


def _by_node(query, name: str) -> dict[str, list[str]]:
    """Topics and types of ``query`` (publishers or subscribers) of node ``name``, or {}."""
    try:
        return dict(query(name, '/'))
    except rclpy.node.NodeNameNonExistentError:
        return {}


def test_interface_types_frames_qos_and_parameter_descriptions(tmp_path: Path) -> None:
    with graph.RosGraph(tmp_path, domain=201) as ros:
        ros.start('auv_sim_node', SIM_FILE)
        probe = ros.node
        published = {'/clock': 'rosgraph_msgs/msg/Clock',
                     '/auv/odometry': 'nav_msgs/msg/Odometry',
                     '/auv/disturbance': 'geometry_msgs/msg/WrenchStamped'}
        subscribed = {'/auv/wrench_command': 'geometry_msgs/msg/WrenchStamped'}

        def endpoints() -> tuple[dict[str, list[str]], dict[str, list[str]]]:
            return (_by_node(probe.get_publisher_names_and_types_by_node, NODE_NAME),
                    _by_node(probe.get_subscriber_names_and_types_by_node, NODE_NAME))

        ros.spin_until(lambda: set(published) <= set(endpoints()[0])
                       and set(subscribed) <= set(endpoints()[1]), 'the simulator endpoints')
        publishers, subscribers = endpoints()
        for topic, msgtype in published.items():
            assert publishers[topic] == [msgtype]
        for topic, msgtype in subscribed.items():
            assert subscribers[topic] == [msgtype]
        graph_topics = dict(probe.get_topic_names_and_types())
        for topic, msgtype in {**published, **subscribed}.items():
            assert graph_topics[topic] == [msgtype]

        # The contract's CONTROL_QOS. The history depth is not part of DDS discovery data
        # (rmw reports it UNKNOWN for a remote endpoint), so reliability and durability are
        # what the graph can show.
        assert topics.ODOMETRY.qos == topics.CONTROL_QOS
        assert topics.CONTROL_QOS.reliable and not topics.CONTROL_QOS.transient_local
        for topic in published:
            (info,) = probe.get_publishers_info_by_topic(topic)
            assert info.node_name == NODE_NAME
            assert info.qos_profile.reliability == graph.ReliabilityPolicy.RELIABLE, topic
            assert info.qos_profile.durability == graph.DurabilityPolicy.VOLATILE, topic

        clock = ros.subscribe(topics.CLOCK, msgs.Clock)
        odometry = ros.subscribe(topics.ODOMETRY, msgs.Odometry)
        disturbance = ros.subscribe(topics.DISTURBANCE, msgs.WrenchStamped)
        ros.spin_until(lambda: len(odometry) >= 10 and clock and disturbance,
                       'odometry, /clock and the disturbance')
        assert {(m.header.frame_id, m.child_frame_id) for m in odometry} == {
            ('odom_ned', 'base_link_fsd')}
        assert {m.header.frame_id for m in disturbance} == {'base_link_fsd'}
        # One odometry per step of dt, on the simulator's own clock.
        stamps = [cv.seconds(m.header.stamp) for m in odometry[:10]]
        dt = graph.shipped_parameter('auv_sim.yaml', NODE_NAME, 'dt')
        steps = [b - a for a, b in itertools.pairwise(stamps)]
        assert steps == pytest.approx([dt] * 9, abs=1e-6)
        clock_ns = {cv.nanoseconds(m.clock) for m in clock}
        assert any(cv.nanoseconds(m.header.stamp) in clock_ns for m in odometry)

        names = [spec.name for spec in SCHEMA]
        descriptors = ros.describe_parameters(NODE_NAME, names)
        assert set(descriptors) == set(names)
        for spec in SCHEMA:
            descriptor = descriptors[spec.name]
            assert descriptor.description == spec.description != '', spec.name
        (dt_range,) = descriptors['dt'].floating_point_range
        assert 0.0 < dt_range.from_value <= dt <= dt_range.to_value
        assert dt_range.step == 0.0  # no grid: any step within the range
        assert descriptors['dt'].type == graph.ParameterType.PARAMETER_DOUBLE
        assert descriptors['lockstep'].type == graph.ParameterType.PARAMETER_BOOL
        assert descriptors['vehicle.m11'].floating_point_range[0].from_value > 0.0


@pytest.mark.parametrize(('value', 'domain', 'says'), [
    (1, 202, 'write 1.0, not 1'),
    (-1.0, 203, 'out of range'),
], ids=['integer', 'negative'])
def test_bad_parameter_exits_1_with_one_line(tmp_path: Path, value: float, domain: int,
                                             says: str) -> None:
    override = graph.params_file(tmp_path, NODE_NAME, {'dt': value})
    result = graph.run_to_exit('auv_sim_node', SIM_FILE, override, tmp_path=tmp_path,
                               domain=domain)
    assert result.returncode == 1, result.stderr
    (line,) = result.stderr.splitlines()
    assert line.startswith(f'{NODE_NAME}: parameter dt ')
    assert says in line
    assert 'Traceback' not in result.stdout + result.stderr


def test_a_file_without_the_step_and_a_thrust_limit_names_both(tmp_path: Path) -> None:
    unsafe = graph.shipped_without(tmp_path, 'auv_sim.yaml', 'dt', 'vehicle.tau2_max')
    result = graph.run_to_exit('auv_sim_node', unsafe, tmp_path=tmp_path, domain=206)
    assert result.returncode == 1, result.stderr
    (line,) = result.stderr.splitlines()
    assert line.startswith(f'{NODE_NAME}: node {NODE_NAME} lacks 2 parameters without a '
                           'default: dt, vehicle.tau2_max; ')
    assert 'Traceback' not in result.stdout + result.stderr


def _terminal_surge_speed(tau1: float) -> float:
    """Steady surge speed under thrust ``tau1`` [N]: tau1 = d_u u + d_uu u^2 (seed eq. (3))."""
    d_u = graph.shipped_parameter('auv_sim.yaml', NODE_NAME, 'vehicle.d_u')
    d_uu = graph.shipped_parameter('auv_sim.yaml', NODE_NAME, 'vehicle.d_uu')
    return (-d_u + math.sqrt(d_u ** 2 + 4.0 * d_uu * tau1)) / (2.0 * d_uu)


def test_non_finite_command_is_refused_and_the_last_valid_one_held(tmp_path: Path) -> None:
    tau1 = 5.0  # [N]
    with graph.RosGraph(tmp_path, domain=204) as ros:
        faster = graph.params_file(tmp_path, NODE_NAME, {'real_time_factor': 5.0})
        sim = ros.start('auv_sim_node', SIM_FILE, faster)
        command_pub = ros.publisher(topics.WRENCH_COMMAND, msgs.WrenchStamped)
        odometry = ros.subscribe(topics.ODOMETRY, msgs.Odometry)
        ros.wait_matched(command_pub, odometry)
        ros.spin_until(lambda: odometry, 'odometry')

        def sim_time() -> float:
            return cv.seconds(odometry[-1].header.stamp)

        def command(value: float) -> bool:
            command_pub.publish(cv.command_msg(msgs, sim_time(),
                                               WrenchCommand(value, 0.0, 0.0)))
            ros.spin_for(0.02)
            return True

        t_nan = sim_time() + 2.0
        ros.spin_until(lambda: command(tau1) and sim_time() >= t_nan,
                       'two seconds of simulation under thrust')
        first = len(odometry)
        for _ in range(5):
            command(math.nan)
        ros.spin_until(lambda: 'refused a non-finite wrench command' in sim.output,
                       'the refusal in the log', graph.REPLY_TIMEOUT_S)
        # Five seconds, many time constants m11 / (d_u + 2 d_uu u) = 0.6 s, past the NaNs:
        # at the terminal speed of the held thrust, neither coasting to rest (0.23 m/s by
        # then under drag alone) nor NaN.
        ros.spin_until(lambda: sim_time() >= t_nan + 5.0, 'five seconds more')
        for message in odometry:
            state = cv.state_from_odometry(message)
            assert all(math.isfinite(x) for x in (*state.eta, *state.nu)), state
        u_after_nan = [m.twist.twist.linear.x for m in odometry[first:]]
        assert u_after_nan[-1] == pytest.approx(_terminal_surge_speed(tau1), rel=0.02)
        assert min(u_after_nan) > 0.5 * _terminal_surge_speed(tau1)
    assert sim.output.count('refused a non-finite wrench command') == 1  # throttled


@pytest.mark.skipif(importlib.util.find_spec('tf2_msgs') is not None,
                    reason='tf2_msgs is installed: the simulator publishes TF')
def test_without_tf2_msgs_the_node_says_once_that_tf_is_off(tmp_path: Path) -> None:
    with graph.RosGraph(tmp_path, domain=205) as ros:
        sim = ros.start('auv_sim_node', SIM_FILE)
        odometry = ros.subscribe(topics.ODOMETRY, msgs.Odometry)
        ros.spin_until(lambda: len(odometry) >= 50, 'half a second of odometry')
        assert '/tf' not in dict(ros.node.get_topic_names_and_types())
    assert sim.stop() == 0
    assert sim.output.count('TF is off') == 1
    assert 'tf2_msgs is not installed' in sim.output


def test_lockstep_waits_for_the_recorder_and_names_it_when_it_stops(tmp_path: Path) -> None:
    with graph.RosGraph(tmp_path, domain=207) as ros:
        # The start gate: t = 0 goes out once this probe listens and publishes commands.
        report = tmp_path / 'timing.json'
        paced = graph.params_file(tmp_path, NODE_NAME, {
            'lockstep': True, 'max_recorder_lag': 0.05, 'lockstep_timeout': 3.0,
            'start_after_subscribers': 1, 'start_after_command_publishers': 1,
            'timing_report': str(report)})
        sim = ros.start('auv_sim_node', SIM_FILE, paced)
        command_pub = ros.publisher(topics.WRENCH_COMMAND, msgs.WrenchStamped)
        progress_pub = ros.publisher(topics.RECORDER_PROGRESS, msgs.Header)
        odometry = ros.subscribe(topics.ODOMETRY, msgs.Odometry)
        ros.wait_matched(command_pub, progress_pub, odometry)

        def answer() -> None:  # the controller: a command of each odometry's stamp
            for message in odometry[len(answered):]:
                answered.append(message)
                command_pub.publish(cv.command_msg(msgs, cv.seconds(message.header.stamp),
                                                   WrenchCommand(1.0, 0.0, 0.0)))

        answered: list = []
        ros.spin_until(lambda: answer() or len(odometry) >= 7, 'the first 0.06 s')
        ros.spin_for(0.5)
        answer()
        ros.spin_for(0.5)
        # The step from t = 0.06 s would run 0.06 s ahead of a recording that reported
        # nothing: it waits.
        assert cv.seconds(odometry[-1].header.stamp) == pytest.approx(0.06)
        # Reported twice (a recorder may repeat itself): the held step goes once, and the
        # next one still waits for its own command.
        progress_pub.publish(msgs.Header(stamp=odometry[-1].header.stamp))
        progress_pub.publish(msgs.Header(stamp=odometry[-1].header.stamp))
        ros.spin_until(lambda: answer() or cv.seconds(odometry[-1].header.stamp) >= 0.12,
                       'the steps the recorder allows')
        ros.spin_for(0.5)
        answer()
        ros.spin_for(0.5)
        assert cv.seconds(odometry[-1].header.stamp) == pytest.approx(0.12)
        # No more progress: after lockstep_timeout the simulator ends, naming the recorder.
        assert sim.process.wait(timeout=10.0) == 1, sim.output
    assert 'the recorder reported no progress past t = 0.060 s within 3 s' in sim.output
    timing = json.loads(report.read_text())
    assert timing['steps'] == 12 and timing['late_steps'] == 0
