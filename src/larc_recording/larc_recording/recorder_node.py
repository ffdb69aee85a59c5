"""
ROS 2 node ``larc_recorder``: records the trial topics into a rosbag2, as ``ros2 bag record``.

The ROS 2 Jazzy wheels have no rosbag2, so this node records :data:`TRIAL_TOPICS` with the
embedded runner's writer (:mod:`larc_recording.recording`): same topics, types, offered QoS and
bag layout. Messages are taken serialized (``raw=True``: no deserialization) with the
contract's QoS and stamped with their receive time on the node's clock, which is the
simulation time under ``use_sim_time:=true`` (as ``ros2 bag record --use-sim-time``; 0 until
the first ``/clock``). Topics whose message package is missing (the TF topics without
``tf2_msgs``) are skipped, with a warning at start.

SIGINT and SIGTERM stop it cleanly. rclpy 7.1 (Jazzy) would install handlers for both that
shut the context down at once; the recorder installs its own instead, which only ask the
loop to stop, so a signal never lands inside a write and the messages still in flight are
taken (``DRAIN_IDLE_S``) before the bag is closed and moved into place; the process then
exits 0 after a summary line. On an error the bag is discarded: a bag path holds a complete
bag or nothing.
"""

from __future__ import annotations

from dataclasses import replace
from functools import partial
import importlib
import signal
import struct
import sys
import time
from typing import Any

from builtin_interfaces.msg import Time
from larc_common import topics
from larc_common.errors import UserError
from larc_common.rclpy_adapters import declare_parameters, qos_profile, WARN_PERIOD_S
from larc_common.topics import absolute_name, TopicSpec, TRIAL_TOPICS
from larc_recording.recording import (
    ConnectionWatch,
    Drain,
    message_class_path,
    NODE_NAME,
    plan_recording,
    RecorderConfig,
    Recording,
    SCHEMA,
)
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks, UnsupportedEventTypeError
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Header

PROGRESS_PERIOD_S = 0.05
"""Steady period of the progress reports on ``auv/recorder/progress`` [s], sent changed or not."""
RECORD_DEPTH = 1000
"""History depth of the recording subscriptions: 10 s at 100 Hz of slack when the recorder
falls behind a fast lockstep trial, where a depth of 10 would drop messages silently."""
SETTLE_S = 0.5
"""The start gates count the subscriptions of the ``subscribe_last`` topics (the simulator's
of the odometry, the trajectory publisher's of the reference on a vehicle). The recorder
subscribes to them only once each ``connect_first`` topic has a publisher matched to its
subscription, and this long after [s, steady clock] for the writers' side of the same
matches, so a gate that sees the recorder finds it connected to everything and the bag
holds trial time 0 of every topic. A fixed delay instead is not enough: under load
discovery takes seconds."""
GATE_POLL_S = 0.05
"""Period of that check [s, steady clock]."""
DRAIN_IDLE_S = 0.3
"""On a stop, keep taking the messages DDS received before it until none was written for
this long [s], so the bag ends where the trial did rather than where the recorder had got to.
Messages received after the stop are left out, so a publisher that goes on (a vehicle's
driver) does not hold the drain open."""
DRAIN_LIMIT_S = 30.0
"""The longest such drain [s]."""
CONNECTION_CHECK_PERIOD_S = 0.5
"""Period of the check for matched publishers, on the steady clock [s] (sim time may stand)."""


