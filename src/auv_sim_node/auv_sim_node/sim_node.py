"""ROS 2 node of the plant simulator: parameters, QoS, timer and messages around the cores.

The node owns time. Every ``dt / real_time_factor`` seconds of steady (wall) time it steps
the plant by ``dt`` with the command it holds and publishes ``/clock``, ``auv/odometry``
(``odom_ned`` / ``base_link_fsd``), ``auv/disturbance`` and the TF of the vehicle. Its own
timer runs on the steady clock, so it keeps going whether or not ``use_sim_time`` is set
for it.
"""

from __future__ import annotations

from auv_sim_node.command_hold import CommandHold
from auv_sim_node.config import build_noise, build_plant, NODE_NAME, SCHEMA, SimConfig
from auv_sim_node.plant import PlantError
from geometry_msgs.msg import WrenchStamped
from larc_common import conversions as cv
from larc_common import topics
from larc_common.params import ParameterError
from larc_common.rclpy_adapters import (
    declare_parameters,
    qos_profile,
    run_node,
    WARN_PERIOD_S,
)
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from tf2_ros import StaticTransformBroadcaster, TransformBroadcaster


class AuvSimNode(Node):
    """The 5-DOF plant as a ROS 2 node (see the module docstring for its interface)."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        self._config = SimConfig.from_values(declare_parameters(self, SCHEMA))
        self._plant = build_plant(self._config)
        self._noise = build_noise(self._config)
        self._hold = CommandHold()
        self._types = cv.message_types_from_rclpy()

        self._clock_pub = self.create_publisher(
            ClockMsg, topics.CLOCK.name, qos_profile(topics.CLOCK.qos))
        self._odom_pub = self.create_publisher(
            Odometry, topics.ODOMETRY.name, qos_profile(topics.ODOMETRY.qos))
        self._disturbance_pub = self.create_publisher(
            WrenchStamped, topics.DISTURBANCE.name, qos_profile(topics.DISTURBANCE.qos))
        self.create_subscription(WrenchStamped, topics.WRENCH_COMMAND.name, self._on_command,
                                 qos_profile(topics.WRENCH_COMMAND.qos))
        self._tf: TransformBroadcaster | None = None
        if self._config.publish_tf:
            self._tf = TransformBroadcaster(self)
            # One call with both: the Python static broadcaster latches only its last message.
            self._static_tf = StaticTransformBroadcaster(self)
            self._static_tf.sendTransform(cv.static_frame_transforms(self._types))

        self._started = not self._config.holds_start
        if not self._started:
            self.get_logger().info(self._config.describe_start_gate())
        period = self._config.dt / self._config.real_time_factor
        self._timer = self.create_timer(period, self._on_tick,
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._publish()
        disturbance = self._config.disturbance
        onset = f'from t = {disturbance.onset:.1f} s' if disturbance.enabled else 'off'
        self.get_logger().info(
            f'simulating at dt = {self._config.dt} s, real-time factor '
            f'{self._config.real_time_factor}, disturbance {onset}')

    def _on_command(self, msg: WrenchStamped) -> None:
        try:
            command = cv.command_from_msg(msg)
        except cv.FrameError as exc:
            self.get_logger().warning(f'{exc}; holding the last valid command',
                                      throttle_duration_sec=WARN_PERIOD_S)
            return
        if not self._hold.offer(command):
            self.get_logger().warning(
                f'refused a non-finite wrench command {command} ({self._hold.refused} so '
                'far); holding the last valid command', throttle_duration_sec=WARN_PERIOD_S)

    def _graph_ready(self) -> bool:
        ready = self._config.start_gate_open(self._odom_pub.get_subscription_count(),
                                             self.count_publishers(topics.REFERENCE.name),
                                             self.count_subscribers(topics.REFERENCE.name))
        if ready:
            self.get_logger().info('the stack is up: starting the trial at t = 0')
        return ready

    def _on_tick(self) -> None:
        if not self._started:
            # Hold the clock at 0 (republishing the initial state for late joiners) until
            # the stack is up, so the trial and its bag start at trial time 0.
            self._started = self._graph_ready()
            self._publish()
            return
        command = self._hold.command
        self._plant.step(command.tau1, command.tau2, command.tau3)
        self._publish()

    def _publish(self) -> None:
        types, plant = self._types, self._plant
        truth = plant.state()
        measured = truth if self._noise is None else self._noise.apply(truth)
        self._clock_pub.publish(cv.clock_msg(types, truth.t))
        if self._noise is None:
            odometry = cv.odometry_msg(types, measured)
        else:
            odometry = cv.odometry_msg(types, measured,
                                       pose_variance=self._noise.levels.pose_variance(),
                                       twist_variance=self._noise.levels.twist_variance())
        self._odom_pub.publish(odometry)
        self._disturbance_pub.publish(
            cv.disturbance_msg(types, truth.t, plant.disturbance_at(truth.t)))
        if self._tf is not None:
            self._tf.sendTransform(cv.body_transform(types, measured))


def main(args: list[str] | None = None) -> None:
    """Run the simulator node until shutdown.

    Exits with status 1, after a one-line message, on a bad parameter or when the vehicle
    leaves the model's domain.
    """
    run_node(NODE_NAME, AuvSimNode, args=args, errors=(ParameterError, PlantError))


if __name__ == '__main__':
    main()
