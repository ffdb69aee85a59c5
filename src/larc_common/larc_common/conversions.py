"""
Conversions between the cores' plain types and ROS 2 messages.

The functions are duck-typed on message field names: they build messages from a
:class:`MessageTypes` bundle of classes, which comes from the generated rclpy modules on a
ROS machine (:func:`message_types_from_rclpy`) or from the ``rosbags`` typestore for ROS 2
Jazzy everywhere else (:func:`message_types_from_typestore`). Both kinds of class accept every
field as a keyword argument, so the same code serves the nodes, the embedded runner and the
tests.

On the wire, odometry is in ``odom_ned`` with child ``base_link_fsd`` (NED position, ZYX
orientation of the FSD body, body-frame twist) and wrenches are in ``base_link_fsd``. Readers
also accept the REP-105 frames ``odom`` / ``base_link`` and convert them, so a vehicle driver
that speaks ENU/FLU can be plugged in.
"""

from __future__ import annotations

import array
from dataclasses import dataclass
import math
from typing import Any

from larc_common import frames, kernels
from larc_common.errors import UserError
from larc_common.stamps import ns_from_sec_nanosec, seconds_from_sec_nanosec, stamp_sec_nanosec
from larc_common.state import Eta, Nu, VehicleState, Wrench5, WrenchCommand
from larc_common.topics import FRAME_BASE_LINK, FRAME_BASE_LINK_FSD, FRAME_ODOM, FRAME_ODOM_NED
import numpy as np


class FrameError(UserError, ValueError):
    """A message is expressed in a frame this stack cannot interpret."""


@dataclass(frozen=True)
class MessageTypes:
    """The message classes the conversions build, by their ROS names."""

    Time: Any
    Header: Any
    Point: Any
    Quaternion: Any
    Pose: Any
    PoseWithCovariance: Any
    Vector3: Any
    Twist: Any
    TwistWithCovariance: Any
    Odometry: Any
    Wrench: Any
    WrenchStamped: Any
    Clock: Any
    Transform: Any
    TransformStamped: Any
    TFMessage: Any
    TwistStamped: Any
    Accel: Any
    AccelStamped: Any
    Vector3Stamped: Any
    PoseStamped: Any
    Path: Any
    Duration: Any
    MultiDOFJointTrajectory: Any
    MultiDOFJointTrajectoryPoint: Any
    DiagnosticArray: Any
    DiagnosticStatus: Any
    KeyValue: Any
    Float64MultiArray: Any
    MultiArrayLayout: Any
    MultiArrayDimension: Any
    float64_sequence: Any
    """Builds the value of an unbounded ``float64[]`` field from floats: a numpy array for
    the rosbags classes, an ``array.array('d')`` for rclpy's (its setters accept no numpy
    array there)."""


_TYPE_NAMES = {
    'Time': 'builtin_interfaces/msg/Time',
    'Header': 'std_msgs/msg/Header',
    'Point': 'geometry_msgs/msg/Point',
    'Quaternion': 'geometry_msgs/msg/Quaternion',
    'Pose': 'geometry_msgs/msg/Pose',
    'PoseWithCovariance': 'geometry_msgs/msg/PoseWithCovariance',
    'Vector3': 'geometry_msgs/msg/Vector3',
    'Twist': 'geometry_msgs/msg/Twist',
    'TwistWithCovariance': 'geometry_msgs/msg/TwistWithCovariance',
    'Odometry': 'nav_msgs/msg/Odometry',
    'Wrench': 'geometry_msgs/msg/Wrench',
    'WrenchStamped': 'geometry_msgs/msg/WrenchStamped',
    'Clock': 'rosgraph_msgs/msg/Clock',
    'Transform': 'geometry_msgs/msg/Transform',
    'TransformStamped': 'geometry_msgs/msg/TransformStamped',
    'TFMessage': 'tf2_msgs/msg/TFMessage',
    'TwistStamped': 'geometry_msgs/msg/TwistStamped',
    'Accel': 'geometry_msgs/msg/Accel',
    'AccelStamped': 'geometry_msgs/msg/AccelStamped',
    'Vector3Stamped': 'geometry_msgs/msg/Vector3Stamped',
    'PoseStamped': 'geometry_msgs/msg/PoseStamped',
    'Path': 'nav_msgs/msg/Path',
    'Duration': 'builtin_interfaces/msg/Duration',
    'MultiDOFJointTrajectory': 'trajectory_msgs/msg/MultiDOFJointTrajectory',
    'MultiDOFJointTrajectoryPoint': 'trajectory_msgs/msg/MultiDOFJointTrajectoryPoint',
    'DiagnosticArray': 'diagnostic_msgs/msg/DiagnosticArray',
    'DiagnosticStatus': 'diagnostic_msgs/msg/DiagnosticStatus',
    'KeyValue': 'diagnostic_msgs/msg/KeyValue',
    'Float64MultiArray': 'std_msgs/msg/Float64MultiArray',
    'MultiArrayLayout': 'std_msgs/msg/MultiArrayLayout',
    'MultiArrayDimension': 'std_msgs/msg/MultiArrayDimension',
}


