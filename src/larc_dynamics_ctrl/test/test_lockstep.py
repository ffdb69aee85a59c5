"""
The controller node's lockstep rule, for every arrival order of its three inputs.

A small model of the node drives the gate: it records, per step, which odometry the step
acted on (the newest handed to the controller) and which velocity setpoint was newest then.
"""

import itertools

from larc_dynamics_ctrl.lockstep import StepGate

EPOCH_NS = 1_765_620_000_123_456_789  # a wall-clock stamp, where float seconds lose ns
DT_NS = 10_000_000


class Node:
    """What the controller node does with the gate's answers."""

    def __init__(self) -> None:
        self.gate = StepGate()
        self.held = None  # the odometry the controller holds
        self.velocity = None  # the newest velocity setpoint the controller holds
        self.steps: list[tuple[int, int]] = []  # (odometry, velocity setpoint) per step

    def _step(self) -> None:
        self.steps.append((self.held, self.velocity))

    def deliver(self, kind: str, ns: int) -> None:
        if kind == 'O':
            before, after = self.gate.on_odometry(ns)
            if before:
                self._step()
            if self.gate.odometry_ns == ns:
                self.held = ns
            if after:
                self._step()
        elif kind == 'V':
            self.velocity = ns
            if self.gate.on_velocity(ns):
                self._step()
        elif self.gate.on_acceleration(ns):
            self._step()

    def run(self, sequence: str, base: int = EPOCH_NS) -> list[tuple[int, int]]:
        """Deliver ``'O1 A1 V1 O2 ...'`` (kind and stamp index) and return the steps."""
        for item in sequence.split():
            self.deliver(item[0], base + int(item[1:]) * DT_NS)
        return [((o - base) // DT_NS, (v - base) // DT_NS) for o, v in self.steps]


def test_steps_once_per_odometry_with_its_setpoints_whatever_the_order() -> None:
    for order in itertools.permutations('OAV'):
        node = Node()
        sequence = ' '.join(f'{kind}{k}' for k in range(5) for kind in order)
        assert node.run(sequence) == [(k, k) for k in range(5)], order
        assert node.gate.late_steps == 0


def test_stamps_one_nanosecond_apart_are_different_stamps() -> None:
    # Float seconds at this epoch cannot tell these apart; the gate must.
    assert EPOCH_NS * 1e-9 == (EPOCH_NS + 1) * 1e-9
    gate = StepGate()
    assert gate.on_acceleration(EPOCH_NS) is False
    assert gate.on_odometry(EPOCH_NS) == (False, False)
    assert gate.on_velocity(EPOCH_NS + 1) is False  # another stamp: no step
    assert gate.on_velocity(EPOCH_NS) is True


def test_duplicates_and_out_of_order_odometry_never_step_twice() -> None:
    node = Node()
    assert node.run('O1 A1 V1 V1 A1 O1 O0 A1 V1') == [(1, 1)]
    assert node.held == EPOCH_NS + DT_NS
    assert node.gate.ignored_odometry == 2  # O1 again, then O0


def test_setpoints_ahead_of_a_lagging_odometry_are_remembered() -> None:
    # The controller's odometry lags guidance's by two stamps: each odometry still gets one
    # step when it arrives (with the newest setpoint the controller holds, stamp 3).
    assert Node().run('O1 A1 V1 A2 V2 A3 V3 O2 O3') == [(1, 1), (2, 3), (3, 3)]


def test_a_guidance_without_acceleration_is_stepped_on_the_velocity_at_once() -> None:
    # No one-period delay: until an acceleration ever arrives, the velocity alone suffices.
    assert Node().run('O1 V1 O2 V2 O3 V3') == [(1, 1), (2, 2), (3, 3)]


def test_a_lost_acceleration_steps_with_the_next_odometry() -> None:
    node = Node()
    assert node.run('O1 A1 V1 O2 V2 O3 A3 V3') == [(1, 1), (2, 2), (3, 3)]
    assert node.gate.late_steps == 0


def test_a_lagging_guidance_gives_one_late_command_per_odometry() -> None:
    # Guidance answers each odometry after the next one arrived: each odometry gets exactly
    # one command, from the setpoint one period old, and the on-time setpoints of a stamp
    # already served do not step again.
    node = Node()
    steps = node.run('O1 O2 A1 V1 O3 A2 V2 O4 A3 V3')
    assert steps == [(2, 1), (3, 2), (4, 3)]
    assert node.gate.late_steps == 3
    # It catches up: the next stamp is on time again, and its odometry is not stepped twice.
    assert node.run('A4 V4 O5 A5 V5')[-1:] == [(5, 5)]
    assert len(node.steps) == 4


def test_a_reset_starts_over_at_the_new_times() -> None:
    node = Node()
    node.run('O5 A5 V5')
    node.gate.reset()  # the controller reset: a simulator restart, times start again
    node.held = None
    assert node.run('O1 A1 V1 O2 V2 A2') == [(5, 5), (1, 1), (2, 2)]


def test_a_restart_takes_the_odometry_it_ignored_without_counting_it() -> None:
    gate = StepGate()
    assert gate.on_odometry(5 * DT_NS) == (False, False)
    assert gate.on_odometry(1 * DT_NS) == (False, False) and gate.ignored_odometry == 1
    assert gate.restart_at(1 * DT_NS) is False  # its setpoints are not in yet
    assert gate.odometry_ns == 1 * DT_NS and gate.ignored_odometry == 0
    assert gate.on_velocity(1 * DT_NS) is True  # no acceleration seen yet: it steps
