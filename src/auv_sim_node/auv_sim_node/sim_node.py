"""
ROS 2 node of the plant simulator: parameters, QoS, timers and messages around the cores.

The node owns time: for each state it publishes ``/clock``, ``auv/odometry`` (``odom_ned`` /
``base_link_fsd``), ``auv/disturbance`` and the vehicle's TF, then steps the plant by ``dt``
with the command it holds: in lockstep (``lockstep: true``) once the command stamped with the
published state arrives, ending with an error when the stack stops answering; otherwise every
``dt / real_time_factor`` seconds of steady time, as a vehicle's loop runs. With
``publish_clock: false`` it stands in for a vehicle driver (no ``/clock``, stamps on the ROS
clock). TF needs ``tf2_msgs``, which the Jazzy wheels lack: the node then says once that TF
is off. How a trial runs it: larc_bringup's doc/graph.md.
"""

from __future__ import annotations

from pathlib import Path
import time

from auv_sim_node.command_hold import CommandHold
from auv_sim_node.config import (
    build_faults,
    build_noise,
    build_plant,
    NODE_NAME,
    SCHEMA,
    SimConfig,
)
from auv_sim_node.faults import Release
from auv_sim_node.loop_timing import LoopTiming
from auv_sim_node.stepping import Lockstep, RecorderPace, Settling, START_SETTLE_S
from geometry_msgs.msg import WrenchStamped
from larc_common import cdr, topics, wire
from larc_common import conversions as cv
from larc_common.rclpy_adapters import (
    declare_parameters,
    qos_profile,
    run_node,
    WARN_PERIOD_S,
)
from larc_common.stamps import ns_from_sec_nanosec, stamp_ns, stamp_sec_nanosec
from larc_common.state import VehicleState
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import Header

_GATE_POLL_S = 0.01  # steady period of the start gate and lockstep timeout checks [s]


