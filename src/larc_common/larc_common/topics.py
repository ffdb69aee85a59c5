"""
The topic contract of the stack: names, message types, QoS and frames.

Every node and the embedded runner take their topic names and QoS from here, so the ROS graph
and the recorded bags agree. Topic names are relative (``auv/...``) so a whole stack can be
pushed into a namespace; ``/clock`` and the TF topics are absolute by ROS convention.

Frames follow the maritime REP-156 draft: ``odom_ned`` (x north, y east, z down) and
``base_link_fsd`` (x forward, y starboard, z down), connected to the REP-105 frames by the
static transforms ``odom -> odom_ned`` and ``base_link -> base_link_fsd``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

FRAME_ODOM = 'odom'
FRAME_ODOM_NED = 'odom_ned'
FRAME_BASE_LINK = 'base_link'
FRAME_BASE_LINK_FSD = 'base_link_fsd'
FRAME_PATH = 'path_sf'
"""Serret-Frenet frame of the desired path: x along-track, y cross-track, z normal."""


@dataclass(frozen=True)
class QosSpec:
    """
    A QoS profile in plain terms (mapped to rclpy's QoSProfile by the nodes).

    Attributes
    ----------
    depth
        History depth (KEEP_LAST).
    reliable
        RELIABLE if true, else BEST_EFFORT.
    transient_local
        TRANSIENT_LOCAL durability (late joiners get the last messages) if true, else VOLATILE.
    publisher_depth
        History depth a publisher keeps, where deeper than ``depth`` (:attr:`offered`).

    """

    depth: int
    reliable: bool = True
    transient_local: bool = False
    publisher_depth: int = 0

    @property
    def offered(self) -> QosSpec:
        """Return the QoS a publisher offers: ``depth``, or ``publisher_depth`` if deeper."""
        return replace(self, depth=max(self.depth, self.publisher_depth))


@dataclass(frozen=True)
class TopicSpec:
    """A topic of the contract: name, ROS message type and QoS."""

    name: str
    msgtype: str
    qos: QosSpec


CONTROL_QOS = QosSpec(depth=10, publisher_depth=1000)
"""
Reliable, volatile: every control-rate message matters in lockstep simulation.

Readers keep 10. Publishers keep 1000 (10 s at 100 Hz), so that DDS can send again what a
reliable reader missed: a recorder starved of CPU on a loaded machine lost 1-20 messages of
every topic in 3 of 14 lockstep trials with publishers 10 deep, none in 14 with 1000
(larc_recording's doc/recorder.md).
"""

LATCHED_QOS = QosSpec(depth=1, transient_local=True)
"""Reliable, transient local: published once, delivered to late subscribers."""

CLOCK = TopicSpec('/clock', 'rosgraph_msgs/msg/Clock', CONTROL_QOS)
ODOMETRY = TopicSpec('auv/odometry', 'nav_msgs/msg/Odometry', CONTROL_QOS)
WRENCH_COMMAND = TopicSpec('auv/wrench_command', 'geometry_msgs/msg/WrenchStamped', CONTROL_QOS)
DISTURBANCE = TopicSpec('auv/disturbance', 'geometry_msgs/msg/WrenchStamped', CONTROL_QOS)
TF = TopicSpec('/tf', 'tf2_msgs/msg/TFMessage', QosSpec(depth=100))
TF_STATIC = TopicSpec('/tf_static', 'tf2_msgs/msg/TFMessage', LATCHED_QOS)

# Guidance (larc_guidance) and the dynamic controller (larc_dynamics_ctrl).
REFERENCE = TopicSpec('auv/reference', 'trajectory_msgs/msg/MultiDOFJointTrajectory',
                      CONTROL_QOS)
PATH = TopicSpec('auv/path', 'nav_msgs/msg/Path', LATCHED_QOS)
VELOCITY_SETPOINT = TopicSpec('auv/velocity_setpoint', 'geometry_msgs/msg/TwistStamped',
                              CONTROL_QOS)
"""``base_link_fsd``: linear.x = u_d [m/s], angular.y = q_d, angular.z = r_d [rad/s]."""
ACCELERATION_SETPOINT = TopicSpec('auv/acceleration_setpoint', 'geometry_msgs/msg/AccelStamped',
                                  CONTROL_QOS)
"""Time derivative of the velocity setpoint, same stamp: linear.x = du_d/dt [m/s^2],
angular.y = dq_d/dt, angular.z = dr_d/dt [rad/s^2]."""
FEEDFORWARD = TopicSpec('auv/guidance/feedforward', 'geometry_msgs/msg/Vector3Stamped',
                        CONTROL_QOS)
"""ILC feedforward eta_ILC applied by guidance, in ``path_sf`` [m]."""
PATH_ERROR = TopicSpec('auv/guidance/path_error', 'geometry_msgs/msg/Vector3Stamped',
                       CONTROL_QOS)
"""Serret-Frenet position error (x'_e, y'_e, z'_e) in ``path_sf`` [m]."""
ATTITUDE_ERROR = TopicSpec('auv/guidance/attitude_error', 'geometry_msgs/msg/Vector3Stamped',
                           CONTROL_QOS)
"""Attitude error against the path angles: y = theta_e, z = psi_e [rad], x = 0."""
PARAMETER_ESTIMATES = TopicSpec('auv/controller/parameter_estimates',
                                'std_msgs/msg/Float64MultiArray', CONTROL_QOS)
"""ARC/RC estimates: Theta_hat, then h_hat; layout.dim[0].label lists their names."""
DIAGNOSTICS = TopicSpec('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', CONTROL_QOS)
RECORDER_PROGRESS = TopicSpec('auv/recorder/progress', 'std_msgs/msg/Header', CONTROL_QOS)
"""The stamp of the newest odometry the recorder has written (not recorded itself): a
lockstep simulator does not run further ahead of it than ``max_recorder_lag``."""

TRIAL_TOPICS = (
    CLOCK, ODOMETRY, DISTURBANCE, WRENCH_COMMAND, REFERENCE, PATH, VELOCITY_SETPOINT,
    ACCELERATION_SETPOINT, FEEDFORWARD, PATH_ERROR, ATTITUDE_ERROR, PARAMETER_ESTIMATES,
    DIAGNOSTICS, TF, TF_STATIC,
)
"""What a trial records, in the ROS graph (``larc_recorder``) and in the embedded runner."""


def absolute_name(spec: TopicSpec, namespace: str = '') -> str:
    """Return the fully qualified name of ``spec`` in ``namespace`` (relative names only)."""
    if spec.name.startswith('/'):
        return spec.name
    prefix = '/' + namespace.strip('/') if namespace.strip('/') else ''
    return f'{prefix}/{spec.name}'
