"""
The trajectory publisher and FFC-LOS guidance as processes in a live ROS 2 graph.

The test process plays the simulator: it publishes ``/clock`` (to the trajectory publisher
on sim time) or the odometry and reference (to guidance), and reads what comes back. Each
test has a ROS domain of its own (see test/ros_graph_helpers.py at the repository root).
"""

import math
from pathlib import Path

from larc_common import conversions as cv
from larc_common import topics
from larc_common.params import load_parameters
from larc_common.state import VehicleState
from larc_guidance.config import (
    build_trajectory,
    GUIDANCE_NODE,
    PUBLISHER_NODE,
    PUBLISHER_SCHEMA,
)
from larc_guidance.messages import reference_msg
import pytest

pytestmark = pytest.mark.slow  # whole trials or nodes over DDS: seconds each

rclpy = pytest.importorskip(
    'rclpy', reason='the node graph needs rclpy and the Jazzy message packages: run '
    'scripts/setup.sh')


# After rclpy's skip: the helpers import rclpy (the repository's conftest.py puts test/
# on the path).
graph = pytest.importorskip('ros_graph_helpers')
msgs = cv.message_types_from_rclpy()
GUIDANCE_FILE = graph.CONFIG / 'larc_guidance.yaml'
TRAJECTORY = build_trajectory(load_parameters(PUBLISHER_SCHEMA, GUIDANCE_FILE, PUBLISHER_NODE))
"""The route of the shipped file, from the core, to compare the nodes against."""
STEP_NS = 10_000_000  # the shipped rate, 100 Hz
NS = 1_000_000_000


