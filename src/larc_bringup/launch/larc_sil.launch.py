"""
The LARC stack on a full ROS 2 Jazzy install: what ``run_sil.sh --backend ros`` starts.

Examples::

    ros2 launch larc_bringup larc_sil.launch.py out:=runs/arc_k0
    ros2 launch larc_bringup larc_sil.launch.py profile:=runs/k1.profile.csv out:=runs/k1
    ros2 launch larc_bringup larc_sil.launch.py use_sim:=false out:=runs/sea_trial_3

The processes and their parameters come from :func:`larc_bringup.stack.plan_stack`, the
plan ``run_sil.sh`` starts too, so the two cannot drift: the simulator (in lockstep unless
``real_time_factor:=`` is given; ``use_sim:=false`` starts none, for a vehicle driver, and
nothing runs on sim time), the trajectory publisher, guidance, the controller and
``larc_recorder``, which writes the MCAP bag ``out``. Each node's per-trial parameters
follow its parameter file in a node-qualified entry (the node's explicit empty namespace
makes launch_ros write them for the node, not for ``/**``, which the file's node section
would beat). The launch ends when the trajectory publisher reports the route complete, or
as soon as any other process exits; it refuses an existing ``out`` and a ``config_dir``
without the three parameter files before it starts anything.
"""

import os
from pathlib import Path
from typing import Any

from ament_index_python.packages import get_package_share_directory
from larc_bringup.stack import (
    CONFIG_FILES,
    CONTROLLER_PARAMS,
    CONTROLLER_TYPES,
    plan_stack,
    StackSettings,
)
from larc_bringup.trial_inputs import configured_controller_type
from larc_common.params import load_parameters
from larc_dynamics_ctrl.config import NODE_NAME as CONTROLLER_NODE
from larc_dynamics_ctrl.config import SCHEMA as CONTROLLER_SCHEMA
from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    OpaqueFunction,
    RegisterEventHandler,
)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def _settings(context: Any) -> StackSettings:
    """Resolve the launch arguments; refuse an existing ``out`` and missing files."""
    def arg(name: str) -> str:
        return LaunchConfiguration(name).perform(context)

    out = Path(arg('out'))
    if out.exists():
        raise RuntimeError(f'out:={out} exists; choose another out:= or remove the old trial')
    config_dir = Path(arg('config_dir'))
    for name in CONFIG_FILES:
        if not (config_dir / name).is_file():
            raise RuntimeError(f'config_dir:={config_dir} lacks {name}; pass a directory '
                               'with ' + ', '.join(CONFIG_FILES))
    controller = arg('controller')
    if not controller:  # the controller file's own controller_type, refused if unknown
        path = config_dir / CONTROLLER_PARAMS
        controller = configured_controller_type(
            load_parameters(CONTROLLER_SCHEMA, path, CONTROLLER_NODE), path)
    rate = arg('real_time_factor')
    profile = arg('profile')
    return StackSettings(config_dir=config_dir, bag=out, controller_type=controller,
                         profile=Path(profile) if profile else None,
                         vehicle=arg('use_sim') == 'false',
                         real_time_factor=float(rate) if rate else None)


def _stack(context: Any, *args: Any, **kwargs: Any) -> list[Any]:
    """Turn the plan into launch_ros nodes and the rules that end the launch."""
    actions: list[Any] = []
    for process in plan_stack(_settings(context)):
        node = Node(package=process.package, executable=process.executable,
                    name=process.name, namespace='', output='screen',
                    arguments=list(process.arguments),
                    parameters=[*(str(path) for path in process.params_files),
                                {k: list(v) if isinstance(v, tuple) else v
                                 for k, v in process.overrides.items()}])
        reason = 'route complete' if process.role == 'done' else None

        def on_exit(event: Any, _: Any, name: str = process.name,
                    done: str | None = reason) -> list[Any]:
            why = (done if done is not None and event.returncode == 0
                   else f'{name} exited with status {event.returncode}')
            return [EmitEvent(event=Shutdown(reason=why))]

        actions += [node, RegisterEventHandler(OnProcessExit(target_action=node,
                                                             on_exit=on_exit))]
    return actions


def generate_launch_description() -> LaunchDescription:
    """Declare the arguments; the stack itself is planned when they are known."""
    config = os.path.join(get_package_share_directory('larc_bringup'), 'config')
    return LaunchDescription([
        DeclareLaunchArgument('controller', default_value='',
                              choices=['', *CONTROLLER_TYPES],
                              description='arc, rc or pid (LARC is arc with a profile); '
                                          'empty: the controller_type of the controller '
                                          'parameter file in config_dir'),
        DeclareLaunchArgument('profile', default_value='',
                              description='ILC feedforward profile; empty: none'),
        DeclareLaunchArgument('out', description='bag directory to record the trial into'),
        DeclareLaunchArgument('use_sim', default_value='true', choices=['true', 'false'],
                              description='false: a real vehicle driver instead of the '
                                          'simulator, and no sim time'),
        DeclareLaunchArgument('real_time_factor', default_value='',
                              description='empty: the simulator in lockstep; a number: on '
                                          'the wall clock at that speed'),
        DeclareLaunchArgument('config_dir', default_value=config,
                              description='directory with ' + ', '.join(CONFIG_FILES)),
        OpaqueFunction(function=_stack),
    ])
