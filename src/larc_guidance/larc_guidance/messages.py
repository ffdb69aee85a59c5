"""
The reference and path messages of the trajectory publisher (duck-typed, see larc_common).

``auv/reference`` is a ``trajectory_msgs/MultiDOFJointTrajectory`` in ``odom_ned`` with one
joint, ``base_link_fsd``, and one point:

* ``transforms[0]``: translation = desired position ``p_d`` [m, NED]; rotation = the
  Serret-Frenet frame, the ZYX attitude ``(0, theta_d, psi_d)``;
* ``velocities[0]``: linear = ``p_d'`` [m/s, NED]; angular = the path frame's angular
  velocity in NED, ``(-sin(psi_d) theta_d', cos(psi_d) theta_d', psi_d')`` [rad/s];
* ``accelerations[0]``: linear = ``p_d''`` [m/s^2]; angular = the derivative of that angular
  velocity [rad/s^2];
* ``time_from_start``: the trial time ``t`` [s] (the header stamp is the ROS time).

This is the standard type for a timed 6-DOF setpoint; ``psi_d`` travels as a quaternion,
so receivers get it wrapped (guidance only uses it through trigonometry and wrapped
differences). ``auv/path`` is a ``nav_msgs/Path`` of poses along the route, each stamped
with its trial time.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from larc_common import cdr, frames
from larc_common import conversions as cv
from larc_common.kinematics import angular_rates_in_ned, euler_rates_from_ned
from larc_common.lanes import SCALAR
from larc_common.stamps import seconds_from_sec_nanosec, stamp_sec_nanosec
from larc_common.topics import FRAME_BASE_LINK_FSD, FRAME_ODOM_NED
from larc_common.wire import seconds_from_ns
from larc_guidance.trajectory import ReferenceSample, Trajectory


def _duration(types: cv.MessageTypes, t: float) -> Any:
    sec, nanosec = stamp_sec_nanosec(t)
    return types.Duration(sec=sec, nanosec=nanosec)


def reference_fields(sample: ReferenceSample, xp: Any = SCALAR
                     ) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """
    Return the point's transform (translation, quaternion), velocity and acceleration.

    The twists' angular parts are the path frame's angular velocity in NED and its
    derivative, from the Euler-angle rates of ``sample``. ``xp``: a sample of floats, or of
    arrays of lanes (:mod:`larc_common.lanes`).
    """
    qx, qy, qz, qw = frames.euler_zyx_to_quaternion(0.0, sample.theta_d, sample.psi_d, xp)
    omega, omega_rate = angular_rates_in_ned(sample.psi_d, sample.theta_d_rate,
                                             sample.psi_d_rate, sample.theta_d_accel,
                                             sample.psi_d_accel, xp)
    return ((*sample.position, qx, qy, qz, qw), (*sample.velocity, *omega),
            (*sample.acceleration, *omega_rate))


def reference_msg(types: cv.MessageTypes, stamp_s: float, sample: ReferenceSample) -> Any:
    """Build ``auv/reference`` for ``sample`` published at ROS time ``stamp_s`` [s]."""
    transform, velocity, acceleration = reference_fields(sample)

    def vec(v: tuple[float, ...]) -> Any:
        return types.Vector3(x=v[0], y=v[1], z=v[2])

    def twist(v: tuple[float, ...]) -> Any:
        return types.Twist(linear=vec(v[:3]), angular=vec(v[3:]))

    point = types.MultiDOFJointTrajectoryPoint(
        transforms=[types.Transform(
            translation=vec(transform[:3]),
            rotation=types.Quaternion(x=transform[3], y=transform[4], z=transform[5],
                                      w=transform[6]))],
        velocities=[twist(velocity)], accelerations=[twist(acceleration)],
        time_from_start=_duration(types, sample.t))
    return types.MultiDOFJointTrajectory(header=cv.header(types, stamp_s, FRAME_ODOM_NED),
                                         joint_names=[FRAME_BASE_LINK_FSD], points=[point])


def sample_from_reference_msg(msg: Any) -> tuple[float, ReferenceSample]:
    """
    Return ``(stamp [s], sample)`` of an ``auv/reference`` message.

    Raises
    ------
    larc_common.conversions.FrameError
        If it is not in ``odom_ned`` or does not hold exactly one point with one transform,
        one velocity and one acceleration.

    """
    if msg.header.frame_id != FRAME_ODOM_NED or len(msg.points) != 1:
        raise cv.FrameError(f'reference in frame {msg.header.frame_id!r} with '
                            f'{len(msg.points)} points: expected one point in {FRAME_ODOM_NED!r}')
    point = msg.points[0]
    counts = (len(point.transforms), len(point.velocities), len(point.accelerations))
    if counts != (1, 1, 1):
        raise cv.FrameError(f'reference point with {counts[0]} transforms, {counts[1]} '
                            f'velocities and {counts[2]} accelerations: expected one of each')
    tr, vel, acc = point.transforms[0], point.velocities[0], point.accelerations[0]
    r, p = tr.rotation, tr.translation

    def six(twist: Any) -> tuple[float, ...]:
        return (twist.linear.x, twist.linear.y, twist.linear.z, twist.angular.x,
                twist.angular.y, twist.angular.z)

    t = seconds_from_sec_nanosec(point.time_from_start.sec, point.time_from_start.nanosec)
    return cv.seconds(msg.header.stamp), sample_from_reference_fields(
        t, (p.x, p.y, p.z, r.x, r.y, r.z, r.w), six(vel), six(acc))


class ReferenceWriter:
    """Serialises ``auv/reference`` as :func:`reference_msg` builds it, as CDR bytes."""

    def __init__(self) -> None:
        self._encoder = cdr.ReferenceEncoder(FRAME_ODOM_NED, FRAME_BASE_LINK_FSD)

    def encode(self, stamp_s: float, sample: ReferenceSample) -> bytes:
        """Return the bytes of the reference of ``sample`` published at ``stamp_s`` [s]."""
        return self._encoder.encode(stamp_s, *reference_fields(sample), sample.t)

    def encode_stamp(self, sec: int, nanosec: int, sample: ReferenceSample) -> bytes:
        """Return :meth:`encode`'s bytes for the stamp ``(sec, nanosec)``."""
        return self._encoder.encode_stamp(sec, nanosec, *reference_fields(sample), sample.t)

    def encode_fields_stamp(self, sec: int, nanosec: int, fields: ReferenceFields) -> bytes:
        """Return :meth:`encode_stamp`'s bytes for a sample's fields, already computed."""
        return self._encoder.encode_stamp(sec, nanosec, fields.transform, fields.velocity,
                                          fields.acceleration, fields.t)


