"""Trial time of the trajectory publisher: ROS time minus the trial's start, until the end."""

from __future__ import annotations

import math

from larc_common.errors import UserError

_END_SLACK_S = 1e-6  # a stamp a rounding error past the end still gets the last sample


class TrialClock:
    """
    Maps ROS time [s] to trial time on ``[0, duration]``.

    Parameters
    ----------
    duration
        Length of the route [s].
    start
        ROS time of trial time 0 [s]; None starts the trial at the first :meth:`tick`.

    """

    def __init__(self, duration: float, start: float | None = None) -> None:
        if not (math.isfinite(duration) and duration > 0.0):
            raise ValueError(f'route duration must be positive, got {duration!r}')
        self.duration = duration
        self.start = start
        self.complete = False

    def tick(self, now: float, ready: bool = True) -> float | None:
        """
        Return the trial time at ROS time ``now`` [s], or None outside the trial.

        None before the start and after the end, where :attr:`complete` becomes true. With
        no start given, the first tick with ``ready`` (the graph is up) starts the trial.
        """
        if self.start is None:
            if not ready:
                return None
            self.start = now
        t = self.ahead(now)
        if t is None and now - self.start > self.duration:
            self.complete = True
        return t

    def ahead(self, now: float) -> float | None:
        """
        Return the trial time the trial will have at ROS time ``now`` [s], changing nothing.

        None before the start (or with none yet) and past the end. What :meth:`tick` would
        return at ``now``, for a reference published before its time.
        """
        if self.start is None:
            return None
        t = now - self.start
        if t < 0.0 or t > self.duration + _END_SLACK_S:
            return None
        return min(t, self.duration)


class OdometryTimeoutError(UserError, RuntimeError):
    """The vehicle driver's odometry did not come before the trial could start."""


class OdometryWait:
    """
    Hold a vehicle trial's start until the driver's first odometry, for ``timeout`` [s].

    The wait counts from the first :meth:`ready` call, on the ROS clock.
    """

    def __init__(self, timeout: float) -> None:
        if not (math.isfinite(timeout) and timeout > 0.0):
            raise ValueError(f'odometry timeout must be positive, got {timeout!r}')
        self.timeout = timeout
        self.arrived = False
        self._first: float | None = None

    def ready(self, now: float) -> bool:
        """
        Return whether odometry has arrived by ROS time ``now`` [s].

        Raises
        ------
        OdometryTimeoutError
            When ``timeout`` has passed without it.

        """
        if self.arrived:
            return True
        if self._first is None:
            self._first = now
        if now - self._first > self.timeout:
            raise OdometryTimeoutError(
                f'no auv/odometry within {self.timeout:g} s: start the vehicle driver (its '
                'contract is in docs/vehicle_driver.md) or check its topic and domain')
        return False
