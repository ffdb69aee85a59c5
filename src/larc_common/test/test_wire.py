"""Serialised control-rate messages mean what their message objects mean (larc_common.wire)."""

from larc_common import cdr, wire
from larc_common import conversions as cv
from larc_common.state import VehicleState, WrenchCommand
import pytest
from rosbags.typesys import get_typestore, Stores

STORE = get_typestore(Stores.ROS2_JAZZY)
TYPES = cv.message_types_from_typestore(STORE)
STATE = VehicleState(t=123.45, eta=(9.7, -1.5, 3.2, 0.12, 2.9), nu=(1.3, -0.05, 0.02, 0.01, 0.14))


def serialised(msg) -> bytes:
    return bytes(STORE.serialize_cdr(msg, msg.__msgtype__))


@pytest.mark.parametrize('ns', [0, 10_000_000, 600_010_000_000, 1_765_620_000_123_456_789])
def test_seconds_are_those_of_the_stamp_message(ns: int) -> None:
    stamp = TYPES.Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
    assert wire.seconds_from_ns(ns) == cv.seconds(stamp)  # bit for bit, not approximately


def test_odometry_in_both_frame_pairs_reads_as_the_message_does() -> None:
    msg = cv.odometry_msg(TYPES, STATE)
    assert wire.state_from_odometry(serialised(msg)) == (cv.nanoseconds(msg.header.stamp),
                                                         cv.state_from_odometry(msg))
    # A REP-105 driver's odometry (ENU / FLU) is converted, as the message path converts it.
    msg.header.frame_id, msg.child_frame_id = 'odom', 'base_link'
    msg.pose.pose.position.z = -3.2
    _, state = wire.state_from_odometry(serialised(msg))
    assert state == cv.state_from_odometry(msg)
    assert state.eta[2] == pytest.approx(3.2) and state.eta != STATE.eta
    msg.header.frame_id = 'map'
    with pytest.raises(cv.FrameError, match="'map'"):
        wire.state_from_odometry(serialised(msg))


def test_odometry_writer_writes_the_message_odometry_msg_builds() -> None:
    variances = ((0.01, 0.01, 0.04, 1e-4, 1e-4, 3e-4), (1e-4,) * 3 + (1e-6,) * 3)
    for pose_variance, twist_variance in ((None, None), variances):
        msg = cv.odometry_msg(TYPES, STATE, pose_variance=pose_variance,
                              twist_variance=twist_variance)
        writer = wire.OdometryWriter(pose_variance, twist_variance)
        stamp = msg.header.stamp
        assert writer.encode(stamp.sec, stamp.nanosec, STATE) == serialised(msg)


def test_wrench_command_in_fsd_flu_or_no_frame_and_nothing_else() -> None:
    msg = cv.command_msg(TYPES, 2.5, WrenchCommand(tau1=30.0, tau2=-4.0, tau3=1.5))
    msg.wrench.force.y = 99.0  # unactuated: ignored
    for frame in ('base_link_fsd', '', 'base_link'):
        msg.header.frame_id = frame
        ns, command = wire.command_from_wrench(serialised(msg))
        assert (ns, command) == (2_500_000_000, cv.command_from_msg(msg))
    assert command == WrenchCommand(tau1=30.0, tau2=4.0, tau3=-1.5)  # FLU, sign-flipped
    msg.header.frame_id = 'odom'
    with pytest.raises(cv.FrameError, match="'odom'"):
        wire.command_from_wrench(serialised(msg))


def test_setpoints_read_as_their_messages_do() -> None:
    for msg in (cv.velocity_setpoint_msg(TYPES, 7.25, 1.4, -0.02, 0.13),
                cv.acceleration_setpoint_msg(TYPES, 7.25, 0.05, 0.001, -0.2)):
        ns, values = wire.setpoint_from_twist(serialised(msg))
        assert (ns, values) == (7_250_000_000, cv.setpoint_from_msg(msg))
        msg.header.frame_id = 'base_link'
        with pytest.raises(cv.FrameError, match="'base_link'"):
            wire.setpoint_from_twist(serialised(msg))


def test_malformed_bytes_are_a_value_error_the_nodes_catch() -> None:
    # The nodes warn and drop on ValueError: a truncated message must be one.
    data = serialised(cv.odometry_msg(TYPES, STATE))
    for read, message in ((wire.state_from_odometry, data[:60]),
                          (wire.command_from_wrench, data[:30]),
                          (wire.setpoint_from_twist, b'\x00\x01\x00\x00')):
        with pytest.raises(cdr.CdrLayoutError) as caught:
            read(message)
        assert isinstance(caught.value, ValueError)