def message_types_from_typestore(typestore: Any) -> MessageTypes:
    """Bundle the classes of a ``rosbags`` typestore (use ``Stores.ROS2_JAZZY``)."""
    return MessageTypes(**{field: typestore.types[name] for field, name in _TYPE_NAMES.items()},
                        float64_sequence=_numpy_float64)


def _numpy_float64(values: Any) -> np.ndarray[Any, np.dtype[np.float64]]:
    return np.asarray(values, dtype=np.float64)


def _array_float64(values: Any) -> array.array[float]:
    return array.array('d', values)


OPTIONAL_RCLPY_PACKAGES = frozenset({'tf2_msgs'})
"""Message packages a ROS 2 Python install may lack: the Jazzy wheels from the Python
package registry have no ``tf2_msgs``. Their classes are None in the bundle, and the nodes
that need them say so (see :func:`missing_message_packages`)."""


def missing_message_packages(types: MessageTypes) -> list[str]:
    """Return the optional message packages whose classes ``types`` lacks, sorted."""
    return sorted({_TYPE_NAMES[field].split('/')[0] for field in _TYPE_NAMES
                   if getattr(types, field) is None})


def message_types_from_rclpy() -> MessageTypes:
    """
    Bundle the generated rclpy message classes.

    A package of :data:`OPTIONAL_RCLPY_PACKAGES` that is not installed leaves its classes
    None; any other missing package raises ImportError.
    """
    import importlib

    classes: dict[str, Any] = {}
    for field, name in _TYPE_NAMES.items():
        package, _, cls = name.split('/')
        try:
            module = importlib.import_module(f'{package}.msg')
        except ImportError:
            if package not in OPTIONAL_RCLPY_PACKAGES:
                raise
            classes[field] = None
            continue
        classes[field] = getattr(module, cls)
    return MessageTypes(**classes, float64_sequence=_array_float64)


def stamp(types: MessageTypes, t: float) -> Any:
    """``builtin_interfaces/Time`` for ``t`` seconds, rounded to the nanosecond."""
    if not math.isfinite(t) or t < 0.0:
        raise ValueError(f'cannot stamp time {t!r}: ROS time must be finite and non-negative')
    sec, nanosec = stamp_sec_nanosec(t)
    return types.Time(sec=sec, nanosec=nanosec)


def seconds(time_msg: Any) -> float:
    """Seconds of a ``builtin_interfaces/Time``."""
    return seconds_from_sec_nanosec(time_msg.sec, time_msg.nanosec)


def nanoseconds(time_msg: Any) -> int:
    """Integer nanoseconds of a ``builtin_interfaces/Time`` (bag timestamps use these)."""
    return ns_from_sec_nanosec(time_msg.sec, time_msg.nanosec)