class ReferenceFields(NamedTuple):
    """
    What ``auv/reference`` carries of a sample (:func:`reference_fields`), and its time.

    Computed for many samples at once on lanes, it spares a recorder one sample a step.
    """

    transform: tuple[float, ...]
    velocity: tuple[float, ...]
    acceleration: tuple[float, ...]
    t: float


def sample_from_reference_cdr(data: bytes) -> tuple[int, float, ReferenceSample]:
    """
    Return ``(stamp [ns], stamp [s], sample)`` of a serialised ``auv/reference``.

    Raises
    ------
    larc_common.conversions.FrameError
        If it is not in ``odom_ned``.
    larc_common.cdr.CdrLayoutError
        If it does not hold exactly one point with one transform, velocity and acceleration.

    """
    stamp, frame, transform, velocity, acceleration, t = cdr.decode_reference(data)
    if frame != FRAME_ODOM_NED:
        raise cv.FrameError(f'reference in frame {frame!r}: expected {FRAME_ODOM_NED!r}')
    sample = sample_from_reference_fields(t, transform, velocity, acceleration)
    return stamp, seconds_from_ns(stamp), sample


def sample_from_reference_fields(t: float, transform: tuple[float, ...],
                                 velocity: tuple[float, ...],
                                 acceleration: tuple[float, ...],
                                 xp: Any = SCALAR) -> ReferenceSample:
    """
    Return the sample of a reference point's fields at trial time ``t`` [s].

    ``transform`` is translation + quaternion (x, y, z, w); ``velocity`` and
    ``acceleration`` are the linear and angular parts of the point's twists. ``xp``: fields
    of floats, or of arrays of lanes (:mod:`larc_common.lanes`).
    """
    _, theta_d, psi_d = frames.quaternion_to_euler_zyx(frames.normalize_quaternion(
        (transform[3], transform[4], transform[5], transform[6]), xp), xp)
    theta_d_rate, psi_d_rate, theta_d_accel, psi_d_accel = euler_rates_from_ned(
        psi_d, (velocity[3], velocity[4], velocity[5]),
        (acceleration[3], acceleration[4], acceleration[5]), xp)
    vx, vy, vz = linear_v = (velocity[0], velocity[1], velocity[2])
    ax, ay, az = linear_a = (acceleration[0], acceleration[1], acceleration[2])
    # Sums from 0.0, as sum() adds from 0: a lone -0.0 term gives +0.0.
    speed = xp.sqrt(0.0 + vx * vx + vy * vy + vz * vz)
    along = 0.0 + vx * ax + vy * ay + vz * az
    moving = speed > 0.0
    if xp.all(moving):
        speed_rate = along / speed
    else:  # standing still: no rate (a division by zero in those lanes otherwise)
        speed_rate = xp.where(moving, along / xp.where(moving, speed, 1.0), 0.0)
    return ReferenceSample(
        t=t, position=(transform[0], transform[1], transform[2]), velocity=linear_v,
        acceleration=linear_a, speed=speed, speed_rate=speed_rate, theta_d=theta_d,
        psi_d=psi_d, theta_d_rate=theta_d_rate, psi_d_rate=psi_d_rate,
        theta_d_accel=theta_d_accel, psi_d_accel=psi_d_accel)


def path_msg(types: cv.MessageTypes, stamp_s: float, trajectory: Trajectory,
             resolution: float) -> Any:
    """Build ``auv/path``: poses every ``resolution`` seconds of trial time, end included."""
    count = max(1, math.ceil(trajectory.duration / resolution))
    poses = []
    for k in range(count + 1):
        t = min(k * resolution, trajectory.duration)
        s = trajectory.sample(t)
        qx, qy, qz, qw = frames.euler_zyx_to_quaternion(0.0, s.theta_d, s.psi_d)
        poses.append(types.PoseStamped(
            header=cv.header(types, t, FRAME_ODOM_NED),
            pose=types.Pose(position=types.Point(x=s.position[0], y=s.position[1],
                                                 z=s.position[2]),
                            orientation=types.Quaternion(x=qx, y=qy, z=qz, w=qw))))
    return types.Path(header=cv.header(types, stamp_s, FRAME_ODOM_NED), poses=poses)
