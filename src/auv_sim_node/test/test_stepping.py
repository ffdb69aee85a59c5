"""The simulator's start gate and lockstep rule, without ROS."""

import math

from auv_sim_node.stepping import (
    Lockstep,
    LockstepTimeoutError,
    RecorderPace,
    Settling,
    StartGate,
)
import pytest


def test_lockstep_steps_only_on_the_command_of_the_published_stamp():
    lockstep = Lockstep(timeout=2.0)
    assert not lockstep.on_command(0)  # nothing published yet
    lockstep.published(10_000_000, wall=100.0)
    assert not lockstep.on_command(0)  # an older command (a late step, a watchdog zero)
    assert lockstep.on_command(10_000_000)
    assert not lockstep.on_command(10_000_000)  # consumed: one step per state
    lockstep.check(wall=1e9)  # nothing awaited, nothing overdue


def test_lockstep_timeout_names_the_stamp_and_the_wait():
    lockstep = Lockstep(timeout=2.0)
    lockstep.published(1_230_000_000, wall=100.0)
    lockstep.check(wall=102.0)
    with pytest.raises(LockstepTimeoutError, match=r't = 1\.230 s arrived within 2 s'):
        lockstep.check(wall=102.1)
    with pytest.raises(ValueError):
        Lockstep(timeout=0.0)


def test_start_gate_timeout_names_what_is_missing():
    gate = StartGate(odometry_subscribers=3)
    missing = gate.missing(1, 0, 0)
    gate.check(missing, waited=5.0, timeout=0.0)  # 0: wait forever
    gate.check(missing, waited=5.0, timeout=10.0)
    gate.check([], waited=50.0, timeout=10.0)
    with pytest.raises(LockstepTimeoutError, match='auv/odometry subscriptions 1/3'):
        gate.check(missing, waited=10.5, timeout=10.0)


def test_the_gate_opens_once_its_counts_held_unbroken_for_the_settling_time() -> None:
    settling = Settling(0.5)
    assert not settling.update(True, wall=10.0)
    assert not settling.update(True, wall=10.4)
    assert not settling.update(False, wall=10.45)  # a match lost: start again
    assert not settling.update(True, wall=10.5)
    assert not settling.update(True, wall=10.99)
    assert settling.update(True, wall=11.0)
    assert Settling(0.0).update(True, wall=0.0)  # no gate: at once
    with pytest.raises(ValueError, match='settling period'):
        Settling(math.nan)


def test_lockstep_waits_for_a_recorder_that_fell_behind() -> None:
    pace = RecorderPace(max_lag=2.0, timeout=5.0)
    second = 1_000_000_000
    assert pace.may_step(2 * second, wall=0.0)  # up to the lag before the first report
    assert not pace.may_step(2 * second + 10_000_000, wall=1.0)
    assert not pace.recorded(5_000_000)  # still 2.005 s behind the held state
    pace.check(wall=5.9)  # waited 4.9 s of the 5
    assert pace.recorded(10_000_000)  # exactly 2 s behind: the held step may go
    assert pace.held_ns is None
    # Released once: a report repeated, or the next one, before the next step asks
    # releases nothing (a second release would step on without the next command).
    assert not pace.recorded(10_000_000)
    assert not pace.recorded(20_000_000)
    pace.check(wall=60.0)  # nothing held: nothing overdue
    assert pace.may_step(2 * second + 20_000_000, wall=60.0)
    assert not pace.recorded(3 * second)  # nothing held: nothing to release
    assert pace.recorded_ns == 3 * second and not pace.recorded(second)  # never backwards


def test_a_recorder_that_stops_reporting_ends_the_trial_naming_it() -> None:
    pace = RecorderPace(max_lag=1.0, timeout=5.0)
    assert not pace.may_step(1_500_000_000, wall=10.0)
    pace.check(wall=15.0)
    with pytest.raises(LockstepTimeoutError, match=r'recorder reported no progress past '
                                                   r't = 0.000 s within 5 s, with the '
                                                   r'simulation at t = 1.500 s'):
        pace.check(wall=15.1)
    with pytest.raises(ValueError, match='must be positive'):
        RecorderPace(max_lag=0.0, timeout=5.0)
