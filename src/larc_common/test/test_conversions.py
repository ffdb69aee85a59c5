"""Message conversions, on the rosbags typestore classes for ROS 2 Jazzy."""

import math

from larc_common import conversions as cv
from larc_common import frames
from larc_common.state import VehicleState, WrenchCommand
import numpy as np
import pytest
from rosbags.typesys import get_typestore, Stores
from scipy.spatial.transform import Rotation

STORE = get_typestore(Stores.ROS2_JAZZY)
TYPES = cv.message_types_from_typestore(STORE)
STATE = VehicleState(t=123.45, eta=(9.7, -1.5, 3.2, 0.12, 2.9), nu=(1.3, -0.05, 0.02, 0.01, 0.14))


def roundtrip(msg):
    """Serialise to CDR and back, as a bag writer and reader would."""
    data = STORE.serialize_cdr(msg, msg.__msgtype__)
    return STORE.deserialize_cdr(data, msg.__msgtype__)


def test_stamps_round_to_the_nanosecond_and_carry_seconds() -> None:
    stamp = cv.stamp(TYPES, 1.9999999999)
    assert (stamp.sec, stamp.nanosec) == (2, 0)
    stamp = cv.stamp(TYPES, 600.01)
    assert (stamp.sec, stamp.nanosec) == (600, 10_000_000)
    assert cv.seconds(stamp) == pytest.approx(600.01, abs=1e-9)
    assert cv.nanoseconds(stamp) == 600_010_000_000
    for bad in (-0.1, math.nan, math.inf):
        with pytest.raises(ValueError, match='ROS time'):
            cv.stamp(TYPES, bad)


def test_odometry_round_trips_through_cdr() -> None:
    msg = cv.odometry_msg(TYPES, STATE, pose_variance=(0.01,) * 6)
    assert msg.__msgtype__ == 'nav_msgs/msg/Odometry'
    assert (msg.header.frame_id, msg.child_frame_id) == ('odom_ned', 'base_link_fsd')
    back = cv.state_from_odometry(roundtrip(msg))
    assert back.t == pytest.approx(STATE.t, abs=1e-9)
    assert back.eta == pytest.approx(STATE.eta, abs=1e-12)
    assert back.nu == pytest.approx(STATE.nu, abs=1e-15)
    assert msg.pose.covariance.reshape(6, 6)[2, 2] == 0.01


def test_odometry_orientation_is_the_zyx_attitude_in_ned() -> None:
    msg = cv.odometry_msg(TYPES, STATE)
    o = msg.pose.pose.orientation
    nose = Rotation.from_quat((o.x, o.y, o.z, o.w)).apply((1.0, 0.0, 0.0))
    theta, psi = STATE.eta[3], STATE.eta[4]
    # The nose points along (cos psi cos theta, sin psi cos theta, -sin theta) in NED.
    assert tuple(nose) == pytest.approx((math.cos(psi) * math.cos(theta),
                                         math.sin(psi) * math.cos(theta), -math.sin(theta)))


def test_rep105_odometry_is_converted_to_ned_fsd() -> None:
    position, orientation = frames.pose_ned_fsd_to_enu_flu(
        STATE.eta[:3], frames.euler_zyx_to_quaternion(0.0, STATE.eta[3], STATE.eta[4]))
    u, v, w, q, r = STATE.nu
    linear, angular = (u, -v, -w), (0.0, -q, -r)  # FSD -> FLU: y and z flip
    msg = cv.odometry_msg(TYPES, STATE)
    msg.header.frame_id, msg.child_frame_id = 'odom', 'base_link'
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y, p.z = position
    o.x, o.y, o.z, o.w = orientation
    t = msg.twist.twist
    t.linear.x, t.linear.y, t.linear.z = linear
    t.angular.x, t.angular.y, t.angular.z = angular
    back = cv.state_from_odometry(msg)
    assert back.eta == pytest.approx(STATE.eta, abs=1e-12)
    assert back.nu == pytest.approx(STATE.nu, abs=1e-15)


def test_odometry_in_an_unknown_frame_is_refused() -> None:
    msg = cv.odometry_msg(TYPES, STATE)
    msg.header.frame_id = 'map'
    with pytest.raises(cv.FrameError, match=r"'map'.*odom_ned"):
        cv.state_from_odometry(msg)


def test_wrench_command_layout_and_frames() -> None:
    msg = roundtrip(cv.command_msg(TYPES, 1.0, WrenchCommand(5.0, -0.3, 0.2)))
    assert msg.header.frame_id == 'base_link_fsd'
    assert (msg.wrench.force.x, msg.wrench.torque.y, msg.wrench.torque.z) == (5.0, -0.3, 0.2)
    assert cv.command_from_msg(msg) == WrenchCommand(5.0, -0.3, 0.2)
    msg.header.frame_id = 'base_link'  # FLU: pitch and yaw moments change sign
    assert cv.command_from_msg(msg) == WrenchCommand(5.0, 0.3, -0.2)
    msg.header.frame_id = ''
    assert cv.command_from_msg(msg) == WrenchCommand(5.0, -0.3, 0.2)
    msg.header.frame_id = 'odom'
    with pytest.raises(cv.FrameError, match="'odom'"):
        cv.command_from_msg(msg)


