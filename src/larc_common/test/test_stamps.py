"""Seconds to ROS stamps and back."""

from larc_common import stamps
import pytest


@pytest.mark.parametrize(('t', 'sec', 'nanosec'), [
    (0.0, 0, 0), (1.9999999999, 2, 0), (600.01, 600, 10_000_000),
    (3.0 + 0.5e-9, 3, 0),  # t * 1e9 is 3000000000.5: half to even
    (1.2345678914, 1, 234_567_891), (1.2345678916, 1, 234_567_892)])
def test_seconds_round_to_the_nearest_nanosecond(t: float, sec: int, nanosec: int) -> None:
    assert stamps.stamp_sec_nanosec(t) == (sec, nanosec)
    assert stamps.stamp_ns(t) == sec * 1_000_000_000 + nanosec
    assert stamps.ns_from_sec_nanosec(sec, nanosec) == stamps.stamp_ns(t)
    assert stamps.seconds_from_sec_nanosec(sec, nanosec) == pytest.approx(t, abs=0.51e-9)


def test_stamps_are_plain_ints_and_seconds_a_float() -> None:
    sec, nanosec = stamps.stamp_sec_nanosec(123.456)
    assert type(sec) is int and type(nanosec) is int and type(stamps.stamp_ns(1.0)) is int
    assert type(stamps.seconds_from_sec_nanosec(sec, nanosec)) is float
