"""
When the simulator node may start the trial and, in lockstep, take its next step.

ROS-free: the node feeds in connection counts, command stamps and wall-clock readings.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from larc_common.errors import UserError


class LockstepTimeoutError(UserError, RuntimeError):
    """The stack did not connect, or did not answer a step, within its timeout."""


@dataclass(frozen=True)
class StartGate:
    """
    The matched connections the simulator waits for before it publishes trial time 0.

    Counts are of matched endpoints (DDS has connected them), not of graph entries: a
    subscription the graph lists may not receive yet. They are the simulator's side of each
    connection only; the other side matches in the same discovery round, and Fast DDS
    drops what a volatile writer sent before its reader matched it (eProsima/Fast-DDS#2641),
    so the node publishes trial time 0 only once the counts have held for
    :data:`START_SETTLE_S` (:class:`Settling`).

    Attributes
    ----------
    odometry_subscribers
        Subscriptions matched to ``auv/odometry`` (guidance, controller, recorder).
    clock_subscribers
        Subscriptions matched to ``/clock`` (one per node on sim time, plus explicit ones).
    command_publishers
        Publishers matched to the simulator's ``auv/wrench_command`` subscription.

    """

    odometry_subscribers: int = 0
    clock_subscribers: int = 0
    command_publishers: int = 0

    @property
    def holds(self) -> bool:
        """Return whether the gate waits for anything."""
        return bool(self.odometry_subscribers or self.clock_subscribers
                    or self.command_publishers)

    def missing(self, odometry: int, clock: int, command: int) -> list[str]:
        """Return what the seen counts lack, one phrase each (empty: the gate is open)."""
        wanted = (('auv/odometry subscriptions', odometry, self.odometry_subscribers),
                  ('/clock subscriptions', clock, self.clock_subscribers),
                  ('auv/wrench_command publishers', command, self.command_publishers))
        return [f'{name} {seen}/{need}' for name, seen, need in wanted if seen < need]

    def check(self, missing: list[str], waited: float, timeout: float) -> None:
        """
        Raise if the gate is still closed after ``waited`` of a ``timeout`` [s] (0: never).

        Raises
        ------
        LockstepTimeoutError
            Naming what is missing.

        """
        if missing and timeout > 0.0 and waited > timeout:
            seen = ', '.join(missing)
            raise LockstepTimeoutError(
                f'the stack did not connect within {timeout:g} s: matched {seen}; a node did '
                'not start or runs in another ROS domain')


START_SETTLE_S = 0.5
"""How long the start gate's counts hold before trial time 0 goes out [s of wall clock]: the
readers' side of the same matches, as the recorder waits for the writers' side."""


class Settling:
    """
    Whether a condition has held, without a break, for ``period`` seconds of wall clock.

    Parameters
    ----------
    period
        The unbroken time asked for [s], >= 0.

    """

    def __init__(self, period: float) -> None:
        if not (math.isfinite(period) and period >= 0.0):
            raise ValueError(f'settling period must be finite and >= 0, got {period!r}')
        self.period = period
        self._since: float | None = None

    def update(self, holds: bool, wall: float) -> bool:
        """Take the condition at wall time ``wall`` [s]; return whether it has settled."""
        if not holds:
            self._since = None
            return False
        if self._since is None:
            self._since = wall
        return wall - self._since >= self.period


class Lockstep:
    """
    The simulator's side of lockstep: step to t + dt only on the command stamped t.

    Commands carry the stamp of the odometry they were computed from, so the command
    stamped with the published state's stamp is the one the embedded runner would apply.
    A stack that stops answering is an error after ``timeout`` seconds of wall clock.

    Parameters
    ----------
    timeout
        Wall-clock seconds to wait for a command before :meth:`check` raises [s].

    """

    def __init__(self, timeout: float) -> None:
        if not (math.isfinite(timeout) and timeout > 0.0):
            raise ValueError(f'lockstep timeout must be positive, got {timeout!r}')
        self.timeout = timeout
        self.awaited_ns: int | None = None
        self._since = 0.0

    def published(self, stamp_ns: int, wall: float) -> None:
        """Record that the state stamped ``stamp_ns`` went out at wall time ``wall`` [s]."""
        self.awaited_ns = stamp_ns
        self._since = wall

    def on_command(self, stamp_ns: int) -> bool:
        """Return whether a command stamped ``stamp_ns`` is the awaited one (it is consumed)."""
        if stamp_ns != self.awaited_ns:
            return False
        self.awaited_ns = None
        return True

    def check(self, wall: float) -> None:
        """
        Raise if the awaited command is overdue at wall time ``wall`` [s].

        Raises
        ------
        LockstepTimeoutError
            Naming the stamp and the wait.

        """
        if self.awaited_ns is not None and wall - self._since > self.timeout:
            raise LockstepTimeoutError(
                f'no wrench command stamped t = {self.awaited_ns * 1e-9:.3f} s arrived within '
                f'{self.timeout:g} s: the controller, guidance or the trajectory publisher '
                'stopped answering (see their logs)')


class RecorderPace:
    """
    Lockstep's bound on how far the simulation may run ahead of what the recorder wrote.

    The recorder takes one message per executor callback and can be slower than the rest of
    a lockstep stack; its queues hold a bounded lag, and a recorder further behind would
    lose messages without a word. The recorder reports the stamp of the newest odometry it
    wrote; the simulator steps from the state stamped t only while t minus that stamp is
    at most ``max_lag`` (up to ``max_lag`` from the trial's start before the first report).

    Parameters
    ----------
    max_lag
        Largest lead of the simulation over the recording [s of trial time], > 0.
    timeout
        Wall-clock wait for the recorder's progress before :meth:`check` raises [s].

    """

    def __init__(self, max_lag: float, timeout: float) -> None:
        if not (math.isfinite(max_lag) and max_lag > 0.0):
            raise ValueError(f'recorder lag bound must be positive, got {max_lag!r}')
        self.max_lag_ns = round(max_lag * 1e9)
        self.timeout = timeout
        self.recorded_ns = 0
        self.held_ns: int | None = None  # the state whose step waits for the recorder
        self._since = 0.0

    def may_step(self, state_ns: int, wall: float) -> bool:
        """Return whether the step from ``state_ns`` may go; if not, it is held."""
        if state_ns - self.recorded_ns <= self.max_lag_ns:
            self.held_ns = None
            return True
        if self.held_ns != state_ns:
            self.held_ns, self._since = state_ns, wall
        return False

    def recorded(self, stamp_ns: int) -> bool:
        """
        Take the recorder's progress; return whether the held step may go now.

        A step released here is released once: the caller takes it, and later reports
        release nothing until :meth:`may_step` holds another (a second release would step
        from the next state before its command came).
        """
        self.recorded_ns = max(self.recorded_ns, stamp_ns)
        if self.held_ns is None or self.held_ns - self.recorded_ns > self.max_lag_ns:
            return False
        self.held_ns = None
        return True

    def check(self, wall: float) -> None:
        """
        Raise if a step has waited for the recorder longer than the timeout.

        Raises
        ------
        LockstepTimeoutError
            Naming the recorder and how far it got.

        """
        if self.held_ns is not None and wall - self._since > self.timeout:
            raise LockstepTimeoutError(
                f'the recorder reported no progress past t = {self.recorded_ns * 1e-9:.3f} s '
                f'within {self.timeout:g} s, with the simulation at t = '
                f'{self.held_ns * 1e-9:.3f} s: it stopped or cannot keep up (see its log)')
