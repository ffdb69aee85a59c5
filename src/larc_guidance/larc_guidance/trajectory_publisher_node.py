"""ROS 2 node that publishes the desired trajectory: thin adapter over larc_guidance's cores.

On ROS time (sim time in simulation) it publishes ``auv/reference`` at the control rate,
with the trial time in ``time_from_start``, and the whole route once as ``auv/path``
(TRANSIENT_LOCAL, for RViz and Foxglove). Without a ``trial_start`` the trial starts at the
first tick at which ``auv/reference`` has ``start_after_subscribers`` subscribers (a vehicle
run: guidance and the recorder). When the trial time passes the route's duration it
logs that the route is complete and stops publishing; with ``exit_when_complete`` it then
exits, which ends a launch that waits for it.
"""

from __future__ import annotations

from larc_common import conversions as cv
from larc_common import topics
from larc_common.rclpy_adapters import declare_parameters, qos_profile, run_node
from larc_guidance.config import build_trajectory, PUBLISHER_NODE, PUBLISHER_SCHEMA
from larc_guidance.messages import path_msg, reference_msg
from larc_guidance.trial_clock import TrialClock
from nav_msgs.msg import Path
from rclpy.node import Node
from trajectory_msgs.msg import MultiDOFJointTrajectory


class TrajectoryPublisherNode(Node):
    """Publishes ``auv/reference`` and ``auv/path`` for the configured route."""

    def __init__(self) -> None:
        super().__init__(PUBLISHER_NODE)
        values = declare_parameters(self, PUBLISHER_SCHEMA)
        self._trajectory = build_trajectory(values)
        self._types = cv.message_types_from_rclpy()
        start = values['trial_start']
        assert isinstance(start, float)
        self._clock = TrialClock(self._trajectory.duration, start if start >= 0.0 else None)
        self._reference_pub = self.create_publisher(
            MultiDOFJointTrajectory, topics.REFERENCE.name, qos_profile(topics.REFERENCE.qos))
        path_pub = self.create_publisher(Path, topics.PATH.name, qos_profile(topics.PATH.qos))
        resolution = values['path_resolution']
        assert isinstance(resolution, float)
        path_pub.publish(path_msg(self._types, self._now(), self._trajectory, resolution))
        self._path_pub = path_pub  # keep the latched publisher alive
        self._exit_when_complete = bool(values['exit_when_complete'])
        wait = values['start_after_subscribers']
        assert isinstance(wait, int)
        self._start_after_subscribers = wait
        self.complete = False
        rate = values['rate']
        assert isinstance(rate, float)
        self._timer = self.create_timer(1.0 / rate, self._on_tick)
        self.get_logger().info(
            f'route {self._trajectory.trajectory_id}: {self._trajectory.duration:.1f} s at '
            f'{rate:.1f} Hz')

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_tick(self) -> None:
        now = self._now()
        ready = self._reference_pub.get_subscription_count() >= self._start_after_subscribers
        if not ready and self._clock.start is None:
            self.get_logger().info(
                f'waiting for {self._start_after_subscribers} subscribers of auv/reference '
                'before starting the trial', throttle_duration_sec=5.0)
        t = self._clock.tick(now, ready)
        if t is not None:
            self._reference_pub.publish(
                reference_msg(self._types, now, self._trajectory.sample(t)))
        elif self._clock.complete:
            self.get_logger().info('route complete')
            self._timer.cancel()
            self.complete = self._exit_when_complete


def main(args: list[str] | None = None) -> None:
    """Run the trajectory publisher until shutdown (or the route's end, if asked to exit)."""
    run_node(PUBLISHER_NODE, TrajectoryPublisherNode, args=args,
             until=lambda node: bool(node.complete))


if __name__ == '__main__':
    main()