def _time(ns: int):
    return msgs.Time(sec=ns // NS, nanosec=ns % NS)


def _seconds_of_duration(duration) -> float:
    return duration.sec + duration.nanosec * 1e-9


def test_trajectory_publisher_follows_the_clock_and_latches_the_path(tmp_path: Path) -> None:
    on_sim_time = graph.params_file(tmp_path, PUBLISHER_NODE,
                                    {'use_sim_time': True, 'trial_start': 0.0})
    with graph.RosGraph(tmp_path, domain=220) as ros:
        ros.start('trajectory_publisher', GUIDANCE_FILE, on_sim_time)
        clock = ros.publisher(topics.CLOCK, msgs.Clock)
        references = ros.subscribe(topics.REFERENCE, msgs.MultiDOFJointTrajectory)
        ros.wait_matched(references)
        # Its time source and its own clock-following subscription.
        ros.wait_matched(clock, minimum=2)

        def stamps() -> list[int]:
            return [cv.nanoseconds(r.header.stamp) for r in references]

        grid = [k * STEP_NS for k in range(41)]  # 0.00, 0.01, ... 0.40 s
        for ns in grid:
            clock.publish(msgs.Clock(clock=_time(ns)))
            if ns == 20 * STEP_NS:
                # A repeated clock value and one between grid points: no reference.
                clock.publish(msgs.Clock(clock=_time(ns)))
                clock.publish(msgs.Clock(clock=_time(ns + STEP_NS // 2)))
            # Each clock value brings the reference of the next one, before its time.
            ros.spin_until(lambda ns=ns: ns + STEP_NS in stamps(),
                           f'the reference at {ns + STEP_NS} ns', graph.REPLY_TIMEOUT_S)
        ros.spin_for(0.2)
        # One per clock value, in order, each a step ahead: the first clock value brings
        # its own reference and the next one's, every later one the next one's.
        assert stamps() == [*grid, grid[-1] + STEP_NS]
        for reference in references:
            t = cv.seconds(reference.header.stamp)
            (point,) = reference.points
            assert _seconds_of_duration(point.time_from_start) == pytest.approx(t, abs=1e-9)
            assert reference.header.frame_id == 'odom_ned'
            assert list(reference.joint_names) == ['base_link_fsd']
            p = point.transforms[0].translation
            assert (p.x, p.y, p.z) == pytest.approx(TRAJECTORY.sample(t).position, abs=1e-9)

        # Published once at start-up; a subscriber that joins now still gets it.
        paths = ros.subscribe(topics.PATH, msgs.Path)
        ros.spin_until(lambda: paths, 'the latched auv/path', graph.REPLY_TIMEOUT_S)
    (path,) = paths
    resolution = graph.shipped_parameter('larc_guidance.yaml', PUBLISHER_NODE,
                                         'path_resolution')
    assert path.header.frame_id == 'odom_ned'
    assert len(path.poses) == math.ceil(TRAJECTORY.duration / resolution) + 1
    assert cv.seconds(path.poses[-1].header.stamp) == pytest.approx(TRAJECTORY.duration)
    end = path.poses[-1].pose.position
    assert (end.x, end.y, end.z) == pytest.approx(
        TRAJECTORY.sample(TRAJECTORY.duration).position, abs=1e-9)


def _odometry_on_the_route(ns: int, trial_t: float):
    sample = TRAJECTORY.sample(trial_t)
    odometry = cv.odometry_msg(msgs, VehicleState(
        t=ns * 1e-9, eta=(*sample.position, sample.theta_d, sample.psi_d),
        nu=(1.0, 0.0, 0.0, 0.0, 0.0)))
    odometry.header.stamp = _time(ns)
    return odometry


def _reference(ns: int, trial_t: float):
    reference = reference_msg(msgs, ns * 1e-9, TRAJECTORY.sample(trial_t))
    reference.header.stamp = _time(ns)
    return reference


def test_guidance_answers_odometry_with_setpoints_of_exactly_its_stamp(tmp_path: Path) -> None:
    gains = {name: graph.shipped_parameter('larc_guidance.yaml', GUIDANCE_NODE, f'gains.{name}')
             for name in ('u_min', 'u_max', 'q_max', 'r_max')}
    with graph.RosGraph(tmp_path, domain=221) as ros:
        guidance = ros.start('ffc_los_guidance', GUIDANCE_FILE)
        reference_pub = ros.publisher(topics.REFERENCE, msgs.MultiDOFJointTrajectory)
        odometry_pub = ros.publisher(topics.ODOMETRY, msgs.Odometry)
        velocities = ros.subscribe(topics.VELOCITY_SETPOINT, msgs.TwistStamped)
        accelerations = ros.subscribe(topics.ACCELERATION_SETPOINT, msgs.AccelStamped)
        ros.wait_matched(reference_pub, odometry_pub, velocities, accelerations)

        def answered(ns: int) -> bool:
            return (any(cv.nanoseconds(m.header.stamp) == ns for m in velocities)
                    and any(cv.nanoseconds(m.header.stamp) == ns for m in accelerations))

        # A wall-clock stamp with nanoseconds (a vehicle): float seconds would move it.
        first = 1_765_620_000 * NS + 123_456_789
        # Sent until answered: guidance's side may not have matched the probe yet, and a
        # repeat changes nothing (one answer per stamp, asserted below).
        ros.publish_until([(reference_pub, _reference(first, 10.0)),
                           (odometry_pub, _odometry_on_the_route(first, 10.0))],
                          lambda: answered(first), 'the setpoints of the odometry')

        # Odometry a second later, beyond max_reference_age of the newest reference: held
        # back until the reference of that time comes, then served with its own stamp.
        second = first + NS
        odometry_pub.publish(_odometry_on_the_route(second, 11.0))
        ros.spin_until(lambda: 'holding the setpoints back' in guidance.output,
                       'the warning about the stale reference', graph.REPLY_TIMEOUT_S)
        assert not answered(second)
        reference_pub.publish(_reference(second, 11.0))
        ros.spin_until(lambda: answered(second), 'the setpoints of the held odometry',
                       graph.REPLY_TIMEOUT_S)
        ros.spin_for(0.1)
    assert [cv.nanoseconds(m.header.stamp) for m in velocities] == [first, second]
    assert [cv.nanoseconds(m.header.stamp) for m in accelerations] == [first, second]
    for message in (*velocities, *accelerations):
        assert message.header.frame_id == 'base_link_fsd'
    for velocity in velocities:
        twist = velocity.twist
        assert gains['u_min'] <= twist.linear.x <= gains['u_max']
        assert abs(twist.angular.y) <= gains['q_max'] and abs(twist.angular.z) <= gains['r_max']
    for acceleration in accelerations:
        accel = acceleration.accel
        assert all(math.isfinite(x) for x in (accel.linear.x, accel.angular.y, accel.angular.z))


def test_missing_profile_exits_1_with_one_line(tmp_path: Path) -> None:
    missing = tmp_path / 'k1.profile.csv'
    override = graph.params_file(tmp_path, GUIDANCE_NODE, {'profile': str(missing)})
    result = graph.run_to_exit('ffc_los_guidance', GUIDANCE_FILE, override,
                               tmp_path=tmp_path, domain=222)
    assert result.returncode == 1, result.stderr
    (line,) = result.stderr.splitlines()
    assert line.startswith(f'{GUIDANCE_NODE}: cannot read profile {missing}')
    assert 'Traceback' not in result.stdout + result.stderr


@pytest.mark.parametrize(('name', 'domain'), [('trajectory_publisher', 223),
                                              ('ffc_los_guidance', 224)])
def test_a_route_without_its_cage_radius_is_refused_by_both_nodes(
        tmp_path: Path, name: str, domain: int) -> None:
    unsafe = graph.shipped_without(tmp_path, 'larc_guidance.yaml', 'trajectory.cage_radius')
    result = graph.run_to_exit(name, unsafe, tmp_path=tmp_path, domain=domain)
    assert result.returncode == 1, result.stderr
    (line,) = result.stderr.splitlines()
    assert line.startswith(f'{name}: node {name} lacks parameter without a default: '
                           'trajectory.cage_radius; ')
    assert 'Traceback' not in result.stdout + result.stderr
