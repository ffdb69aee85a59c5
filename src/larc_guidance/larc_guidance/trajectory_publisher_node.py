"""
ROS 2 node that publishes the desired trajectory: thin adapter over larc_guidance's cores.

It publishes ``auv/reference`` at ``rate`` with the trial time in ``time_from_start``, and
the whole route once as ``auv/path`` (TRANSIENT_LOCAL). On sim time it answers every
``/clock`` value on the rate's grid at once, with the reference of the next grid point: the
reference is a function of time alone, so guidance holds it when that step's odometry comes
and the publisher is off the loop's serial chain (a fifth of a lockstep step). On the ROS
clock (a vehicle) a timer publishes the reference of its time. Without ``trial_start`` the trial
starts once ``start_after_subscribers`` subscriptions match and, with ``odometry_timeout``,
the driver's first odometry is in. Past the route's end it stops publishing and, with
``exit_when_complete``, exits. Details: doc/guidance.md, section 3.
"""

from __future__ import annotations

from larc_common import conversions as cv
from larc_common import topics
from larc_common.rclpy_adapters import declare_parameters, qos_profile, run_node
from larc_guidance.config import build_trajectory, PUBLISHER_NODE, PUBLISHER_SCHEMA
from larc_guidance.messages import path_msg, ReferenceWriter
from larc_guidance.trial_clock import OdometryWait, TrialClock
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from trajectory_msgs.msg import MultiDOFJointTrajectory


class TrajectoryPublisherNode(Node):
    """Publishes ``auv/reference`` and ``auv/path`` for the configured route."""

    def __init__(self) -> None:
        super().__init__(PUBLISHER_NODE)
        declared = declare_parameters(self, PUBLISHER_SCHEMA)
        values = declared.values
        self._trajectory = build_trajectory(values)
        self._types = cv.message_types_from_rclpy()
        start = values['trial_start']
        assert isinstance(start, float)
        self._trial_clock = TrialClock(self._trajectory.duration,
                                       start if start >= 0.0 else None)
        # Serialised (larc_guidance.messages.ReferenceWriter): a message object would cost
        # more than the sampling.
        self._reference = ReferenceWriter()
        self._reference_pub = self.create_publisher(
            MultiDOFJointTrajectory, topics.REFERENCE.name,
            qos_profile(topics.REFERENCE.qos.offered))
        path_pub = self.create_publisher(Path, topics.PATH.name,
                                         qos_profile(topics.PATH.qos.offered))
        resolution = values['path_resolution']
        assert isinstance(resolution, float)
        path_pub.publish(path_msg(self._types, self._now(), self._trajectory, resolution))
        self._path_pub = path_pub  # keep the latched publisher alive
        self._exit_when_complete = bool(values['exit_when_complete'])
        self.exit_after_readers = bool(values['exit_after_readers'])
        wait = values['start_after_subscribers']
        assert isinstance(wait, int)
        self._start_after_subscribers = wait
        self.complete = False
        timeout = values['odometry_timeout']
        assert isinstance(timeout, float)
        self._odometry_wait = None
        if timeout > 0.0 and self._trial_clock.start is None:
            self._odometry_wait = OdometryWait(timeout)
            self._odometry_sub = self.create_subscription(
                Odometry, topics.ODOMETRY.name, self._on_odometry,
                qos_profile(topics.ODOMETRY.qos))
        rate = values['rate']
        assert isinstance(rate, float)
        self._period_ns = round(1e9 / rate)
        # A step ahead only where the next clock value is known to the nanosecond: a period
        # of whole nanoseconds (the simulator's stamps are k dt, rounded to the nanosecond).
        self._ahead = abs(1e9 / rate - self._period_ns) < 1e-6
        self._ahead_ns: int | None = None  # the clock value whose reference went out ahead
        self._next_ns: int | None = None  # the next clock value due on the rate grid
        if self.get_parameter('use_sim_time').value:
            self._timer = None
            self._clock_sub = self.create_subscription(
                ClockMsg, topics.CLOCK.name, self._on_clock, qos_profile(topics.CLOCK.qos))
        else:
            self._timer = self.create_timer(1.0 / rate, self._on_tick)
        clock = '/clock' if self._timer is None else 'the ROS clock'
        self.get_logger().info(
            f'route {self._trajectory.trajectory_id}: {self._trajectory.duration:.1f} s at '
            f'{rate:.1f} Hz, on {clock}')
        declared.log_defaults(self)

    def _on_clock(self, msg: ClockMsg) -> None:
        ns = cv.nanoseconds(msg.clock)
        if self._next_ns is not None and ns < self._next_ns:
            return  # between grid points, or a repeated clock value
        self._next_ns = ns + self._period_ns
        self._publish_at(ns * 1e-9, now_published=ns != self._ahead_ns)
        if self._ahead and not self._trial_clock.complete:
            # The next grid point's reference, stamped and sampled as its tick would.
            now = self._next_ns * 1e-9
            t = self._trial_clock.ahead(now)
            if t is not None:
                self._reference_pub.publish(
                    self._reference.encode(now, self._trajectory.sample(t)))
                self._ahead_ns = self._next_ns

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_odometry(self, msg: Odometry) -> None:
        assert self._odometry_wait is not None
        self._odometry_wait.arrived = True
        # Counting it once is all this node needs: stop receiving 100 Hz of odometry.
        self.destroy_subscription(self._odometry_sub)

    def _on_tick(self) -> None:
        self._publish_at(self._now())

    def _publish_at(self, now: float, *, now_published: bool = True) -> None:
        """Tick the trial clock at ``now``; publish its reference unless told not to."""
        if self.complete or self._trial_clock.complete:
            return
        ready = self._reference_pub.get_subscription_count() >= self._start_after_subscribers
        if self._odometry_wait is not None and self._trial_clock.start is None:
            ready = self._odometry_wait.ready(now) and ready
        if not ready and self._trial_clock.start is None:
            self.get_logger().info(
                f'waiting for {self._start_after_subscribers} subscribers of auv/reference '
                'before starting the trial', throttle_duration_sec=5.0)
        t = self._trial_clock.tick(now, ready)
        if t is not None and now_published:
            self._reference_pub.publish(
                self._reference.encode(now, self._trajectory.sample(t)))
        elif self._trial_clock.complete:
            self.get_logger().info('route complete')
            if self._timer is not None:
                self._timer.cancel()
            self.complete = self._exit_when_complete


def main(args: list[str] | None = None) -> None:
    """Run the trajectory publisher until shutdown (or the route's end, if asked to exit)."""
    run_node(PUBLISHER_NODE, TrajectoryPublisherNode, args=args,
             until=lambda node: bool(node.complete),
             await_readers=lambda node: bool(node.exit_after_readers))


if __name__ == '__main__':
    main()
