"""
ROS 2 node of the dynamic controller: thin adapter over larc_dynamics_ctrl's cores.

It steps the controller once per ``auv/odometry`` message, with the velocity and
acceleration setpoints guidance computed from that odometry (same stamp; the rule for every
arrival order is :class:`~larc_dynamics_ctrl.lockstep.StepGate`), and publishes
``auv/wrench_command`` with that odometry's stamp copied exactly, the parameter estimates
(every ``estimates_period``; ARC and RC) and ``/diagnostics`` (on every change of the status
and every ``diagnostics_period``). A watchdog timer on the node's clock commands a zero wrench
when no step happened for ``stale_timeout``, so stamps and node clock must share a time base
(``use_sim_time`` with the simulator). Why not a timer: doc/controller.md, section 5.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelStamped, TwistStamped, WrenchStamped
from larc_common import cdr, topics, wire
from larc_common.conversions import message_types_from_rclpy
from larc_common.rclpy_adapters import (
    convert_or_warn,
    declare_parameters,
    qos_profile,
    run_node,
    WARN_PERIOD_S,
)
from larc_common.stamps import NS_PER_S, stamp_sec_nanosec
from larc_dynamics_ctrl.config import controller_from_config, ControllerConfig, NODE_NAME, SCHEMA
from larc_dynamics_ctrl.controller import ControlOutput, Decimator, DiagnosticThrottle
from larc_dynamics_ctrl.lockstep import StepGate
from larc_dynamics_ctrl.messages import diagnostics_msg, estimates_msg
from nav_msgs.msg import Odometry
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray


class ControllerNode(Node):
    """ARC, RC or PID between odometry + setpoints and the wrench command."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        declared = declare_parameters(self, SCHEMA)
        config = ControllerConfig.from_values(declared.values)
        self._controller = controller_from_config(config)
        self._types = message_types_from_rclpy()
        self._wrench = cdr.StampedVectorsEncoder(topics.FRAME_BASE_LINK_FSD, 6)
        self._diagnostics_gate = DiagnosticThrottle(config.diagnostics_period)
        self._estimates_gate = Decimator(config.estimates_period)
        self._active = False
        self._resets = 0
        self._gate = StepGate()
        self._late_steps = 0
        self._steps = 0
        self._watchdog_steps = 0
        self._held: int | None = None  # the stamp of the controller's odometry [ns]

        def pub(spec: topics.TopicSpec, msg_type: type) -> Any:
            return self.create_publisher(msg_type, spec.name, qos_profile(spec.qos.offered))

        self._wrench_pub = pub(topics.WRENCH_COMMAND, WrenchStamped)
        self._estimates_pub = (pub(topics.PARAMETER_ESTIMATES, Float64MultiArray)
                               if self._controller.estimate_names else None)
        self._diagnostics_pub = pub(topics.DIAGNOSTICS, DiagnosticArray)
        # Subscriptions in the order the executor serves ready messages: odometry, then the
        # acceleration guidance publishes first, then the velocity setpoint. The gate does
        # not rely on it; it only saves a wait. Serialised messages in and out
        # (larc_common.wire): rclpy's message objects would cost more than the law.
        self.create_subscription(Odometry, topics.ODOMETRY.name, self._on_odometry,
                                 qos_profile(topics.ODOMETRY.qos), raw=True)
        self.create_subscription(AccelStamped, topics.ACCELERATION_SETPOINT.name,
                                 self._on_acceleration_setpoint,
                                 qos_profile(topics.ACCELERATION_SETPOINT.qos), raw=True)
        self.create_subscription(TwistStamped, topics.VELOCITY_SETPOINT.name,
                                 self._on_velocity_setpoint,
                                 qos_profile(topics.VELOCITY_SETPOINT.qos), raw=True)
        self._watchdog = self.create_timer(0.5 * config.stale_timeout, self._on_watchdog)
        self.get_logger().info(
            f'{config.controller_type.upper()} velocity control, zero wrench after '
            f'{config.stale_timeout} s without odometry or setpoint')
        self.get_logger().info(config.latency_summary())
        declared.log_defaults(self)

    def _on_odometry(self, data: bytes) -> None:
        odometry = convert_or_warn(self, 'odometry', wire.state_from_odometry, data,
                                   (ValueError,))
        if odometry is None:
            return
        ns, state = odometry
        before, after = self._gate.on_odometry(ns)
        if before:  # the previous odometry's step, owed without its acceleration
            self._step()
        controller = self._controller
        controller.set_odometry(state)
        if controller.resets != self._resets:
            self._resets = controller.resets
            after = self._gate.restart_at(ns)
            self.get_logger().info('odometry time went back: controller reset')
        if self._gate.odometry_ns == ns:  # not an out-of-order message the gate dropped
            self._held = ns
        if after:
            self._step()

    def _on_velocity_setpoint(self, data: bytes) -> None:
        self._on_setpoint(data, 'velocity setpoint', self._controller.set_velocity_setpoint,
                          self._gate.on_velocity)

    def _on_acceleration_setpoint(self, data: bytes) -> None:
        self._on_setpoint(data, 'acceleration setpoint',
                          self._controller.set_acceleration_setpoint, self._gate.on_acceleration)

    def _on_setpoint(self, data: bytes, what: str, store: Callable[..., None],
                     arrived: Callable[[int], bool]) -> None:
        """Hand a setpoint to the controller, then step if the gate says so."""
        setpoint = convert_or_warn(self, what, wire.setpoint_from_twist, data, (ValueError,))
        if setpoint is None:
            return
        ns, values = setpoint
        store(*values)
        if arrived(ns):
            self._step()

    def _step(self) -> None:
        """Step at the odometry the controller holds; publish with its stamp, copied."""
        if self._held is None:
            return
        if self._gate.late_steps != self._late_steps:
            self._late_steps = self._gate.late_steps
            self.get_logger().warning(
                f'velocity setpoint arrived after newer odometry ({self._late_steps} steps so '
                'far): guidance lags the odometry; run it closer to the vehicle',
                throttle_duration_sec=WARN_PERIOD_S)
        ns = self._held
        self._steps += 1
        self._publish(self._controller.step(ns * 1e-9), ns)

    def destroy_node(self) -> None:
        """Report what the step rule ignored or took late, then destroy the node."""
        gate = self._gate
        self.get_logger().info(
            f'steps: {self._steps}, of which {gate.late_steps} late; '
            f'{gate.ignored_odometry} odometry ignored (duplicated, or late behind newer ones); '
            f'{self._watchdog_steps} watchdog steps')
        super().destroy_node()

    def _on_watchdog(self) -> None:
        output = self._controller.watchdog(self.get_clock().now().nanoseconds * 1e-9)
        if output is not None:
            self._watchdog_steps += 1
            self._publish(output, None)

    def _publish(self, output: ControlOutput, stamp_ns: int | None) -> None:
        """Publish the command stamped ``stamp_ns`` (the odometry's) or, if None, ``output.t``."""
        types, t, command = self._types, output.t, output.command
        sec, nanosec = (stamp_sec_nanosec(t) if stamp_ns is None
                        else divmod(stamp_ns, NS_PER_S))
        self._wrench_pub.publish(self._wrench.encode_stamp(
            sec, nanosec, command.tau1, 0.0, 0.0, 0.0, command.tau2, command.tau3))
        controller = self._controller
        if self._estimates_pub is not None and self._estimates_gate.due(t):
            self._estimates_pub.publish(estimates_msg(types, controller.estimate_names,
                                                      controller.estimates()))
        if self._diagnostics_gate.due(t, output.level, output.message):
            self._diagnostics_pub.publish(diagnostics_msg(types, t, controller, output))
        if output.active != self._active:
            self._active = output.active
            if output.active:
                self.get_logger().info('inputs valid: controlling')
            else:
                self.get_logger().warning(output.message, throttle_duration_sec=WARN_PERIOD_S)


def main(args: list[str] | None = None) -> None:
    """Run the controller until shutdown; exit 1 on a bad parameter."""
    run_node(NODE_NAME, ControllerNode, args=args)


if __name__ == '__main__':
    main()
