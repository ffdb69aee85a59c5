"""Reference and path messages on the rosbags typestore classes for ROS 2 Jazzy."""

import math

from larc_common import conversions as cv
from larc_common.stamps import stamp_sec_nanosec
from larc_guidance.messages import (
    path_msg,
    reference_msg,
    ReferenceWriter,
    sample_from_reference_cdr,
    sample_from_reference_msg,
)
from larc_guidance.trajectory import extrapolate, NetCageSpiral
import pytest
from rosbags.typesys import get_typestore, Stores

STORE = get_typestore(Stores.ROS2_JAZZY)
TYPES = cv.message_types_from_typestore(STORE)
SEED = NetCageSpiral()


def roundtrip(msg):
    return STORE.deserialize_cdr(STORE.serialize_cdr(msg, msg.__msgtype__), msg.__msgtype__)


@pytest.mark.parametrize('t', [0.0, 75.0, 151.0, 420.0])
def test_reference_round_trips_with_all_rates(t: float) -> None:
    sample = SEED.sample(t)
    stamp, back = sample_from_reference_msg(roundtrip(reference_msg(TYPES, t + 3.0, sample)))
    assert stamp == pytest.approx(t + 3.0, abs=1e-9)
    assert back.t == pytest.approx(t, abs=1e-9)
    assert back.position == pytest.approx(sample.position, abs=1e-12)
    assert back.velocity == pytest.approx(sample.velocity, abs=1e-12)
    assert back.theta_d == pytest.approx(sample.theta_d, abs=1e-12)
    # psi_d travels as a quaternion: it comes back wrapped.
    assert math.remainder(back.psi_d - sample.psi_d, 2 * math.pi) == pytest.approx(0, abs=1e-9)
    for name in ('theta_d_rate', 'psi_d_rate', 'theta_d_accel', 'psi_d_accel', 'speed',
                 'speed_rate'):
        assert getattr(back, name) == pytest.approx(getattr(sample, name), abs=1e-12), name


def test_reference_in_another_frame_is_refused() -> None:
    msg = reference_msg(TYPES, 0.0, SEED.sample(1.0))
    msg.header.frame_id = 'odom'
    with pytest.raises(cv.FrameError, match='odom_ned'):
        sample_from_reference_msg(msg)


@pytest.mark.parametrize('field', ['transforms', 'velocities', 'accelerations'])
def test_reference_point_without_a_field_is_refused(field: str) -> None:
    # The message type allows empty lists; guidance must refuse them, not crash on [0].
    msg = reference_msg(TYPES, 0.0, SEED.sample(1.0))
    setattr(msg.points[0], field, [])
    with pytest.raises(cv.FrameError, match='expected one of each'):
        sample_from_reference_msg(msg)


@pytest.mark.parametrize('t', [0.0, 151.0, 599.99])
def test_serialised_reference_reads_as_its_message(t: float) -> None:
    # What the trajectory publisher sends and guidance takes (serialised) is the message
    # reference_msg builds, and reads back as sample_from_reference_msg reads it.
    sample = SEED.sample(t)
    data = ReferenceWriter().encode(t + 3.0, sample)
    sec, nanosec = stamp_sec_nanosec(t + 3.0)
    assert ReferenceWriter().encode_stamp(sec, nanosec, sample) == data
    msg = reference_msg(TYPES, t + 3.0, sample)
    assert data == bytes(STORE.serialize_cdr(msg, msg.__msgtype__))
    ns, stamp, back = sample_from_reference_cdr(data)
    assert (ns, (stamp, back)) == (cv.nanoseconds(msg.header.stamp),
                                   sample_from_reference_msg(msg))
    msg.header.frame_id = 'odom'
    with pytest.raises(cv.FrameError, match='odom_ned'):
        sample_from_reference_cdr(bytes(STORE.serialize_cdr(msg, msg.__msgtype__)))
    msg.header.frame_id = 'odom_ned'
    msg.points[0].velocities = []
    with pytest.raises(ValueError, match='one point with one of each'):
        sample_from_reference_cdr(bytes(STORE.serialize_cdr(msg, msg.__msgtype__)))


def test_path_covers_the_route_with_trial_time_stamps() -> None:
    msg = roundtrip(path_msg(TYPES, 0.0, SEED, 1.0))
    assert len(msg.poses) == 601
    last = msg.poses[-1]
    assert cv.seconds(last.header.stamp) == 600.0
    assert (last.pose.position.x, last.pose.position.y, last.pose.position.z) == \
        pytest.approx(SEED.sample(600.0).position)


def test_extrapolation_is_second_order() -> None:
    for dt in (0.01, 0.02):
        ahead = extrapolate(SEED.sample(300.0), dt)
        exact = SEED.sample(300.0 + dt)
        error = max(abs(a - b) for a, b in zip(ahead.position, exact.position, strict=True))
        assert error < 1e-7
    assert extrapolate(SEED.sample(300.0), 0.01).psi_d == pytest.approx(
        SEED.sample(300.01).psi_d, abs=1e-9)
