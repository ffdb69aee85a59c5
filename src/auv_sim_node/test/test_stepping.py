"""The simulator's start gate and lockstep rule, without ROS."""

from auv_sim_node.stepping import Lockstep, LockstepTimeoutError, StartGate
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
