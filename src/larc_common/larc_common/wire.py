"""
The control-rate messages as CDR bytes, to and from the cores' types.

The nodes publish and take ``auv/odometry``, the setpoints, the wrench command and the
reference serialised (rclpy's raw publications and subscriptions): rclpy's conversion of
each message to and from a Python object cost more than the cores' work per step (profile
and figures: larc_common's doc/wire.md). These functions pair the :mod:`larc_common.cdr`
codecs with the frame rules of :mod:`larc_common.conversions`, so a serialised message
means what its object would: the same frames accepted, the same values, the same errors
(:class:`~larc_common.conversions.FrameError`, :class:`~larc_common.cdr.CdrLayoutError`,
both ``ValueError``). Stamps travel as integer nanoseconds and become seconds as
``sec + nanosec * 1e-9``, as :func:`larc_common.conversions.seconds` makes them.
"""

from __future__ import annotations

from larc_common import cdr, frames
from larc_common import conversions as cv
from larc_common.stamps import NS_PER_S, seconds_from_sec_nanosec
from larc_common.state import Nu, VehicleState, WrenchCommand
from larc_common.topics import FRAME_BASE_LINK_FSD, FRAME_ODOM_NED


def seconds_from_ns(ns: int) -> float:
    """Return the seconds [s] a node reads from a stamp of ``ns`` [ns]."""
    sec, nanosec = divmod(ns, NS_PER_S)
    return seconds_from_sec_nanosec(sec, nanosec)


def state_from_odometry(data: bytes) -> tuple[int, VehicleState]:
    """
    Return ``(stamp_ns, state)`` of a serialised ``nav_msgs/Odometry``.

    The frame pairs and conversions of :func:`larc_common.conversions.state_from_odometry`.
    """
    stamp, frame, child, v = cdr.decode_odometry(data)
    return stamp, cv.state_from_pose_twist(seconds_from_ns(stamp), frame, child,
                                           (v[0], v[1], v[2]), (v[3], v[4], v[5], v[6]),
                                           (v[43], v[44], v[45]), (v[46], v[47], v[48]))


def command_from_wrench(data: bytes) -> tuple[int, WrenchCommand]:
    """Return ``(stamp_ns, command)`` of a serialised ``geometry_msgs/WrenchStamped``."""
    stamp, frame, v = cdr.decode_stamped_vectors(data, 6)
    return stamp, cv.command_from_fields(frame, v[0], v[4], v[5])


def setpoint_from_twist(data: bytes) -> tuple[int, tuple[float, float, float, float]]:
    """
    Return ``(stamp_ns, (t, u, q, r))`` of a serialised velocity or acceleration setpoint.

    ``TwistStamped`` and ``AccelStamped`` share their layout, a header and 6 float64.
    """
    stamp, frame, v = cdr.decode_stamped_vectors(data, 6)
    return stamp, cv.setpoint_from_fields(frame, seconds_from_ns(stamp), v[0], v[4], v[5])


def covariance_from_diagonal(variances: tuple[float, ...] | None) -> tuple[float, ...]:
    """Return the 36 row-major values of a 6x6 covariance with diagonal ``variances``."""
    if variances is None:
        return (0.0,) * 36
    return tuple(variances[i] if i == j else 0.0 for i in range(6) for j in range(6))


class OdometryWriter:
    """
    Serialises 5-DOF states as ``nav_msgs/Odometry`` in ``odom_ned`` / ``base_link_fsd``.

    What :func:`larc_common.conversions.odometry_msg` builds, as bytes; the variances are the
    covariances' diagonals (None: zero covariance), fixed for the writer's life.
    """

    def __init__(self, pose_variance: tuple[float, ...] | None = None,
                 twist_variance: tuple[float, ...] | None = None) -> None:
        self._encoder = cdr.OdometryEncoder(FRAME_ODOM_NED, FRAME_BASE_LINK_FSD)
        self._pose_covariance = covariance_from_diagonal(pose_variance)
        self._twist_covariance = covariance_from_diagonal(twist_variance)

    def encode(self, sec: int, nanosec: int, state: VehicleState) -> bytes:
        """Return the bytes of ``state`` stamped ``(sec, nanosec)`` (not ``state.t``)."""
        x, y, z, theta, psi = state.eta
        return self.encode_pose(sec, nanosec, (x, y, z),
                                frames.euler_zyx_to_quaternion(0.0, theta, psi), state.nu)

    def encode_pose(self, sec: int, nanosec: int, position: frames.Vector3,
                    orientation: frames.Quaternion, nu: Nu) -> bytes:
        """Return :meth:`encode`'s bytes for a caller that has the quaternion already."""
        u, v, w, q, r = nu
        return self._encoder.encode_stamp(sec, nanosec, position, orientation,
                                          self._pose_covariance, (u, v, w), (0.0, q, r),
                                          self._twist_covariance)
