"""The fast CDR encoders produce exactly the bytes of the rosbags serialiser (ROS 2 Jazzy)."""

from larc_common import cdr
from larc_common import conversions as cv
from larc_common.stamps import stamp_sec_nanosec
from larc_common.state import VehicleState
import numpy as np
import pytest
from rosbags.typesys import get_typestore, Stores

STORE = get_typestore(Stores.ROS2_JAZZY)
TYPES = cv.message_types_from_typestore(STORE)
RNG = np.random.default_rng(5)
TIMES = [0.0, 0.01, 123.456789012, 599.99]


def reference(msg) -> bytes:
    return bytes(STORE.serialize_cdr(msg, msg.__msgtype__))


@pytest.mark.parametrize('t', TIMES)
@pytest.mark.parametrize('frame', ['base_link_fsd', 'path_sf', '', 'odom_ned'])
def test_stamped_vectors(t: float, frame: str) -> None:
    v = tuple(RNG.normal(size=6))
    msg = TYPES.TwistStamped(header=cv.header(TYPES, t, frame), twist=TYPES.Twist(
        linear=TYPES.Vector3(x=v[0], y=v[1], z=v[2]),
        angular=TYPES.Vector3(x=v[3], y=v[4], z=v[5])))
    assert cdr.StampedVectorsEncoder(frame, 6).encode(t, *v) == reference(msg)
    msg3 = cv.vector3_msg(TYPES, t, frame, v[:3])
    assert cdr.StampedVectorsEncoder(frame, 3).encode(t, *v[:3]) == reference(msg3)
    wrench = cv.wrench_msg(TYPES, t, v[:3], v[3:])
    wrench.header.frame_id = frame
    assert cdr.StampedVectorsEncoder(frame, 6).encode(t, *v) == reference(wrench)


@pytest.mark.parametrize('t', TIMES)
def test_clock(t: float) -> None:
    assert cdr.ClockEncoder().encode(t) == reference(cv.clock_msg(TYPES, t))


@pytest.mark.parametrize('t', TIMES)
def test_odometry(t: float) -> None:
    state = VehicleState(t=t, eta=tuple(RNG.normal(size=5)), nu=tuple(RNG.normal(size=5)))
    variance = tuple(RNG.uniform(size=6))
    msg = cv.odometry_msg(TYPES, state, pose_variance=variance, twist_variance=variance)
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    encoded = cdr.OdometryEncoder('odom_ned', 'base_link_fsd').encode(
        t, (p.x, p.y, p.z), (o.x, o.y, o.z, o.w), tuple(msg.pose.covariance),
        (lin.x, lin.y, lin.z), (ang.x, ang.y, ang.z), tuple(msg.twist.covariance))
    assert encoded == reference(msg)


@pytest.mark.parametrize('t', TIMES)
def test_transform(t: float) -> None:
    state = VehicleState(t=t, eta=tuple(RNG.normal(size=5)), nu=(0.0,) * 5)
    transform = cv.body_transform(TYPES, state)
    tr, r = transform.transform.translation, transform.transform.rotation
    encoded = cdr.TransformEncoder('odom', 'base_link').encode(
        t, (tr.x, tr.y, tr.z), (r.x, r.y, r.z, r.w))
    assert encoded == reference(TYPES.TFMessage(transforms=[transform]))


@pytest.mark.parametrize('t', TIMES)
def test_reference(t: float) -> None:
    from larc_guidance.messages import reference_msg
    from larc_guidance.trajectory import NetCageSpiral

    msg = reference_msg(TYPES, t + 1.5, NetCageSpiral().sample(t))
    point = msg.points[0]
    tr = point.transforms[0]
    vel, acc = point.velocities[0], point.accelerations[0]

    def six(twist):
        return (twist.linear.x, twist.linear.y, twist.linear.z, twist.angular.x,
                twist.angular.y, twist.angular.z)

    encoded = cdr.ReferenceEncoder('odom_ned', 'base_link_fsd').encode(
        t + 1.5, (tr.translation.x, tr.translation.y, tr.translation.z, tr.rotation.x,
                  tr.rotation.y, tr.rotation.z, tr.rotation.w), six(vel), six(acc), t)
    assert encoded == reference(msg)