class AuvSimNode(Node):
    """The 5-DOF plant as a ROS 2 node (see the module docstring for its interface)."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        declared = declare_parameters(self, SCHEMA)
        self._config = SimConfig.from_values(declared.values)
        self._plant = build_plant(self._config)
        self._noise = build_noise(self._config)
        self._hold = CommandHold()
        self._timing = LoopTiming()
        self._state_ns = 0  # stamp of the state last published
        self._state_on_time = True  # whether that state went out (odometry faults)
        self._faults = build_faults(self._config)
        self._types = cv.message_types_from_rclpy()
        config = self._config

        self._clock_pub = (self.create_publisher(ClockMsg, topics.CLOCK.name,
                                                 qos_profile(topics.CLOCK.qos.offered))
                           if config.publish_clock else None)
        self._odom_pub = self.create_publisher(
            Odometry, topics.ODOMETRY.name, qos_profile(topics.ODOMETRY.qos.offered))
        self._disturbance_pub = self.create_publisher(
            WrenchStamped, topics.DISTURBANCE.name,
            qos_profile(topics.DISTURBANCE.qos.offered))
        # Serialised messages in and out (larc_common.wire): rclpy's message objects would
        # cost more than the plant's step.
        self._command_sub = self.create_subscription(
            WrenchStamped, topics.WRENCH_COMMAND.name, self._on_command,
            qos_profile(topics.WRENCH_COMMAND.qos), raw=True)
        self._clock_encoder = cdr.ClockEncoder()
        self._odometry = (wire.OdometryWriter() if self._noise is None else wire.OdometryWriter(
            self._noise.levels.pose_variance(), self._noise.levels.twist_variance()))
        self._wrench = cdr.StampedVectorsEncoder(topics.FRAME_BASE_LINK_FSD, 6)
        self._tf_pub = None
        if config.publish_tf:
            missing = cv.missing_message_packages(self._types)
            if missing:
                names = ', '.join(missing)
                self.get_logger().warning(
                    f'TF is off: {names} is not installed (the ROS 2 Jazzy '
                    'wheels from the Python package registry lack it); auv/odometry carries '
                    'the same pose. Install ros-jazzy-tf2-msgs for TF')
            else:
                self._tf_pub = self.create_publisher(self._types.TFMessage, topics.TF.name,
                                                     qos_profile(topics.TF.qos.offered))
                # One message with both: a latched topic keeps only the last one.
                self._tf_static_pub = self.create_publisher(
                    self._types.TFMessage, topics.TF_STATIC.name,
                    qos_profile(topics.TF_STATIC.qos.offered))
                self._tf_static_pub.publish(self._types.TFMessage(
                    transforms=cv.static_frame_transforms(self._types)))

        self._gate = config.start_gate
        self._settling = Settling(START_SETTLE_S if self._gate.holds else 0.0)
        self._created = time.monotonic()
        self._started = False
        self._stamp_offset = 0.0  # ROS time of trial time 0 without /clock [s]
        self._lockstep = Lockstep(config.lockstep_timeout) if config.lockstep else None
        self._pace = None
        if self._lockstep is not None and config.max_recorder_lag > 0.0:
            self._pace = RecorderPace(config.max_recorder_lag, config.lockstep_timeout)
            self.create_subscription(Header, topics.RECORDER_PROGRESS.name,
                                     self._on_recorder_progress,
                                     qos_profile(topics.RECORDER_PROGRESS.qos))
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        # Steady timers: the node owns /clock and must not wait on it.
        self._gate_timer = self.create_timer(_GATE_POLL_S, self._on_gate_poll, clock=steady)
        self._step_timer = None
        self._free_step_timer = None
        if self._lockstep is not None and self._faults is not None:
            # A state that did not go out on time gets no command, so its step is taken with
            # the held one, dt / real_time_factor of wall time later: the stack has the time a
            # vehicle gives it, and a command arriving meanwhile (the controller watchdog's
            # zero wrench) is applied, as on a vehicle (doc/faults.md).
            self._free_step_timer = self.create_timer(config.dt / config.real_time_factor,
                                                      self._on_free_step, clock=steady,
                                                      autostart=False)
        if self._lockstep is None:
            self._step_timer = self.create_timer(config.dt / config.real_time_factor,
                                                 self._on_tick, clock=steady)
        if self._gate.holds:
            self.get_logger().info('holding t = 0 until ' + ', '.join(
                self._gate.missing(0, 0, 0)) + ' are matched')
        disturbance = config.disturbance
        onset = f'from t = {disturbance.onset:.1f} s' if disturbance.enabled else 'off'
        pace = ('lockstep with the controller' if config.lockstep
                else f'real-time factor {config.real_time_factor}')
        self.get_logger().info(
            f'simulating at dt = {config.dt} s, {pace}, disturbance {onset}'
            + ('' if config.publish_clock else ', as a vehicle driver on the ROS clock'))
        if self._faults is not None:
            self.get_logger().info(f'odometry faults on: {config.faults}')
        declared.log_defaults(self)

    def _on_command(self, data: bytes) -> None:
        try:
            stamp_ns, command = wire.command_from_wrench(data)
        except ValueError as exc:  # FrameError, CdrLayoutError
            self.get_logger().warning(f'{exc}; holding the last valid command',
                                      throttle_duration_sec=WARN_PERIOD_S)
            return
        if self._hold.offer(command):
            self._timing.command(stamp_ns, time.monotonic())
        else:
            self.get_logger().warning(
                f'refused a non-finite wrench command {command} ({self._hold.refused} so '
                'far); holding the last valid command', throttle_duration_sec=WARN_PERIOD_S)
        if self._lockstep is not None and self._lockstep.on_command(stamp_ns):
            if self._pace is None or self._pace.may_step(self._state_ns, time.monotonic()):
                self._step()

    def _on_recorder_progress(self, msg: Header) -> None:
        assert self._pace is not None
        if self._pace.recorded(cv.nanoseconds(msg.stamp)):
            self._step()

    def _on_gate_poll(self) -> None:
        if self._started:
            if self._lockstep is not None:
                self._lockstep.check(time.monotonic())
            if self._pace is not None:
                self._pace.check(time.monotonic())
            return
        missing = self._gate.missing(self._odom_pub.get_subscription_count(),
                                     0 if self._clock_pub is None
                                     else self._clock_pub.get_subscription_count(),
                                     self._command_sub.get_publisher_count())
        now = time.monotonic()
        if missing:
            self._settling.update(False, now)
            self._gate.check(missing, now - self._created, self._config.start_timeout)
            self.get_logger().info('waiting for ' + ', '.join(missing),
                                   throttle_duration_sec=WARN_PERIOD_S)
            return
        if not self._settling.update(True, now):
            return  # the other side of the same connections (stepping.START_SETTLE_S)
        self._started = True
        if self._gate.holds:
            self.get_logger().info('the stack is connected: starting the trial at t = 0')
        if self._clock_pub is None:
            self._stamp_offset = self.get_clock().now().nanoseconds * 1e-9
        self._answered(self._publish())

    def _on_tick(self) -> None:
        if self._started:
            self._step()

    def _on_free_step(self) -> None:
        assert self._free_step_timer is not None
        self._free_step_timer.cancel()
        self._step()

    def _step(self) -> None:
        self._timing.stepped(self._state_ns, self._state_on_time)
        command = self._hold.command
        self._plant.step(command.tau1, command.tau2, command.tau3)
        self._answered(self._publish())

    def _answered(self, on_time: bool) -> None:
        """In lockstep, step on by itself when no command will answer the state published."""
        if not on_time and self._free_step_timer is not None:
            self._free_step_timer.reset()

    def _publish(self) -> bool:
        """Publish the current state; return whether it went out on time (not faulted)."""
        types, plant = self._types, self._plant
        truth = plant.state()
        measured = truth if self._noise is None else self._noise.apply(truth)
        stamp = self._stamp_offset + truth.t
        if self._stamp_offset:
            measured = VehicleState(t=stamp, eta=measured.eta, nu=measured.nu)
        # Every message of the state carries its stamp: split it once.
        sec, nanosec = stamp_sec_nanosec(stamp)
        if self._clock_pub is not None:
            self._clock_pub.publish(self._clock_encoder.encode_stamp(sec, nanosec))
        odometry = self._odometry.encode(sec, nanosec, measured)
        release = (Release(((odometry, measured),), on_time=True) if self._faults is None
                   else self._faults.offer((odometry, measured)))
        self._state_ns = ns_from_sec_nanosec(sec, nanosec)
        self._state_on_time = release.on_time
        now = time.monotonic()
        if self._lockstep is not None and release.on_time:
            # Before the publication: the command may come back before publish() returns.
            self._lockstep.published(self._state_ns, now)
        for message, state in release.messages:
            # A delayed message keeps its own stamp, that of the state it carries.
            self._timing.published(stamp_ns(state.t), now)
            self._odom_pub.publish(message)
        du, dv, dw, dq, dr = plant.disturbance_at(truth.t)
        self._disturbance_pub.publish(
            self._wrench.encode_stamp(sec, nanosec, du, dv, dw, 0.0, dq, dr))
        if self._tf_pub is not None:
            for _, state in release.messages:
                self._tf_pub.publish(types.TFMessage(
                    transforms=[cv.body_transform(types, state)]))
        return release.on_time

    def destroy_node(self) -> None:
        """Report the faults injected and how the loop kept time, then destroy the node."""
        if self._faults is not None:
            self.get_logger().info(self._faults.counts.summary())
        summary = self._timing.summary()
        if summary.steps:
            self.get_logger().info(f'{summary.steps} steps: {summary.line()}')
        if self._config.timing_report:
            summary.write(Path(self._config.timing_report))
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    """
    Run the simulator node until shutdown.

    Exits with status 1, after a one-line message, on a bad parameter, when the vehicle
    leaves the model's domain, or when the stack stops answering in lockstep.
    """
    run_node(NODE_NAME, AuvSimNode, args=args)


if __name__ == '__main__':
    main()