def test_disturbance_and_clock_messages() -> None:
    msg = roundtrip(cv.disturbance_msg(TYPES, 100.0, (1.0, 2.0, 3.0, 4.0, 5.0)))
    w = msg.wrench
    assert (w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z) == (
        1.0, 2.0, 3.0, 0.0, 4.0, 5.0)
    clock = roundtrip(cv.clock_msg(TYPES, 2.5))
    assert (clock.clock.sec, clock.clock.nanosec) == (2, 500_000_000)


def _matrix(t) -> np.ndarray:
    r = t.transform.rotation
    matrix: np.ndarray = Rotation.from_quat((r.x, r.y, r.z, r.w)).as_matrix()
    return matrix


def test_static_transforms_map_ned_and_fsd_axes_onto_enu_and_flu() -> None:
    odom_ned, base_link_fsd = cv.static_frame_transforms(TYPES)
    assert (odom_ned.header.frame_id, odom_ned.child_frame_id) == ('odom', 'odom_ned')
    # North, east, down of odom_ned seen from ENU odom: +y, +x, -z.
    np.testing.assert_allclose(_matrix(odom_ned), [[0, 1, 0], [1, 0, 0], [0, 0, -1]],
                               atol=1e-15)
    assert (base_link_fsd.header.frame_id, base_link_fsd.child_frame_id) == (
        'base_link', 'base_link_fsd')
    np.testing.assert_allclose(_matrix(base_link_fsd), np.diag([1, -1, -1]), atol=1e-15)
    tf = roundtrip(TYPES.TFMessage(transforms=[odom_ned, base_link_fsd]))
    assert [t.child_frame_id for t in tf.transforms] == ['odom_ned', 'base_link_fsd']


def test_body_transform_closes_the_tf_tree() -> None:
    # odom -> base_link composed with base_link -> base_link_fsd must equal
    # odom -> odom_ned composed with the NED/FSD pose of the odometry.
    body = cv.body_transform(TYPES, STATE)
    assert (body.header.frame_id, body.child_frame_id) == ('odom', 'base_link')
    odom_ned, base_link_fsd = cv.static_frame_transforms(TYPES)
    odom = cv.odometry_msg(TYPES, STATE)
    o = odom.pose.pose.orientation
    via_body = _matrix(body) @ _matrix(base_link_fsd)
    via_ned = _matrix(odom_ned) @ Rotation.from_quat((o.x, o.y, o.z, o.w)).as_matrix()
    np.testing.assert_allclose(via_body, via_ned, atol=1e-12)
    translation = body.transform.translation
    np.testing.assert_allclose([translation.x, translation.y, translation.z],
                               _matrix(odom_ned) @ np.array(STATE.eta[:3]), atol=1e-12)


def test_setpoints_round_trip_and_refuse_other_frames() -> None:
    velocity = roundtrip(cv.velocity_setpoint_msg(TYPES, 10.0, 1.2, -0.01, 0.14))
    assert cv.setpoint_from_msg(velocity) == pytest.approx((10.0, 1.2, -0.01, 0.14))
    accel = roundtrip(cv.acceleration_setpoint_msg(TYPES, 10.0, 0.1, 0.02, -0.03))
    assert accel.__msgtype__ == 'geometry_msgs/msg/AccelStamped'
    assert cv.setpoint_from_msg(accel) == pytest.approx((10.0, 0.1, 0.02, -0.03))
    velocity.header.frame_id = 'base_link'
    with pytest.raises(cv.FrameError, match='base_link_fsd'):
        cv.setpoint_from_msg(velocity)


def test_every_bundled_type_is_the_jazzy_type_of_its_name() -> None:
    rclpy_names = cv.message_types_from_typestore(STORE)
    for field in rclpy_names.__dataclass_fields__:
        if field != 'float64_sequence':
            assert getattr(rclpy_names, field).__msgtype__.endswith('/' + field)


def test_float64_sequences_take_the_type_each_message_library_accepts() -> None:
    import array

    from larc_common.conversions import _array_float64

    # rclpy's generated setter for an unbounded float64[] accepts array.array('d') or a
    # Sequence, and no numpy array; the rosbags classes serialise numpy arrays.
    value = _array_float64([1.0, 2.5])
    assert isinstance(value, array.array) and value.typecode == 'd'
    assert list(value) == [1.0, 2.5]
    msg = TYPES.Float64MultiArray(layout=TYPES.MultiArrayLayout(dim=[], data_offset=0),
                                  data=TYPES.float64_sequence([1.0, 2.5]))
    assert list(roundtrip(msg).data) == [1.0, 2.5]


def test_vector3_stamped_in_the_path_frame() -> None:
    msg = roundtrip(cv.vector3_msg(TYPES, 1.0, 'path_sf', (0.1, -0.2, 0.3)))
    assert msg.header.frame_id == 'path_sf'
    assert (msg.vector.x, msg.vector.y, msg.vector.z) == (0.1, -0.2, 0.3)
