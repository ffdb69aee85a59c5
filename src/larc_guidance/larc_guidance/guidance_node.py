"""
ROS 2 node of FFC-LOS guidance: thin adapter over larc_guidance's cores.

On every ``auv/odometry`` message it pairs the odometry with the newest ``auv/reference``
(advanced to the odometry stamp, :func:`larc_guidance.trajectory.extrapolate`), runs
:class:`~larc_guidance.ffc_los.FfcLosGuidance` and publishes the acceleration and velocity
setpoints and the ``auv/guidance/*`` signals, all with the odometry's stamp. Without a
reference within ``max_reference_age`` it publishes nothing (the controller then commands
zero wrench) and serves that odometry once a reference pairs with it, which keeps lockstep
going when the trajectory publisher falls behind. An odometry not newer than the newest
seen (duplicated, or late behind newer ones) is ignored (:mod:`larc_guidance.odometry_order`).
Details: doc/guidance.md, section 3.
"""

from __future__ import annotations

from typing import Any

from geometry_msgs.msg import AccelStamped, TwistStamped, Vector3Stamped
from larc_common import cdr, topics, wire
from larc_common.rclpy_adapters import (
    convert_or_warn,
    declare_parameters,
    qos_profile,
    run_node,
    WARN_PERIOD_S,
)
from larc_common.stamps import NS_PER_S
from larc_common.state import VehicleState
from larc_guidance.config import build_gains, build_trajectory, GUIDANCE_NODE, GUIDANCE_SCHEMA
from larc_guidance.ffc_los import FfcLosGuidance
from larc_guidance.messages import sample_from_reference_cdr
from larc_guidance.odometry_order import OdometryOrder
from larc_guidance.profile import load_profile
from larc_guidance.trajectory import KeptReferences, reference_for
from nav_msgs.msg import Odometry
from rclpy.node import Node
from trajectory_msgs.msg import MultiDOFJointTrajectory


class GuidanceNode(Node):
    """FFC-LOS guidance between ``auv/odometry`` + ``auv/reference`` and the setpoints."""

    def __init__(self) -> None:
        super().__init__(GUIDANCE_NODE)
        declared = declare_parameters(self, GUIDANCE_SCHEMA)
        values = declared.values
        trajectory = build_trajectory(values)
        profile_path = values['profile']
        assert isinstance(profile_path, str)
        profile = load_profile(profile_path) if profile_path else None
        self._guidance = FfcLosGuidance(build_gains(values), trajectory.trajectory_id,
                                        profile, profile_source=profile_path)
        max_age = values['max_reference_age']
        assert isinstance(max_age, float)
        self._max_age = max_age
        self._references = KeptReferences()
        # The newest odometry with no reference yet: (stamp [ns], state).
        self._unserved: tuple[int, VehicleState] | None = None
        self._setpoint = cdr.StampedVectorsEncoder(topics.FRAME_BASE_LINK_FSD, 6)
        self._path_vector = cdr.StampedVectorsEncoder(topics.FRAME_PATH, 3)
        self._order = OdometryOrder()

        def pub(spec: topics.TopicSpec, msg_type: type) -> Any:
            return self.create_publisher(msg_type, spec.name, qos_profile(spec.qos.offered))

        self._velocity_pub = pub(topics.VELOCITY_SETPOINT, TwistStamped)
        self._acceleration_pub = pub(topics.ACCELERATION_SETPOINT, AccelStamped)
        self._feedforward_pub = pub(topics.FEEDFORWARD, Vector3Stamped)
        self._path_error_pub = pub(topics.PATH_ERROR, Vector3Stamped)
        self._attitude_error_pub = pub(topics.ATTITUDE_ERROR, Vector3Stamped)
        # Serialised messages in and out (larc_common.wire): rclpy's message objects would
        # cost more than guidance itself.
        self.create_subscription(MultiDOFJointTrajectory, topics.REFERENCE.name,
                                 self._on_reference, qos_profile(topics.REFERENCE.qos),
                                 raw=True)
        self.create_subscription(Odometry, topics.ODOMETRY.name, self._on_odometry,
                                 qos_profile(topics.ODOMETRY.qos), raw=True)
        feedforward = 'feedforward ' + profile_path if profile else 'no feedforward'
        self.get_logger().info(f'route {trajectory.trajectory_id}, {feedforward}')
        declared.log_defaults(self)

    def _on_reference(self, data: bytes) -> None:
        reference = convert_or_warn(self, 'reference', sample_from_reference_cdr, data,
                                    (ValueError,))
        if reference is not None:
            self._references.add(*reference)
            unserved, self._unserved = self._unserved, None
            if unserved is not None:
                self._serve(*unserved)

    def _on_odometry(self, data: bytes) -> None:
        odometry = convert_or_warn(self, 'odometry', wire.state_from_odometry, data,
                                   (ValueError,))
        if odometry is None:
            return
        if self._order.take(odometry[0]):
            self._serve(*odometry)
            return
        self.get_logger().info(
            f'ignored {self._order.ignored} odometry messages not newer than the newest '
            '(duplicated, or late behind newer ones)', throttle_duration_sec=WARN_PERIOD_S)

    def _serve(self, stamp_ns: int, state: VehicleState) -> None:
        if not self._references:
            self._unserved = (stamp_ns, state)
            return
        stamp, sample = self._references.for_stamp(stamp_ns)
        reference = reference_for(state.t, stamp, sample, self._max_age)
        if reference is None:
            self._unserved = (stamp_ns, state)
            if self._max_age == 0.0:
                return  # lockstep: the reference of this very stamp is on its way
            self.get_logger().warning(
                f'newest reference is {state.t - stamp:.3f} s away from the odometry stamp '
                f'(limit {self._max_age} s); holding the setpoints back',
                throttle_duration_sec=WARN_PERIOD_S)
            return
        out = self._guidance.step(state, reference)
        # Every output carries the odometry's own stamp, to the nanosecond (float seconds at
        # a wall-clock epoch would move it): the controller matches its setpoints by it.
        sec, nanosec = divmod(stamp_ns, NS_PER_S)
        setpoint, path_vector = self._setpoint.encode_stamp, self._path_vector.encode_stamp
        # The acceleration first: the controller steps once both setpoints are in.
        self._acceleration_pub.publish(
            setpoint(sec, nanosec, out.du_d, 0.0, 0.0, 0.0, out.dq_d, out.dr_d))
        self._velocity_pub.publish(
            setpoint(sec, nanosec, out.u_d, 0.0, 0.0, 0.0, out.q_d, out.r_d))
        self._feedforward_pub.publish(path_vector(sec, nanosec, *out.feedforward))
        self._path_error_pub.publish(path_vector(sec, nanosec, *out.path_error))
        self._attitude_error_pub.publish(path_vector(sec, nanosec, 0.0, out.theta_e,
                                                     out.psi_e))


def main(args: list[str] | None = None) -> None:
    """Run guidance until shutdown; exit 1 on a bad parameter or profile."""
    run_node(GUIDANCE_NODE, GuidanceNode, args=args)


if __name__ == '__main__':
    main()
