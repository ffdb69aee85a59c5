"""
Start the plant simulator alone, with the seed scenario's parameters.

Example::

    ros2 launch larc_bringup sim.launch.py real_time_factor:=10.0

The simulator publishes ``/clock``; nodes started next to it should run with
``use_sim_time:=true``. The node's explicit (empty) namespace makes its name fully qualified,
so the overrides below win over the parameter file's node section (see larc_sil.launch.py).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def generate_launch_description() -> LaunchDescription:
    """Declare the arguments and the simulator node."""
    default_params = os.path.join(
        get_package_share_directory('larc_bringup'), 'config', 'auv_sim.yaml')
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='ROS 2 parameter file of auv_sim_node'),
        DeclareLaunchArgument('real_time_factor', default_value='1.0',
                              description='simulated seconds per wall-clock second'),
        Node(
            package='auv_sim_node', executable='auv_sim_node', name='auv_sim_node',
            namespace='', output='screen',
            parameters=[
                LaunchConfiguration('params_file'),
                {'real_time_factor': ParameterValue(LaunchConfiguration('real_time_factor'),
                                                    value_type=float),
                 'use_sim_time': False},
            ]),
    ])
