"""The controller node's lockstep rule, for every arrival order of its three inputs."""

import itertools

from larc_dynamics_ctrl.lockstep import StepGate

EPOCH_NS = 1_765_620_000_123_456_789  # a wall-clock stamp, where float seconds lose ns
DT_NS = 10_000_000


def _deliver(gate: StepGate, order: tuple[str, ...], ns: int) -> list[int]:
    steps = []
    for kind in order:
        if kind == 'odometry':
            steps.extend(s for s in gate.on_odometry(ns) if s is not None)
        elif kind == 'velocity':
            steps.extend(s for s in [gate.on_velocity(ns)] if s is not None)
        else:
            steps.extend(s for s in [gate.on_acceleration(ns)] if s is not None)
    return steps


def test_steps_once_per_stamp_when_all_three_are_in_whatever_the_order() -> None:
    for order in itertools.permutations(('odometry', 'velocity', 'acceleration')):
        gate = StepGate()
        for k in range(5):
            ns = EPOCH_NS + k * DT_NS
            assert _deliver(gate, order, ns) == [ns], order
        assert gate.late_steps == 0


def test_stamps_one_nanosecond_apart_are_different_steps() -> None:
    # Float seconds at this epoch cannot tell these apart; the gate must.
    assert float(EPOCH_NS * 1e-9) == float((EPOCH_NS + 1) * 1e-9)
    gate = StepGate()
    assert _deliver(gate, ('odometry', 'velocity', 'acceleration'), EPOCH_NS) == [EPOCH_NS]
    assert gate.on_velocity(EPOCH_NS + 1) is None  # no odometry of that stamp yet
    assert _deliver(gate, ('odometry', 'acceleration'), EPOCH_NS + 1) == [EPOCH_NS + 1]


def test_a_duplicate_setpoint_does_not_step_again() -> None:
    gate = StepGate()
    assert _deliver(gate, ('odometry', 'acceleration', 'velocity'), EPOCH_NS) == [EPOCH_NS]
    assert gate.on_velocity(EPOCH_NS) is None
    assert gate.on_acceleration(EPOCH_NS) is None


def test_without_acceleration_the_step_comes_with_the_next_odometry() -> None:
    # A guidance that publishes no acceleration: the step for each stamp is taken when the
    # next odometry arrives, before that odometry is handed on.
    gate = StepGate()
    assert gate.on_odometry(EPOCH_NS) == (None, None)
    assert gate.on_velocity(EPOCH_NS) is None
    assert gate.on_odometry(EPOCH_NS + DT_NS) == (EPOCH_NS, None)
    assert gate.on_velocity(EPOCH_NS + DT_NS) is None
    assert gate.on_odometry(EPOCH_NS + 2 * DT_NS) == (EPOCH_NS + DT_NS, None)


def test_a_late_setpoint_is_used_at_once_and_counted() -> None:
    gate = StepGate()
    gate.on_odometry(EPOCH_NS)
    gate.on_acceleration(EPOCH_NS)
    assert gate.on_odometry(EPOCH_NS + DT_NS) == (None, None)  # guidance is behind
    assert gate.on_velocity(EPOCH_NS) == EPOCH_NS
    assert gate.late_steps == 1
    # It catches up: the next stamp is on time again.
    assert _deliver(gate, ('acceleration', 'velocity'), EPOCH_NS + DT_NS) == [EPOCH_NS + DT_NS]
    assert gate.late_steps == 1


def test_out_of_order_odometry_changes_nothing_and_reset_starts_over() -> None:
    gate = StepGate()
    assert _deliver(gate, ('odometry', 'velocity', 'acceleration'), EPOCH_NS) == [EPOCH_NS]
    assert gate.on_odometry(EPOCH_NS - DT_NS) == (None, None)
    assert gate.odometry_ns == EPOCH_NS
    # A simulator restart: time starts again near 0, the node resets the gate.
    gate.reset()
    assert _deliver(gate, ('odometry', 'velocity', 'acceleration'), DT_NS) == [DT_NS]
