"""
When the controller node steps: once per odometry, on the setpoints computed from it.

Guidance answers every ``auv/odometry`` message with an acceleration and a velocity setpoint
carrying that odometry's stamp; the three reach the node on separate subscriptions, in no
guaranteed order. :class:`StepGate` decides, per arriving message, whether to step now, so
the node stays in the simulator's lockstep (the pitch and yaw loops cannot afford a one-step
delay). A step acts on the newest odometry and consumes it: never two commands for one
odometry. It also serves a guidance without accelerations, a lost acceleration and a
guidance one period late; the rule case by case: doc/controller.md, section 5.
Stamps are integer nanoseconds: at wall-clock epochs float seconds resolve only 238 ns.
"""

from __future__ import annotations

_MEMORY = 16  # setpoint stamps remembered ahead of their odometry


class StepGate:
    """
    Lockstep rule of the controller node over integer-nanosecond stamps.

    Each ``on_*`` method takes the stamp [ns] of an arriving message and says whether to
    step now (:meth:`on_odometry` for the previous and for the new odometry).
    :attr:`late_steps` counts the steps made on a setpoint older than the newest odometry,
    :attr:`ignored_odometry` the odometry not newer than the newest (duplicated or late).
    """

    def __init__(self) -> None:
        self.late_steps = 0
        self.ignored_odometry = 0
        self.acceleration_seen = False
        self.reset()

    def reset(self) -> None:
        """Forget every stamp (the counts and :attr:`acceleration_seen` are kept)."""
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
            self.ignored_odometry += 1
            return False, False  # out of order, or a duplicate
        before = (previous is not None and not self._stepped()
                  and previous in self._velocities and self._step(previous))
        self.odometry_ns = ns
        after = self._on_time() and self._step(ns)
        return bool(before), after

    def restart_at(self, ns: int) -> bool:
        """
        Start over at the odometry ``ns`` the controller reset on (time went back).

        :meth:`on_odometry` has just ignored it as older than the newest; it is taken now,
        so it does not count among the ignored. Return whether to step on it.
        """
        if self.odometry_ns is not None and ns <= self.odometry_ns:
            self.ignored_odometry -= 1
        self.reset()
        return self.on_odometry(ns)[1]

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
