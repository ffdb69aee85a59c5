"""
Which arriving odometry guidance acts on: only news, newer than every stamp it has seen.

A repeated stamp (a duplicated message) or an older one arriving behind newer ones (stale
data, late) is ignored: the controller would not step on its setpoints (its StepGate drops
odometry older than its newest), and guidance's command filter would take it for time going
back and restart. An odometry older than the newest by more than ``restart_after`` is a new
time base (a simulator restart, a bag loop) and is served. ROS-free; stamps are integer
nanoseconds.
"""

from __future__ import annotations

RESTART_AFTER_S = 1.0
"""
Step back [s] beyond which an odometry is a restart, not a late message.

At least the controller's ``stale_timeout`` (0.2 s), which resets it on a larger step back,
so that guidance never restarts its filter for a message the controller ignores.
"""


class OdometryOrder:
    """
    The newest odometry stamp seen, and how many arrivals were ignored.

    Parameters
    ----------
    restart_after_ns
        Step back [ns] beyond which a stamp starts over instead of being ignored.

    """

    def __init__(self, restart_after_ns: int = round(RESTART_AFTER_S * 1e9)) -> None:
        if restart_after_ns <= 0:
            raise ValueError(f'restart_after_ns must be positive, got {restart_after_ns!r}')
        self.restart_after_ns = restart_after_ns
        self.newest_ns: int | None = None
        self.ignored = 0

    def take(self, ns: int) -> bool:
        """Return whether an odometry stamped ``ns`` [ns] is news (it becomes the newest)."""
        newest = self.newest_ns
        if newest is not None and newest - self.restart_after_ns <= ns <= newest:
            self.ignored += 1
            return False
        self.newest_ns = ns
        return True
