"""The LARC stack: simulator (or the real vehicle), trajectory, guidance, controller, recorder.

Examples::

    ros2 launch larc_bringup larc_sil.launch.py out:=runs/arc_k0
    ros2 launch larc_bringup larc_sil.launch.py profile:=runs/k1.profile.csv out:=runs/k1
    ros2 launch larc_bringup larc_sil.launch.py use_sim:=false out:=runs/sea_trial_3

With ``use_sim:=true`` (default) the simulator owns ``/clock`` and every node runs on sim
time; with ``use_sim:=false`` no simulator is started, nothing uses sim time, and a vehicle
driver must provide ``auv/odometry`` and consume ``auv/wrench_command`` (see
docs/vehicle_driver.md). The trial is recorded with ``ros2 bag record`` (MCAP) into ``out``
and the whole launch ends when the trajectory publisher reports the route complete, or as soon
as the simulator, guidance or the controller exits (a bad parameter, a vehicle out of control).
The simulator holds the clock at 0 until guidance, the controller, the recorder and the
trajectory publisher are up, so the bag starts at trial time 0; on the vehicle the trajectory
publisher waits for guidance and the recorder instead. The launch refuses an ``out`` that
exists and parameter files that do not, before anything starts, and ends when the recorder
exits.

Every node gets an explicit (empty) namespace, which makes its name fully qualified: the
per-node overrides below are then written for that node and, coming after the parameter file,
win over its node section. Without it launch_ros writes them for ``/**``, and rclpy lets a
file's node section beat every ``/**`` entry whatever the order (ros2/launch_ros#233), so
``profile:=``, ``controller:=`` and the start gate would be silently ignored.
"""

from collections.abc import Callable
import os
from typing import Any

from ament_index_python.packages import get_package_share_directory
from larc_common import topics
from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    ExecuteProcess,
    GroupAction,
    OpaqueFunction,
    RegisterEventHandler,
)
from launch.conditions import IfCondition, UnlessCondition
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node, SetParameter
from launch_ros.parameter_descriptions import ParameterValue

RECORDED = [topics.absolute_name(spec) for spec in topics.TRIAL_TOPICS]
PARAMETER_FILES = ('sim_params', 'guidance_params', 'controller_params')


def _check_arguments(context: Any, *args: Any, **kwargs: Any) -> list[Any]:
    """Refuse an existing bag directory and missing parameter files, before any start."""
    out = LaunchConfiguration('out').perform(context)
    if os.path.exists(out):
        raise RuntimeError(f'out:={out} exists; ros2 bag record would refuse it. Choose '
                           'another out:= or remove the old trial')
    for name in PARAMETER_FILES:
        path = LaunchConfiguration(name).perform(context)
        if not os.path.isfile(path):
            raise RuntimeError(f'{name}:={path} is not a file; pass an existing parameter '
                               'file or leave the default')
    return []


def _on_exit(name: str, done_reason: str | None = None) -> Callable[[Any, Any], list[Any]]:
    """Shutdown on a process exit, saying why (its status, or ``done_reason`` on 0)."""
    def handler(event: Any, context: Any) -> list[Any]:
        reason = (done_reason if done_reason is not None and event.returncode == 0
                  else f'{name} exited with status {event.returncode}')
        return [EmitEvent(event=Shutdown(reason=reason))]
    return handler


