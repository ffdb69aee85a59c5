"""The embedded runner works with exactly the numbers the graph's nodes read from messages."""

from pathlib import Path

from larc_bringup.lockstep_runner import as_received
from larc_common import conversions as cv
from larc_common import wire
from larc_common.params import load_parameters
from larc_common.stamps import stamp_sec_nanosec
from larc_common.state import VehicleState
from larc_guidance.config import build_trajectory, PUBLISHER_NODE, PUBLISHER_SCHEMA
from larc_guidance.messages import (
    reference_msg,
    ReferenceWriter,
    sample_from_reference_cdr,
    sample_from_reference_msg,
)
from larc_recording.bag import jazzy_typestore
import pytest

CONFIG = Path(__file__).resolve().parents[3] / 'config'
TYPES = cv.message_types_from_typestore(jazzy_typestore())
TRAJECTORY = build_trajectory(load_parameters(PUBLISHER_SCHEMA, CONFIG / 'larc_guidance.yaml',
                                              PUBLISHER_NODE))


@pytest.mark.parametrize('t', [0.0, 0.35000000000000003, 123.45999999999, 599.99, 600.0])
def test_as_received_is_the_message_round_trip_bit_for_bit(t):
    measured = VehicleState(t=t, eta=(1.25, -3.5, 7.125, 0.3183098861837907, -2.9),
                            nu=(1.2, 0.05, -0.02, 0.011, -0.07))
    received, reference, t_step = as_received(measured, TRAJECTORY)
    # The simulator's odometry as guidance and the controller decode it: serialised, as the
    # nodes exchange it, and as a message object, as any other rclpy node reads it.
    sec, nanosec = stamp_sec_nanosec(t)
    assert wire.state_from_odometry(wire.OdometryWriter().encode(sec, nanosec, measured)) == (
        sec * 1_000_000_000 + nanosec, received)
    assert received == cv.state_from_odometry(cv.odometry_msg(TYPES, measured))
    # The trajectory publisher's clock reading, its reference, and guidance's decoding.
    ns = cv.nanoseconds(cv.clock_msg(TYPES, t).clock)
    assert t_step == ns * 1e-9
    sample = TRAJECTORY.sample(min(ns * 1e-9, TRAJECTORY.duration))
    _, stamp, decoded = sample_from_reference_cdr(ReferenceWriter().encode(ns * 1e-9, sample))
    assert reference == decoded and stamp == received.t
    assert sample_from_reference_msg(reference_msg(TYPES, ns * 1e-9, sample)) == (stamp,
                                                                                  decoded)
    # The round trips move the numbers (which is why they are taken), by rounding only.
    assert received.eta[3] == pytest.approx(measured.eta[3], abs=1e-15)
