"""
ROS time stamps of seconds: rounded to the nanosecond, and back.

Every stamp of the stack (message headers, bag timestamps, ``time_from_start``) is made
here, so the graph and the embedded runner round alike. No checks: callers that take user
input check that it is finite and non-negative first. ``xp``: floats, or arrays of lanes
(:mod:`larc_common.lanes`).
"""

from typing import Any

from larc_common.lanes import SCALAR

NS_PER_S = 1_000_000_000
"""Nanoseconds per second."""


def stamp_ns(t_s: float) -> int:
    """Return ``t_s`` [s] as integer nanoseconds, rounded half to even."""
    return round(t_s * NS_PER_S)


def stamp_sec_nanosec(t_s: float, xp: Any = SCALAR) -> tuple[int, int]:
    """Return ``t_s`` [s] as ``(sec, nanosec)``, rounded as :func:`stamp_ns`."""
    sec, nanosec = divmod(xp.round(t_s * NS_PER_S), NS_PER_S)
    return sec, nanosec


def seconds_from_sec_nanosec(sec: int, nanosec: int, xp: Any = SCALAR) -> float:
    """Return the seconds [s] of a ``(sec, nanosec)`` stamp."""
    seconds: float = xp.float(sec) + xp.float(nanosec) * 1e-9
    return seconds


def ns_from_sec_nanosec(sec: int, nanosec: int) -> int:
    """Return the integer nanoseconds of a ``(sec, nanosec)`` stamp."""
    return int(sec) * NS_PER_S + int(nanosec)