def test_odometry_covariances_follow_each_call() -> None:
    # The encoder keeps the packed covariances of the tuple it was given last: a new tuple,
    # or a list changed in place, must give that message's bytes, not the kept ones.
    encoder = cdr.OdometryEncoder('odom_ned', 'base_link_fsd')
    for k, variance in enumerate([(0.1,) * 6, (0.1,) * 6, (0.2, 0.0, 0.3, 0.0, 0.0, 0.5)]):
        state = VehicleState(t=0.01 * k, eta=tuple(RNG.normal(size=5)),
                             nu=tuple(RNG.normal(size=5)))
        msg = cv.odometry_msg(TYPES, state, pose_variance=variance, twist_variance=variance[::-1])
        p, o = msg.pose.pose.position, msg.pose.pose.orientation
        lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
        fields = ((p.x, p.y, p.z), (o.x, o.y, o.z, o.w))
        twist = ((lin.x, lin.y, lin.z), (ang.x, ang.y, ang.z))
        pose_covariance = list(msg.pose.covariance)
        assert encoder.encode(state.t, *fields, tuple(pose_covariance), *twist,
                              tuple(msg.twist.covariance)) == reference(msg)
        shared = [0.0] * 36
        encoder.encode(state.t, *fields, shared, *twist, shared)
        shared[:] = pose_covariance
        msg.twist.covariance[:] = pose_covariance
        assert encoder.encode(state.t, *fields, shared, *twist,
                              shared) == reference(msg)


@pytest.mark.parametrize('t', TIMES)
def test_encode_stamp_is_encode_with_the_stamp_split(t: float) -> None:
    sec, nanosec = stamp_sec_nanosec(t)
    vectors = cdr.StampedVectorsEncoder('base_link_fsd', 6)
    assert vectors.encode_stamp(sec, nanosec, *range(6)) == vectors.encode(t, *range(6))
    assert cdr.ClockEncoder().encode_stamp(sec, nanosec) == cdr.ClockEncoder().encode(t)
    transform = cdr.TransformEncoder('odom', 'base_link')
    pose = ((1.0, 2.0, 3.0), (0.0, 0.0, 0.6, 0.8))
    assert transform.encode_stamp(sec, nanosec, *pose) == transform.encode(t, *pose)
    odometry = cdr.OdometryEncoder('odom_ned', 'base_link_fsd')
    fields = (*pose, (0.5,) * 36, (1.0, 0.0, 0.0), (0.0, 0.1, 0.2), (0.25,) * 36)
    assert odometry.encode_stamp(sec, nanosec, *fields) == odometry.encode(t, *fields)
    point = ((1.0,) * 7, (2.0,) * 6, (3.0,) * 6, t + 0.5)
    encoder = cdr.ReferenceEncoder('odom_ned', 'base_link_fsd')
    assert encoder.encode_stamp(sec, nanosec, *point) == encoder.encode(t, *point)


@pytest.mark.parametrize('size', [1, 4, 9])
def test_float64_array(size: int) -> None:
    values = tuple(RNG.normal(size=size))
    label = 'a,b,c'
    msg = TYPES.Float64MultiArray(
        layout=TYPES.MultiArrayLayout(dim=[TYPES.MultiArrayDimension(
            label=label, size=size, stride=size)], data_offset=0),
        data=np.array(values))
    assert cdr.Float64ArrayEncoder(label, size).encode(values) == reference(msg)


def test_decoders_read_what_the_rosbags_serialiser_writes() -> None:
    from larc_guidance.messages import reference_msg
    from larc_guidance.trajectory import NetCageSpiral

    state = VehicleState(t=12.5, eta=tuple(RNG.normal(size=5)), nu=tuple(RNG.normal(size=5)))
    msg = cv.odometry_msg(TYPES, state, pose_variance=(0.1,) * 6)
    stamp, frame, child, values = cdr.decode_odometry(reference(msg))
    assert (stamp, frame, child) == (12_500_000_000, 'odom_ned', 'base_link_fsd')
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    assert values[:7] == (p.x, p.y, p.z, o.x, o.y, o.z, o.w)
    assert values[7:43] == tuple(msg.pose.covariance)
    assert values[43:49] == (*state.nu[:3], 0.0, *state.nu[3:])

    sample = NetCageSpiral().sample(200.0)
    ref = reference_msg(TYPES, 200.0, sample)
    stamp, frame, transform, velocity, acceleration, t = cdr.decode_reference(reference(ref))
    assert (stamp, frame, t) == (200_000_000_000, 'odom_ned', 200.0)
    assert transform[:3] == sample.position and velocity[:3] == sample.velocity
    assert acceleration[:3] == sample.acceleration

    vector = cv.vector3_msg(TYPES, 3.0, 'path_sf', (0.1, 0.2, 0.3))
    assert cdr.decode_stamped_vectors(reference(vector), 3) == (3_000_000_000, 'path_sf',
                                                                (0.1, 0.2, 0.3))
    wrench = cv.wrench_msg(TYPES, 4.25, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))
    assert cdr.decode_stamped_vectors(reference(wrench), 6) == (
        4_250_000_000, 'base_link_fsd', (1.0, 2.0, 3.0, 4.0, 5.0, 6.0))