def header(types: MessageTypes, t: float, frame_id: str) -> Any:
    """``std_msgs/Header`` stamped at ``t`` seconds."""
    return types.Header(stamp=stamp(types, t), frame_id=frame_id)


def _covariance(diagonal: tuple[float, ...] | None) -> np.ndarray[Any, np.dtype[np.float64]]:
    matrix = np.zeros((6, 6))
    if diagonal is not None:
        matrix[np.diag_indices(6)] = diagonal
    return matrix.reshape(36)


def odometry_msg(types: MessageTypes, state: VehicleState, *,
                 pose_variance: tuple[float, ...] | None = None,
                 twist_variance: tuple[float, ...] | None = None) -> Any:
    """
    ``nav_msgs/Odometry`` in ``odom_ned`` / ``base_link_fsd`` for a 5-DOF state.

    Roll and roll rate are zero (the 5-DOF model neglects roll). The variances, if given, are
    the diagonals of the 6x6 covariances in (x, y, z, rot x, rot y, rot z) order [m^2, rad^2]
    and [(m/s)^2, (rad/s)^2]; zero covariance otherwise.
    """
    x, y, z, theta, psi = state.eta
    u, v, w, q, r = state.nu
    qx, qy, qz, qw = frames.euler_zyx_to_quaternion(0.0, theta, psi)
    pose = types.Pose(position=types.Point(x=x, y=y, z=z),
                      orientation=types.Quaternion(x=qx, y=qy, z=qz, w=qw))
    twist = types.Twist(linear=types.Vector3(x=u, y=v, z=w),
                        angular=types.Vector3(x=0.0, y=q, z=r))
    return types.Odometry(
        header=header(types, state.t, FRAME_ODOM_NED),
        child_frame_id=FRAME_BASE_LINK_FSD,
        pose=types.PoseWithCovariance(pose=pose, covariance=_covariance(pose_variance)),
        twist=types.TwistWithCovariance(twist=twist, covariance=_covariance(twist_variance)))


def state_from_odometry(msg: Any) -> VehicleState:
    """
    Return the 5-DOF state carried by a ``nav_msgs/Odometry``.

    Accepts ``odom_ned`` / ``base_link_fsd`` as published by this stack, and the REP-105
    pair ``odom`` / ``base_link`` (ENU / FLU), which it converts. Roll is dropped.

    Raises
    ------
    FrameError
        For any other frame pair.

    """
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    return state_from_pose_twist(seconds(msg.header.stamp), msg.header.frame_id,
                                 msg.child_frame_id, (p.x, p.y, p.z), (o.x, o.y, o.z, o.w),
                                 (lin.x, lin.y, lin.z), (ang.x, ang.y, ang.z))


@kernels.helper
def received_attitude(theta: float, psi: float) -> tuple[float, float]:
    """Return the pitch and yaw [rad] read back from the quaternion of ``theta``, ``psi``."""
    return attitude_from_quaternion(frames.euler_zyx_to_quaternion(0.0, theta, psi))


@kernels.helper
def attitude_from_quaternion(orientation: frames.Quaternion) -> tuple[float, float]:
    """
    Return the pitch and yaw [rad] of an odometry's orientation (body FSD in NED).

    Raises
    ------
    ValueError
        If the quaternion is zero or not finite.

    """
    _, theta, psi = frames.quaternion_to_euler_zyx(frames.normalize_quaternion(orientation))
    return theta, psi