def generate_launch_description() -> LaunchDescription:
    """Declare the arguments, the nodes, the recorder and the shutdown rules."""
    config = os.path.join(get_package_share_directory('larc_bringup'), 'config')
    use_sim = LaunchConfiguration('use_sim')
    trajectory = Node(
        package='larc_guidance', executable='trajectory_publisher',
        name='trajectory_publisher', namespace='', output='screen',
        parameters=[LaunchConfiguration('guidance_params'), {
            'exit_when_complete': True,
            # On the vehicle (no trial_start): start once guidance and the recorder listen.
            'start_after_subscribers': 2,
            'trial_start': ParameterValue(
                PythonExpression(["0.0 if '", use_sim, "' == 'true' else -1.0"]),
                value_type=float),
        }])
    simulator = Node(
        package='auv_sim_node', executable='auv_sim_node', name='auv_sim_node',
        namespace='', output='screen', condition=IfCondition(use_sim),
        parameters=[LaunchConfiguration('sim_params'), {
            'real_time_factor': ParameterValue(LaunchConfiguration('real_time_factor'),
                                               value_type=float),
            # The simulator owns /clock: it does not run on it (its timer is steady).
            'use_sim_time': False,
            # auv/odometry: guidance, controller and recorder; auv/reference: the trajectory
            # publisher, read by guidance and the recorder.
            'start_after_subscribers': 3, 'start_after_reference': True,
            'start_after_reference_subscribers': 2}])
    guidance = Node(
        package='larc_guidance', executable='ffc_los_guidance', name='ffc_los_guidance',
        namespace='', output='screen',
        parameters=[LaunchConfiguration('guidance_params'),
                    {'profile': ParameterValue(LaunchConfiguration('profile'), value_type=str)}])
    controller = Node(
        package='larc_dynamics_ctrl', executable='larc_controller', name='larc_controller',
        namespace='', output='screen',
        parameters=[LaunchConfiguration('controller_params'),
                    {'controller_type': LaunchConfiguration('controller')}])
    record = ['ros2', 'bag', 'record', '--storage', 'mcap', '--output',
              LaunchConfiguration('out')]
    recorders = (
        ExecuteProcess(cmd=[*record, '--use-sim-time', '--topics', *RECORDED],
                       condition=IfCondition(use_sim), output='screen'),
        ExecuteProcess(cmd=[*record, '--topics', *RECORDED],
                       condition=UnlessCondition(use_sim), output='screen'))
    nodes = GroupAction([
        SetParameter(name='use_sim_time', value=ParameterValue(use_sim, value_type=bool)),
        simulator, trajectory, guidance, controller,
        # Without the simulator, nothing else ties the maritime frames to REP-105.
        Node(package='tf2_ros', executable='static_transform_publisher',
             name='odom_to_odom_ned', condition=UnlessCondition(use_sim),
             arguments=['--frame-id', 'odom', '--child-frame-id', 'odom_ned',
                        '--qx', '0.7071067811865476', '--qy', '0.7071067811865476',
                        '--qz', '0.0', '--qw', '0.0']),
        Node(package='tf2_ros', executable='static_transform_publisher',
             name='base_link_to_base_link_fsd', condition=UnlessCondition(use_sim),
             arguments=['--frame-id', 'base_link', '--child-frame-id', 'base_link_fsd',
                        '--qx', '1.0', '--qy', '0.0', '--qz', '0.0', '--qw', '0.0']),
        *recorders,
    ])
    # Any exit of these ends the trial; only the trajectory publisher's status 0 means done.
    shutdown_rules = [
        RegisterEventHandler(OnProcessExit(target_action=action, on_exit=handler))
        for action, handler in ((trajectory, _on_exit('the trajectory publisher',
                                                      'route complete')),
                                (simulator, _on_exit('the simulator')),
                                (guidance, _on_exit('guidance')),
                                (controller, _on_exit('the controller')),
                                *((recorder, _on_exit('the recorder')) for recorder in recorders))]
    return LaunchDescription([
        DeclareLaunchArgument('controller', default_value='arc', choices=['arc', 'rc', 'pid'],
                              description='arc, rc or pid (LARC is arc with a profile)'),
        DeclareLaunchArgument('profile', default_value='',
                              description='ILC feedforward profile; empty: none'),
        DeclareLaunchArgument('out', description='bag directory to record the trial into'),
        DeclareLaunchArgument('use_sim', default_value='true', choices=['true', 'false'],
                              description='false: a real vehicle driver instead of the '
                                          'simulator, and no sim time'),
        DeclareLaunchArgument('real_time_factor', default_value='1.0',
                              description='simulator speed-up (use_sim only)'),
        DeclareLaunchArgument('sim_params', default_value=os.path.join(config, 'auv_sim.yaml'),
                              description='parameter file of auv_sim_node'),
        DeclareLaunchArgument('guidance_params',
                              default_value=os.path.join(config, 'larc_guidance.yaml'),
                              description='parameter file of the trajectory and guidance'),
        DeclareLaunchArgument('controller_params',
                              default_value=os.path.join(config, 'larc_dynamics_ctrl.yaml'),
                              description='parameter file of larc_controller'),
        OpaqueFunction(function=_check_arguments),
        nodes,
        *shutdown_rules,
    ])
