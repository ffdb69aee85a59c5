"""
launch_testing check of the simulator node on a ROS 2 Jazzy machine.

Runs with ``launch_test src/larc_bringup/test/test_sim_launch.py`` or ``colcon test`` where
ROS 2 is sourced; everywhere else it is skipped with the reason below.
"""

import os
import unittest

import pytest

REASON = 'needs a sourced ROS 2 Jazzy (rclpy, launch_testing); runs on a Jazzy machine only'
pytest.importorskip('rclpy', reason=REASON)
pytest.importorskip('launch_testing', reason=REASON)
# A DDS domain of the test's own (unless one is set), away from other ROS traffic; the
# launched processes inherit it.
os.environ.setdefault('ROS_DOMAIN_ID', str(10 + os.getpid() % 90))

# pytest is imported above for the skips, out of ament's import order: a bare noqa, since
# ruff does not know flake8-import-order's I100.
from ament_index_python.packages import get_package_share_directory  # noqa
from geometry_msgs.msg import WrenchStamped  # noqa: E402
import launch  # noqa: E402
import launch_ros.actions  # noqa: E402
import launch_testing.actions  # noqa: E402
import launch_testing.asserts  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
import rclpy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

# [N]: the seed vehicle's terminal surge speed is 0.53 m/s at 1 N, where the bare hull is
# stable in open loop (above about 0.97 m/s the Munk moment destabilises it).
THRUST = 1.0


@pytest.mark.launch_test
def generate_test_description():
    """Start the simulator ten times faster than real time, without disturbance."""
    params = os.path.join(get_package_share_directory('larc_bringup'), 'config',
                          'auv_sim.yaml')
    # namespace='': a fully qualified name, so the overrides beat the file's node section.
    sim = launch_ros.actions.Node(
        package='auv_sim_node', executable='auv_sim_node', name='auv_sim_node', namespace='',
        parameters=[params, {'real_time_factor': 10.0, 'disturbance.enabled': False}])
    return launch.LaunchDescription([sim, launch_testing.actions.ReadyToTest()]), {
        'sim': sim}


class TestSimulator(unittest.TestCase):
    """Odometry and clock flow, and a thrust command speeds the vehicle up."""

    @classmethod
    def setUpClass(cls):
        rclpy.init()

    @classmethod
    def tearDownClass(cls):
        rclpy.shutdown()

    def setUp(self):
        self.node = rclpy.create_node('sim_launch_test')
        self.odometry = []
        self.clock = []
        self.node.create_subscription(Odometry, 'auv/odometry', self.odometry.append, 10)
        self.node.create_subscription(Clock, '/clock', self.clock.append, 10)
        self.command = self.node.create_publisher(WrenchStamped, 'auv/wrench_command', 10)

    def tearDown(self):
        self.node.destroy_node()

    def spin_for(self, seconds):
        end = self.node.get_clock().now().nanoseconds + int(seconds * 1e9)
        while self.node.get_clock().now().nanoseconds < end:
            rclpy.spin_once(self.node, timeout_sec=0.05)

    def test_odometry_in_maritime_frames_and_thrust_accelerates(self, proc_output):
        self.spin_for(2.0)
        self.assertTrue(self.odometry, 'no odometry on auv/odometry')
        self.assertTrue(self.clock, 'no /clock')
        first = self.odometry[-1]
        self.assertEqual(first.header.frame_id, 'odom_ned')
        self.assertEqual(first.child_frame_id, 'base_link_fsd')
        command = WrenchStamped()
        command.header.frame_id = 'base_link_fsd'
        command.wrench.force.x = THRUST
        for _ in range(40):
            self.command.publish(command)
            self.spin_for(0.1)
        self.assertGreater(self.odometry[-1].twist.twist.linear.x, 0.3)
        self.assertGreater(self.odometry[-1].pose.pose.position.x - first.pose.pose.position.x,
                           3.0)


@launch_testing.post_shutdown_test()
class TestShutdown(unittest.TestCase):
    """The simulator exits cleanly."""

    def test_exit_code(self, proc_info):
        launch_testing.asserts.assertExitCodes(proc_info)