class RecorderNode(Node):
    """Subscribe to every recordable trial topic and write what arrives into the bag."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        declared = declare_parameters(self, SCHEMA)
        config = RecorderConfig.from_values(declared.values)
        classes: dict[str, Any] = {}
        plan = plan_recording(TRIAL_TOPICS, partial(_import_message, classes))
        self.recording = Recording(config.output, plan.recorded, storage=config.storage,
                                   namespace=config.namespace, compression=config.compression,
                                   custom_data=config.custom_data)
        self._classes = classes
        self._namespace = config.namespace
        self._lost_unreported = False  # the RMW has no message-lost event
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        try:
            self._recorded: dict[str, Any] = {}
            for spec in plan.recorded:
                if spec.name not in config.subscribe_last:
                    self._subscribe(spec)
            self._watch = ConnectionWatch(tuple(absolute_name(spec, config.namespace)
                                                for spec in plan.recorded))
            self._gated = [spec for spec in plan.recorded if spec.name in config.subscribe_last]
            self._connect_first = [absolute_name(spec, config.namespace)
                                   for spec in plan.recorded
                                   if spec.name in config.connect_first]
            self._connected_at: float | None = None
            self._gate_timer = self.create_timer(GATE_POLL_S, self._on_gate_topics,
                                                 clock=steady)
            self._connection_timer = self.create_timer(
                CONNECTION_CHECK_PERIOD_S, self._on_connection_check, clock=steady)
            # How far the recording got, for a lockstep simulator not to outrun it.
            self._progress_pub = self.create_publisher(
                Header, absolute_name(topics.RECORDER_PROGRESS, config.namespace),
                qos_profile(topics.RECORDER_PROGRESS.qos.offered))
            self._odometry_ns: int | None = None
            self._progress_timer = self.create_timer(PROGRESS_PERIOD_S, self._on_progress,
                                                     clock=steady)
        except BaseException:
            self.recording.abort()
            raise
        logger = self.get_logger()
        logger.info(f'recording {len(plan.recorded)} topics into {self.recording.path} '
                    f'({config.storage}'
                    + ('' if config.compression == 'none' else ', zstd chunks') + ')')
        skipped = plan.skipped_report(config.namespace)
        if skipped is not None:
            logger.warning(skipped)
        declared.log_defaults(self)

    def _subscribe(self, spec: TopicSpec) -> None:
        name = absolute_name(spec, self._namespace)
        qos = replace(spec.qos, depth=max(spec.qos.depth, RECORD_DEPTH))
        msg_type, callback = self._classes[spec.msgtype], partial(self._on_message, spec)
        try:
            self._recorded[name] = self.create_subscription(
                msg_type, name, callback, qos_profile(qos), raw=True,
                event_callbacks=SubscriptionEventCallbacks(
                    message_lost=partial(self._on_message_lost, name)))
        except UnsupportedEventTypeError:
            if not self._lost_unreported:
                self.get_logger().warning(
                    'this RMW does not report lost messages: only the counts of the bag '
                    'can show a gap')
            self._lost_unreported = True
            self._recorded[name] = self.create_subscription(
                msg_type, name, callback, qos_profile(qos), raw=True)

    def _on_gate_topics(self) -> None:
        if self._connected_at is None:
            if any(self._recorded[name].get_publisher_count() < 1
                   for name in self._connect_first):
                return
            self._connected_at = time.monotonic()
        if time.monotonic() - self._connected_at < SETTLE_S:
            return
        self.destroy_timer(self._gate_timer)
        for spec in self._gated:
            self._subscribe(spec)

    def _on_message(self, spec: TopicSpec, data: bytes, info: Any) -> None:
        # One message per executor callback: rclpy's public API has no batched take, and
        # the Jazzy EventsExecutor fails on callbacks that take the MessageInfo, which the
        # stop needs (_received_before_stop). A lockstep stack can offer more than
        # the recorder takes on a loaded machine: the progress reports keep the simulator
        # within max_recorder_lag of it, well inside the 10 s that RECORD_DEPTH holds.
        if _received_before_stop(info):
            self.recording.write(spec, bytes(data), self.get_clock().now().nanoseconds)
            if spec is topics.ODOMETRY:
                self._odometry_ns = header_stamp_ns(data)

    def _on_message_lost(self, name: str, status: Any) -> None:
        """DDS gave up on messages of ``name`` before they reached the recorder: say so."""
        self.recording.lost[name] = int(status.total_count)
        self.get_logger().warning(
            f'DDS lost {status.total_count_change} messages of {name} before the recorder '
            f'took them ({status.total_count} so far): the bag has a gap there',
            throttle_duration_sec=WARN_PERIOD_S)

    def _on_progress(self) -> None:
        # Every period, changed or not: the one report that would release a simulator held
        # for the recorder can be lost while the simulator's side of the connection is
        # still matching (eProsima/Fast-DDS#2641), and nothing new comes while it is held.
        newest = self._odometry_ns
        if newest is not None:
            self._progress_pub.publish(Header(stamp=Time(sec=newest // 1_000_000_000,
                                                         nanosec=newest % 1_000_000_000)))

    def _on_connection_check(self) -> None:
        line = self._watch.update({name: subscription.get_publisher_count()
                                   for name, subscription in self._recorded.items()})
        if line is not None:
            self.get_logger().info(line)
            self.destroy_timer(self._connection_timer)


def header_stamp_ns(data: bytes | memoryview) -> int:
    """Return the header stamp [ns] of a CDR message that starts with a std_msgs/Header."""
    sec, nanosec = struct.unpack_from('<iI', data, 4)  # after the 4-byte encapsulation
    return int(sec) * 1_000_000_000 + int(nanosec)


_STOP_NS: list[int] = []
"""System time of each stop signal [ns]; the first one ends the recording."""


def _request_stop(signum: int, frame: Any) -> None:
    """Ask the recording loop to drain and close the bag (SIGINT, SIGTERM)."""
    _STOP_NS.append(time.time_ns())


def _received_before_stop(info: Any) -> bool:
    """Whether DDS received a message before the stop (rmw stamps it on the system clock)."""
    return not _STOP_NS or info['received_timestamp'] <= _STOP_NS[0]


def _import_message(classes: dict[str, Any], msgtype: str) -> bool:
    """Import the class of ``msgtype`` into ``classes``; return whether it exists here."""
    module, name = message_class_path(msgtype)
    try:
        classes[msgtype] = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError):
        return False
    return True


def main(args: list[str] | None = None) -> None:
    """Record until SIGINT or SIGTERM; exit 1 on a bad parameter or an existing output."""
    # Our own handlers instead of rclpy's: those shut the context down at once, and a
    # recorder must first take what is still in flight (see DRAIN_IDLE_S).
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _request_stop)
    node: RecorderNode | None = None
    executor: SingleThreadedExecutor | None = None
    failure: str | None = None
    summary = ''
    try:
        try:
            executor = SingleThreadedExecutor()
            node = RecorderNode()
        except UserError as exc:
            failure = str(exc)
        if executor is not None and node is not None:
            summary = _record(executor, node)
    except OSError as exc:  # a full disk, a vanished directory: the bag is discarded
        failure = f'recording failed, nothing written: {exc}'
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if failure is not None:
        print(f'{NODE_NAME}: {failure}', file=sys.stderr)
        sys.exit(1)
    print(f'{NODE_NAME}: {summary}')


def _record(executor: SingleThreadedExecutor, node: RecorderNode) -> str:
    """Spin ``node`` until a stop signal and the drain, close its bag; abort it on an error."""
    try:
        try:
            executor.add_node(node)
            while rclpy.ok() and not _STOP_NS:
                executor.spin_once(timeout_sec=0.1)
            # A timer callback also ends a spin_once: idle means no message for DRAIN_IDLE_S.
            recording = node.recording
            drain = Drain(recording.total, time.monotonic(), DRAIN_IDLE_S, DRAIN_LIMIT_S)
            while rclpy.ok() and not drain.done(recording.total, time.monotonic()):
                executor.spin_once(timeout_sec=DRAIN_IDLE_S)
            if drain.cut:
                recording.drain_cut_after = drain.limit_s
                node.get_logger().warning(
                    f'stopped taking messages {drain.limit_s:g} s after the stop with more '
                    'still arriving: the bag may end before the trial did')
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        return node.recording.close()
    except BaseException:
        node.recording.abort()
        raise


if __name__ == '__main__':
    main()
