"""Guidance acts on news only: duplicates and late odometry are ignored, restarts are not."""

from larc_guidance.odometry_order import OdometryOrder
import pytest

MS = 1_000_000


def test_duplicates_and_late_stamps_are_ignored_and_counted():
    order = OdometryOrder()
    assert order.take(10 * MS) and order.take(20 * MS)
    assert not order.take(20 * MS)  # the same message again
    assert not order.take(10 * MS)  # stale, behind a newer one
    assert order.take(30 * MS)
    assert order.newest_ns == 30 * MS and order.ignored == 2


def test_a_step_back_beyond_the_window_is_a_restart():
    order = OdometryOrder(restart_after_ns=200 * MS)
    assert order.take(1000 * MS)
    assert not order.take(800 * MS)  # 0.2 s back: still a late message
    assert order.take(799 * MS)  # further back: a new time base, served
    assert order.newest_ns == 799 * MS and order.take(800 * MS)


def test_the_window_covers_the_controllers_stale_timeout():
    assert OdometryOrder().restart_after_ns >= 200 * MS
    with pytest.raises(ValueError, match='positive'):
        OdometryOrder(restart_after_ns=0)