def state_from_pose_twist(t: float, frame: str, child: str, position: frames.Vector3,
                          orientation: frames.Quaternion, linear: frames.Vector3,
                          angular: frames.Vector3) -> VehicleState:
    """Return the 5-DOF state of an odometry's fields (see :func:`state_from_odometry`)."""
    # The stack's own frames, at every step, are checked first.
    if frame != FRAME_ODOM_NED or child != FRAME_BASE_LINK_FSD:
        if frame != FRAME_ODOM or child != FRAME_BASE_LINK:
            raise FrameError(
                f'odometry in frame {frame!r} with child {child!r}: expected '
                f'{FRAME_ODOM_NED!r}/{FRAME_BASE_LINK_FSD!r} (or {FRAME_ODOM!r}/'
                f'{FRAME_BASE_LINK!r} in ENU/FLU); publish the vehicle odometry in one of '
                'these frame pairs')
        position, orientation = frames.pose_enu_flu_to_ned_fsd(position, orientation)
        linear, angular = frames.twist_flu_to_fsd(linear, angular)
    theta, psi = attitude_from_quaternion(orientation)
    eta: Eta = (position[0], position[1], position[2], theta, psi)
    nu: Nu = (linear[0], linear[1], linear[2], angular[1], angular[2])
    return VehicleState(t=t, eta=eta, nu=nu)


def wrench_msg(types: MessageTypes, t: float, force: frames.Vector3,
               torque: frames.Vector3) -> Any:
    """``geometry_msgs/WrenchStamped`` in ``base_link_fsd`` (forces [N], moments [N m])."""
    return types.WrenchStamped(
        header=header(types, t, FRAME_BASE_LINK_FSD),
        wrench=types.Wrench(force=types.Vector3(x=force[0], y=force[1], z=force[2]),
                            torque=types.Vector3(x=torque[0], y=torque[1], z=torque[2])))


def command_msg(types: MessageTypes, t: float, command: WrenchCommand) -> Any:
    """Build the actuated wrench command: force.x = tau1, torque.y = tau2, torque.z = tau3."""
    return wrench_msg(types, t, (command.tau1, 0.0, 0.0), (0.0, command.tau2, command.tau3))


def command_from_msg(msg: Any) -> WrenchCommand:
    """
    Return the actuated inputs of a ``WrenchStamped`` in ``base_link_fsd`` or ``base_link``.

    An empty frame id is read as ``base_link_fsd``. The unactuated components (force y, z,
    torque x) are ignored. Values are returned as given, NaN included: judging them is the
    receiver's job.

    Raises
    ------
    FrameError
        For any other frame.

    """
    f, m = msg.wrench.force, msg.wrench.torque
    return command_from_fields(msg.header.frame_id, f.x, m.y, m.z)


def command_from_fields(frame: str, force_x: float, torque_y: float,
                        torque_z: float) -> WrenchCommand:
    """Return :func:`command_from_msg` of a wrench's frame and actuated components."""
    if frame in (FRAME_BASE_LINK_FSD, ''):
        return WrenchCommand(tau1=force_x, tau2=torque_y, tau3=torque_z)
    if frame == FRAME_BASE_LINK:
        return WrenchCommand(tau1=force_x, tau2=-torque_y, tau3=-torque_z)
    raise FrameError(f'wrench command in frame {frame!r}: expected {FRAME_BASE_LINK_FSD!r} '
                     f'(FSD) or {FRAME_BASE_LINK!r} (FLU)')


def disturbance_msg(types: MessageTypes, t: float, tau_d: Wrench5) -> Any:
    """Build the applied 5-DOF disturbance as a ``WrenchStamped`` in ``base_link_fsd``."""
    du, dv, dw, dq, dr = tau_d
    return wrench_msg(types, t, (du, dv, dw), (0.0, dq, dr))


def clock_msg(types: MessageTypes, t: float) -> Any:
    """``rosgraph_msgs/Clock`` at ``t`` seconds."""
    return types.Clock(clock=stamp(types, t))


def transform_msg(types: MessageTypes, t: float, parent: str, child: str,
                  translation: frames.Vector3, rotation: frames.Quaternion) -> Any:
    """``geometry_msgs/TransformStamped`` of ``child`` in ``parent``."""
    return types.TransformStamped(
        header=header(types, t, parent), child_frame_id=child,
        transform=types.Transform(
            translation=types.Vector3(x=translation[0], y=translation[1], z=translation[2]),
            rotation=types.Quaternion(x=rotation[0], y=rotation[1], z=rotation[2],
                                      w=rotation[3])))


