"""
ROS time stamps of seconds: rounded to the nanosecond, and back.

Every stamp of the stack (message headers, bag timestamps, ``time_from_start``) is made
here, so the graph and the embedded runner round alike. No checks: callers that take user
input check that it is finite and non-negative first.
"""

NS_PER_S = 1_000_000_000
"""Nanoseconds per second."""


def stamp_ns(t_s: float) -> int:
    """Return ``t_s`` [s] as integer nanoseconds, rounded half to even."""
    return round(t_s * NS_PER_S)


def stamp_sec_nanosec(t_s: float) -> tuple[int, int]:
    """Return ``t_s`` [s] as ``(sec, nanosec)``, rounded as :func:`stamp_ns`."""
    return divmod(round(t_s * NS_PER_S), NS_PER_S)


def seconds_from_sec_nanosec(sec: int, nanosec: int) -> float:
    """Return the seconds [s] of a ``(sec, nanosec)`` stamp."""
    return float(sec) + float(nanosec) * 1e-9


def ns_from_sec_nanosec(sec: int, nanosec: int) -> int:
    """Return the integer nanoseconds of a ``(sec, nanosec)`` stamp."""
    return int(sec) * NS_PER_S + int(nanosec)
