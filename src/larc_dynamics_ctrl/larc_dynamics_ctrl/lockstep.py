"""
When the controller node steps: once per odometry, on the setpoints computed from it.

Guidance answers every ``auv/odometry`` message with an ``auv/acceleration_setpoint`` and an
``auv/velocity_setpoint`` carrying that odometry's stamp. The controller node must step once
per odometry, with the setpoints of that stamp, to stay in the simulator's lockstep (the
pitch and yaw loops cannot afford a one-step delay, see ``doc/controller.md``). The three
messages reach the node on separate subscriptions, in an order neither DDS nor the executor
guarantees, so :class:`StepGate` decides, per arriving message, whether to step now. A step
always acts on the newest odometry (the one the node has handed to the controller) and
consumes it: there is never a second command for one odometry.

* On time: once the newest odometry, its velocity setpoint and its acceleration setpoint are
  all in, whichever arrives last, it steps. Setpoints that arrive before their odometry are
  remembered (a few stamps back), so an odometry that lags guidance still gets its step.
* No acceleration: until the first acceleration setpoint ever arrives, the velocity setpoint
  alone is enough (a guidance that publishes none; the acceleration is feedforward only).
* Lost acceleration: when the odometry moves on and the previous one had its velocity setpoint
  but never got its step, it steps for the previous one first.
* Late: a velocity setpoint older than the newest odometry, and newer than any setpoint a step
  has used, steps at once on the newest odometry, and counts in :attr:`late_steps`: with a
  guidance that lags by one period the vehicle still gets one command per odometry, one
  period late, instead of waiting for the watchdog's zero wrench.
* An odometry stamp older than the newest is an out-of-order message and changes nothing;
  when the controller resets (time went back: a simulator restart, a bag loop), the node calls
  :meth:`reset`.

Stamps are integer nanoseconds: at wall-clock epochs (1.7e9 s) float seconds resolve only
238 ns, and a round trip through them changes the stamp in about 7 % of cases.
"""

from __future__ import annotations

_MEMORY = 16  # setpoint stamps remembered ahead of their odometry


class StepGate:
    """Lockstep rule of the controller node over integer-nanosecond stamps."""

    def __init__(self) -> None:
        self.late_steps = 0
        self.acceleration_seen = False
        self.reset()

    def reset(self) -> None:
        """Forget every stamp (the late-step count and :attr:`acceleration_seen` are kept)."""
        self.odometry_ns: int | None = None
        self._stepped_odometry_ns: int | None = None
        self._used_velocity_ns: int | None = None
        self._velocities: list[int] = []
        self._accelerations: list[int] = []

    def _stepped(self) -> bool:
        return self.odometry_ns is not None and self._stepped_odometry_ns == self.odometry_ns

    def _on_time(self) -> bool:
        ns = self.odometry_ns
        return (ns is not None and not self._stepped() and ns in self._velocities
                and (ns in self._accelerations or not self.acceleration_seen))

    def _step(self, velocity_ns: int | None) -> bool:
        """Consume the newest odometry with the velocity setpoint of ``velocity_ns``."""
        self._stepped_odometry_ns = self.odometry_ns
        self._used_velocity_ns = velocity_ns
        return True

    @staticmethod
    def _remember(stamps: list[int], ns: int) -> None:
        if ns not in stamps:
            stamps.append(ns)
            if len(stamps) > _MEMORY:
                del stamps[0]

    def on_odometry(self, ns: int) -> tuple[bool, bool]:
        """
        Take an odometry stamp; return ``(before, after)``: whether to step now.

        ``before``: step for the previous odometry (it had its velocity setpoint, its
        acceleration never came), before the new odometry is handed to the controller;
        ``after``: step on the new odometry, whose setpoints were already in.
        """
        previous = self.odometry_ns
        if previous is not None and ns <= previous:
            return False, False  # out of order, or a duplicate
        before = (previous is not None and not self._stepped()
                  and previous in self._velocities and self._step(previous))
        self.odometry_ns = ns
        after = self._on_time() and self._step(ns)
        return bool(before), after

    def on_velocity(self, ns: int) -> bool:
        """Take a velocity setpoint stamp; return whether to step now."""
        self._remember(self._velocities, ns)
        odometry = self.odometry_ns
        if odometry is None or self._stepped():
            return False
        if self._on_time():
            return self._step(odometry)
        if ns < odometry and (self._used_velocity_ns is None or ns > self._used_velocity_ns):
            self.late_steps += 1
            return self._step(ns)
        return False  # wait for the acceleration, or for the odometry of this stamp

    def on_acceleration(self, ns: int) -> bool:
        """Take an acceleration setpoint stamp; return whether to step now."""
        self.acceleration_seen = True
        self._remember(self._accelerations, ns)
        return self._on_time() and self._step(self.odometry_ns)