def static_frame_transforms(types: MessageTypes, t: float = 0.0) -> list[Any]:
    """
    Build the two static transforms that tie the maritime frames to REP-105.

    ``odom -> odom_ned`` (ENU to NED) and ``base_link -> base_link_fsd`` (FLU to FSD), both
    pure rotations at the same origin.
    """
    zero = (0.0, 0.0, 0.0)
    return [transform_msg(types, t, FRAME_ODOM, FRAME_ODOM_NED, zero, frames.Q_ENU_FROM_NED),
            transform_msg(types, t, FRAME_BASE_LINK, FRAME_BASE_LINK_FSD, zero,
                          frames.Q_FLU_FROM_FSD)]


def body_transform(types: MessageTypes, state: VehicleState) -> Any:
    """
    Build the dynamic transform ``odom -> base_link`` (ENU / FLU) of the vehicle.

    TF needs a tree: ``odom_ned`` and ``base_link_fsd`` are children of the REP-105 frames
    through the static transforms, so the vehicle pose is broadcast between the REP-105
    frames and the maritime pair follows from the tree.
    """
    x, y, z, theta, psi = state.eta
    position, orientation = frames.pose_ned_fsd_to_enu_flu(
        (x, y, z), frames.euler_zyx_to_quaternion(0.0, theta, psi))
    return transform_msg(types, state.t, FRAME_ODOM, FRAME_BASE_LINK, position, orientation)


def vector3_msg(types: MessageTypes, t: float, frame_id: str,
                vector: frames.Vector3) -> Any:
    """``geometry_msgs/Vector3Stamped`` of ``vector`` in ``frame_id``."""
    return types.Vector3Stamped(header=header(types, t, frame_id),
                                vector=types.Vector3(x=vector[0], y=vector[1], z=vector[2]))


def velocity_setpoint_msg(types: MessageTypes, t: float, u_d: float, q_d: float,
                          r_d: float) -> Any:
    """``TwistStamped`` in ``base_link_fsd``: linear.x = u_d, angular.y = q_d, angular.z = r_d."""
    return types.TwistStamped(header=header(types, t, FRAME_BASE_LINK_FSD),
                              twist=_surge_pitch_yaw(types, types.Twist, u_d, q_d, r_d))


def acceleration_setpoint_msg(types: MessageTypes, t: float, du_d: float, dq_d: float,
                              dr_d: float) -> Any:
    """``AccelStamped`` in ``base_link_fsd`` with the setpoint's time derivative."""
    return types.AccelStamped(header=header(types, t, FRAME_BASE_LINK_FSD),
                              accel=_surge_pitch_yaw(types, types.Accel, du_d, dq_d, dr_d))


def _surge_pitch_yaw(types: MessageTypes, cls: Any, u: float, q: float, r: float) -> Any:
    return cls(linear=types.Vector3(x=u, y=0.0, z=0.0), angular=types.Vector3(x=0.0, y=q, z=r))


def setpoint_from_msg(msg: Any) -> tuple[float, float, float, float]:
    """
    Return ``(t, u, q, r)`` of a velocity (``twist``) or acceleration (``accel``) setpoint.

    Raises
    ------
    FrameError
        If the message is not in ``base_link_fsd`` (an empty frame id is read as it).

    """
    body = msg.twist if hasattr(msg, 'twist') else msg.accel
    return setpoint_from_fields(msg.header.frame_id, seconds(msg.header.stamp), body.linear.x,
                                body.angular.y, body.angular.z)


def setpoint_from_fields(frame: str, t: float, u: float, q: float,
                         r: float) -> tuple[float, float, float, float]:
    """Return :func:`setpoint_from_msg` of a setpoint's frame, stamp [s] and components."""
    if frame not in (FRAME_BASE_LINK_FSD, ''):
        raise FrameError(f'setpoint in frame {frame!r}: expected {FRAME_BASE_LINK_FSD!r}')
    return t, u, q, r
