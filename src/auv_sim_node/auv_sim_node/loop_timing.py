"""
How the control loop kept time, seen from the simulator: latency and late steps.

ROS-free: the node feeds in the stamps it publishes and receives, with wall-clock readings.
The latency of a step is the wall time from publishing the odometry stamped t to receiving
the first wrench command stamped t (commands copy their odometry's stamp). A step is late
when the plant steps from the state stamped t with a command computed for other odometry:
an older one, because the one for t had not arrived, or none yet. In lockstep no step is
late by construction, and the latency is the stack's round trip.
"""

from __future__ import annotations

from array import array
from dataclasses import asdict, dataclass
import json
from pathlib import Path
from typing import Any

import numpy as np

_PENDING_LIMIT = 1000  # unanswered stamps kept; older ones can no longer be answered in time


@dataclass(frozen=True)
class LoopTimingSummary:
    """
    Latency percentiles [s] over the answered steps, the late steps, the odometry sent.

    ``latency_p50`` etc. are None when no command answered any odometry.
    ``odometry_published`` counts the odometry messages that went out (a faulted one
    withheld is not counted, a duplicate is twice): what a complete bag holds.
    """

    steps: int
    late_steps: int
    answered: int
    latency_p50: float | None
    latency_p99: float | None
    latency_max: float | None
    odometry_published: int

    @property
    def late_fraction(self) -> float:
        """Late steps over all steps (0 when nothing stepped)."""
        return self.late_steps / self.steps if self.steps else 0.0

    def line(self) -> str:
        """One line for a trial's summary, latencies in ms."""
        late = (f'late steps {self.late_steps} of {self.steps} '
                f'({100.0 * self.late_fraction:.2f} %)')
        if self.latency_p50 is None or self.latency_p99 is None or self.latency_max is None:
            return f'odometry-to-wrench latency: no command answered; {late}'
        return (f'odometry-to-wrench latency p50 {1e3 * self.latency_p50:.2f} ms, p99 '
                f'{1e3 * self.latency_p99:.2f} ms, max {1e3 * self.latency_max:.2f} ms over '
                f'{self.answered} commands; {late}')

    def write(self, path: Path) -> None:
        """Write as JSON, atomically (a half-written report is never read)."""
        staged = path.with_name(f'.{path.name}.partial')
        staged.write_text(json.dumps(asdict(self), indent=1) + '\n', encoding='utf-8')
        staged.replace(path)

    @classmethod
    def read(cls, path: Path) -> LoopTimingSummary:
        """Read a report :meth:`write` wrote."""
        document: dict[str, Any] = json.loads(path.read_text(encoding='utf-8'))
        return cls(**document)


class LoopTiming:
    """Collects the simulator's view of the loop (see the module docstring)."""

    def __init__(self) -> None:
        self._published: dict[int, float] = {}
        self._latencies = array('d')
        self._held_ns: int | None = None
        self.steps = 0
        self.late_steps = 0
        self.odometry_published = 0

    def published(self, stamp_ns: int, wall: float) -> None:
        """Record that the odometry stamped ``stamp_ns`` went out at ``wall`` [s]."""
        self._published[stamp_ns] = wall
        self.odometry_published += 1
        if len(self._published) > _PENDING_LIMIT:
            del self._published[next(iter(self._published))]  # the oldest (insertion order)

    def command(self, stamp_ns: int, wall: float) -> None:
        """Record a command stamped ``stamp_ns``, taken by the plant, arriving at ``wall``."""
        self._held_ns = stamp_ns
        sent = self._published.pop(stamp_ns, None)
        if sent is not None:
            self._latencies.append(wall - sent)

    def stepped(self, state_ns: int, published: bool = True) -> None:
        """
        Record a plant step from the state stamped ``state_ns`` with the held command.

        ``published``: whether that state went out (odometry faults withhold some). A step
        from one withheld is late whatever the stamp of the held command: no command can
        have been computed from it (a watchdog's zero stamped with the clock's time can
        carry its stamp).
        """
        self.steps += 1
        if self._held_ns != state_ns or not published:
            self.late_steps += 1

    def summary(self) -> LoopTimingSummary:
        """Return the percentiles and counts so far."""
        if not self._latencies:
            return LoopTimingSummary(self.steps, self.late_steps, 0, None, None, None,
                                     self.odometry_published)
        latencies = np.frombuffer(self._latencies, dtype=float)
        p50, p99 = np.percentile(latencies, [50.0, 99.0])
        return LoopTimingSummary(self.steps, self.late_steps, len(latencies), float(p50),
                                 float(p99), float(latencies.max()), self.odometry_published)
