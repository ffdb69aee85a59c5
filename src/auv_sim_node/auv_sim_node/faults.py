"""
Faults of the odometry link: messages dropped, delayed or duplicated, reproducibly.

ROS-free: the simulator node and the embedded runner hand each step's odometry to
:class:`OdometryFaultInjector` and publish what it releases, in that order, so both executors
fly the same faults from the same seed. The rules and why (lockstep, the controller's
watchdog, the figures): doc/faults.md.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math
import random
from typing import Generic, TypeVar

from larc_common.params import ParameterError

T = TypeVar('T')


@dataclass(frozen=True)
class OdometryFaults:
    """
    What goes wrong with the odometry messages, each state drawn independently.

    Attributes
    ----------
    drop
        Probability that a state is never published [-].
    delay
        Probability that a state is published ``delay_steps`` steps late, with its own stamp,
        right after the state of that step [-]; ``drop + delay <= 1``. When that step's own
        state does not go out on time, the late one is lost with it (``expired``).
    delay_steps
        How many simulator steps a delayed state is held back [-], at least 1.
    duplicate
        Probability that a published state goes out twice in a row [-].
    seed
        Seed of the draws: the same seed gives the same faults.
    outage_start, outage_duration
        Every state of trial time ``[start, start + duration)`` is dropped [s]; a duration
        of 0 means no outage.

    """

    drop: float = 0.0
    delay: float = 0.0
    delay_steps: int = 1
    duplicate: float = 0.0
    seed: int = 0
    outage_start: float = 0.0
    outage_duration: float = 0.0

    def __post_init__(self) -> None:
        for name in ('drop', 'delay', 'duplicate'):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ParameterError(f'faults.{name} is a probability in [0, 1], got {value!r}')
        if self.drop + self.delay > 1.0:
            raise ParameterError(f'faults.drop + faults.delay must not exceed 1, got '
                                 f'{self.drop!r} + {self.delay!r}')
        if self.delay_steps < 1:
            raise ParameterError(f'faults.delay_steps must be at least 1, got '
                                 f'{self.delay_steps!r}')
        for name in ('outage_start', 'outage_duration'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ParameterError(f'faults.{name} must be a time >= 0 [s], got {value!r}')

    @property
    def enabled(self) -> bool:
        """Return whether any fault can happen."""
        return bool(self.drop or self.delay or self.duplicate or self.outage_duration)


@dataclass
class FaultCounts:
    """How many states met each fault so far (a state in the outage counts as dropped)."""

    states: int = 0
    dropped: int = 0
    delayed: int = 0
    duplicated: int = 0
    expired: int = 0
    """Delayed states lost: due at a step whose own state did not go out on time."""
    pending: int = 0
    """Delayed states not yet due (at the end of a trial: never published)."""

    def summary(self) -> str:
        """Return the counts in one line."""
        return (f'odometry faults: {self.dropped} dropped, {self.delayed} delayed '
                f'({self.expired} of them lost, {self.pending} still held), '
                f'{self.duplicated} duplicated, of {self.states} states')


@dataclass(frozen=True)
class Release(Generic[T]):
    """
    The messages to publish at one step, in this order.

    Attributes
    ----------
    messages
        The step's own state first (twice when duplicated), then the delayed states whose
        time has come, oldest first (each twice when duplicated).
    on_time
        Whether the step's own state is among them: only then does the stack answer the
        step with a command stamped with it.

    """

    messages: tuple[T, ...]
    on_time: bool


class OdometryFaultInjector(Generic[T]):
    """
    Decides, step by step, which odometry messages go out.

    Two uniform draws per state, whatever the settings, so that changing one probability
    does not move the draws of the others. A delayed state is released ``delay_steps`` after
    its own, right after that step's state, or lost if that one does not go out on time: it
    always arrives behind a newer stamp, as stale data out of order, and at most
    ``delay_steps`` old, so that no node acts on it (doc/faults.md says why that keeps
    lockstep deterministic).

    Parameters
    ----------
    faults
        The fault settings.
    dt
        Simulator step [s]; the outage's times are rounded to steps.

    """

    def __init__(self, faults: OdometryFaults, dt: float) -> None:
        self.faults = faults
        self.counts = FaultCounts()
        self._rng = random.Random(faults.seed)
        self._step = 0
        self._outage = (round(faults.outage_start / dt),
                        round((faults.outage_start + faults.outage_duration) / dt))
        self._held: deque[tuple[int, T, bool]] = deque()  # due step, message, duplicated

    def offer(self, message: T) -> Release[T]:
        """Take the next step's odometry ``message``; return what to publish now."""
        f, counts, k = self.faults, self.counts, self._step
        self._step += 1
        counts.states += 1
        fate, twice = self._rng.random(), self._rng.random() < f.duplicate
        begin, end = self._outage
        held = self._held
        due: list[T] = []
        released = 0
        while held and held[0][0] <= k:
            _, late, late_twice = held.popleft()
            due += [late, late] if late_twice else [late]
            released += 1
        out: list[T] = []
        if begin <= k < end or fate < f.drop:
            counts.dropped += 1
        elif fate < f.drop + f.delay:
            counts.delayed += 1
            counts.duplicated += twice
            held.append((k + f.delay_steps, message, twice))
        else:
            counts.duplicated += twice
            out = [message, message] if twice else [message]
        counts.pending = len(held)
        if not out:
            counts.expired += released
            return Release((), on_time=False)
        return Release(tuple(out + due), on_time=True)