def test_decoders_refuse_truncated_and_foreign_data() -> None:
    data = reference(cv.odometry_msg(TYPES, VehicleState(t=1.0, eta=(0.0,) * 5, nu=(0.0,) * 5)))
    with pytest.raises(cdr.CdrLayoutError, match='truncated'):
        cdr.decode_odometry(data[:100])
    with pytest.raises(cdr.CdrLayoutError, match='little-endian'):
        cdr.decode_odometry(b'\x00\x00\x00\x00' + data[4:])
    trajectory = TYPES.MultiDOFJointTrajectory(header=cv.header(TYPES, 0.0, 'odom_ned'),
                                               joint_names=[], points=[])
    with pytest.raises(cdr.CdrLayoutError):
        cdr.decode_reference(reference(trajectory))


def test_rclpy_reads_the_encoders_bytes_and_the_decoders_read_rclpys() -> None:
    # The nodes publish the encoders' bytes and take rclpy-published messages raw: both
    # directions must agree with rclpy's own serialiser, which the other nodes of a ROS
    # graph (a vehicle driver, RViz, ros2 bag) use. Compared as messages: Fast CDR leaves
    # alignment padding unwritten, so rclpy's bytes differ from these in padding alone.
    pytest.importorskip('rclpy', reason='needs rclpy from the ROS 2 Jazzy wheels')
    from larc_guidance.messages import reference_fields, reference_msg
    from larc_guidance.trajectory import NetCageSpiral
    from rclpy.serialization import deserialize_message, serialize_message

    types = cv.message_types_from_rclpy()
    t = 123.456789012
    state = VehicleState(t=t, eta=tuple(RNG.normal(size=5)), nu=tuple(RNG.normal(size=5)))
    variance = tuple(RNG.uniform(size=6))
    odometry = cv.odometry_msg(types, state, pose_variance=variance, twist_variance=variance)
    stamp, frame, child, v = cdr.decode_odometry(serialize_message(odometry))
    assert (stamp, frame, child) == (cv.nanoseconds(odometry.header.stamp), 'odom_ned',
                                     'base_link_fsd')
    p, o = odometry.pose.pose.position, odometry.pose.pose.orientation
    assert v[:7] == (p.x, p.y, p.z, o.x, o.y, o.z, o.w)
    assert v[7:43] == tuple(odometry.pose.covariance)
    assert v[49:85] == tuple(odometry.twist.covariance)
    encoded = cdr.OdometryEncoder(frame, child).encode(t, v[:3], v[3:7], v[7:43], v[43:46],
                                                       v[46:49], v[49:85])
    assert deserialize_message(encoded, types.Odometry) == odometry

    sample = NetCageSpiral().sample(42.0)
    reference = reference_msg(types, t, sample)
    fields = (*reference_fields(sample), sample.t)
    assert cdr.decode_reference(serialize_message(reference)) == (
        cv.nanoseconds(reference.header.stamp), 'odom_ned', *fields)
    encoded = cdr.ReferenceEncoder('odom_ned', 'base_link_fsd').encode(t, *fields)
    assert deserialize_message(encoded, types.MultiDOFJointTrajectory) == reference

    values = tuple(RNG.normal(size=6))
    for msg, count in ((cv.wrench_msg(types, t, values[:3], values[3:]), 6),
                       (cv.vector3_msg(types, t, 'path_sf', values[:3]), 3),
                       (cv.velocity_setpoint_msg(types, t, *values[:3]), 6),
                       (cv.acceleration_setpoint_msg(types, t, *values[:3]), 6)):
        stamp, frame, decoded = cdr.decode_stamped_vectors(serialize_message(msg), count)
        assert (stamp, frame) == (cv.nanoseconds(msg.header.stamp), msg.header.frame_id)
        encoded = cdr.StampedVectorsEncoder(frame, count).encode(t, *decoded)
        assert deserialize_message(encoded, type(msg)) == msg
    clock = cv.clock_msg(types, t)
    assert deserialize_message(cdr.ClockEncoder().encode(t), type(clock)) == clock
