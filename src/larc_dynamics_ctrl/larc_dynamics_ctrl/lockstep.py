"""When the controller node steps: on the setpoints guidance computed from the newest odometry.

Guidance answers every ``auv/odometry`` message with an ``auv/acceleration_setpoint`` and an
``auv/velocity_setpoint`` carrying that odometry's stamp. The controller node must step once
per odometry, with both setpoints of that stamp, to stay in the simulator's lockstep (the
pitch and yaw loops cannot afford a one-step delay, see ``doc/controller.md``). The three
messages reach the node on separate subscriptions, in an order neither DDS nor the executor
guarantees, so :class:`StepGate` decides, per arriving message, whether to step now and at
which stamp:

* when the odometry, the velocity setpoint and the acceleration setpoint of one stamp are all
  in, whichever arrives last, it steps at that stamp, once;
* when the odometry moves on and the previous stamp got its velocity setpoint but no
  acceleration (a guidance that publishes none: the acceleration is feedforward only), it
  steps at the previous stamp before taking the new odometry;
* a velocity setpoint that arrives after newer odometry (guidance lagging) is still used, at
  once, and counted in :attr:`late_steps`: acting on a late setpoint is better than holding
  the previous command until the watchdog's zero wrench;
* an odometry stamp older than the newest is an out-of-order message and changes nothing;
  when the controller resets (time went back: a simulator restart, a bag loop), the node
  calls :meth:`reset`.

Stamps are integer nanoseconds: at wall-clock epochs (1.7e9 s) float seconds resolve only
238 ns, and a round trip through them changes the stamp in about 7 % of cases.
"""

from __future__ import annotations


class StepGate:
    """Lockstep rule of the controller node over integer-nanosecond stamps."""

    def __init__(self) -> None:
        self.late_steps = 0
        self.reset()

    def reset(self) -> None:
        """Forget every stamp (the late-step count is kept)."""
        self.odometry_ns: int | None = None
        self.velocity_ns: int | None = None
        self.acceleration_ns: int | None = None
        self.stepped_ns: int | None = None

    def _new(self, ns: int) -> bool:
        return self.stepped_ns is None or ns > self.stepped_ns

    def _complete(self, ns: int) -> bool:
        return (self.odometry_ns == ns and self.velocity_ns == ns
                and self.acceleration_ns == ns and self._new(ns))

    def _step(self, ns: int) -> int:
        self.stepped_ns = ns
        return ns

    def on_odometry(self, ns: int) -> tuple[int | None, int | None]:
        """Take an odometry stamp; return ``(before, after)`` stamps to step at, or None.

        ``before`` is a step owed to the previous odometry (its velocity setpoint came, its
        acceleration did not), to run before the new odometry is handed to the controller;
        ``after`` is a step at ``ns`` itself when both setpoints were already in.
        """
        before = None
        previous = self.odometry_ns
        if previous is not None and ns < previous:
            return None, None
        if (previous is not None and ns != previous and self.velocity_ns == previous
                and self._new(previous)):
            before = self._step(previous)
        self.odometry_ns = ns
        return before, self._step(ns) if self._complete(ns) else None

    def on_velocity(self, ns: int) -> int | None:
        """Take a velocity setpoint stamp; return the stamp to step at now, or None."""
        self.velocity_ns = ns
        if not self._new(ns) or self.odometry_ns is None:
            return None
        if self._complete(ns):
            return self._step(ns)
        if ns < self.odometry_ns:
            self.late_steps += 1
            return self._step(ns)
        return None  # wait for the acceleration, or for the odometry of this stamp

    def on_acceleration(self, ns: int) -> int | None:
        """Take an acceleration setpoint stamp; return the stamp to step at now, or None."""
        self.acceleration_ns = ns
        return self._step(ns) if self._complete(ns) else None
