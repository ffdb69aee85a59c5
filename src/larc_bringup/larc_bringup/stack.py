"""
The node graph of one trial: which processes, with which parameters, in which roles.

One plan serves both ways of starting the stack: ``run_sil.sh --backend ros`` starts each
entry as an OS process (:mod:`larc_bringup.graph`), and ``larc_sil.launch.py`` turns the
same entries into launch_ros nodes on a full Jazzy install, so the two cannot drift.
ROS-free: it only names executables and parameters. Per-trial parameters go into a
node-qualified parameter file (``/<node>:``) after the shipped one: rcl lets a file's node
section win over every ``-p name:=value`` and ``/**`` entry, whatever the order, so such an
override would be silently lost. The plan, process by process: doc/graph.md.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from larc_common import frames, topics
from larc_common.params import ParameterError, ParamValue

SIM_PARAMS = 'auv_sim.yaml'
GUIDANCE_PARAMS = 'larc_guidance.yaml'
CONTROLLER_PARAMS = 'larc_dynamics_ctrl.yaml'
CONFIG_FILES = (SIM_PARAMS, GUIDANCE_PARAMS, CONTROLLER_PARAMS)

CONTROLLER_TYPES = ('arc', 'rc', 'pid')
START_TIMEOUT_S = 60.0
"""Wall-clock wait of the simulator for the stack to connect [s]."""
LOCKSTEP_TIMEOUT_S = 10.0
"""Wall-clock wait of the simulator in lockstep for one step's command [s]."""
RECORDER_LAG_S = 2.0
"""In lockstep, how far [s of trial time] the simulation may run ahead of the recording."""
ODOMETRY_TIMEOUT_S = 30.0
"""Wait of a vehicle trial for the driver's first odometry [s]."""


@dataclass(frozen=True)
class NodeProcess:
    """
    One process of the stack.

    Attributes
    ----------
    name
        Node name, fully qualified in the root namespace; also the log file's name.
    package, executable
        Where ``ros2 run`` finds it (the console script of the same name in a venv).
    params_files
        Shipped parameter files, in order; the per-trial overrides come after them.
    overrides
        Node-qualified parameters of this trial.
    arguments
        Command-line arguments before ``--ros-args``.
    requires
        Python modules it needs beyond ours; without them it is left out, visibly.
    role
        What the trial does with its exit: ``'done'`` (exit 0 ends the trial),
        ``'simulator'`` (stopped first, so that the plant never steps on without its
        controller, and any exit before is a failure), ``'recorder'`` (stopped last), or
        ``'node'`` (any exit is a failure).

    """

    name: str
    package: str
    executable: str
    params_files: tuple[Path, ...] = ()
    overrides: Mapping[str, ParamValue] = field(default_factory=dict)
    arguments: tuple[str, ...] = ()
    requires: tuple[str, ...] = ()
    role: str = 'node'


@dataclass(frozen=True)
class StackSettings:
    """
    What one trial of the graph flies.

    Attributes
    ----------
    config_dir
        Directory with the three parameter files of :data:`CONFIG_FILES`.
    bag
        The bag directory the recorder writes.
    controller_type
        ``arc``, ``rc`` or ``pid`` (LARC is ARC with a profile).
    profile
        ILC feedforward profile for guidance, or None.
    vehicle
        True: a vehicle driver instead of the simulator, on the ROS clock.
    real_time_factor
        None: the simulator in lockstep (as fast as the nodes answer); a number: on the
        wall clock at that speed.
    controller_overrides
        Controller parameters of this trial: the model error of a comparison, and the loop
        latency it is configured for (``latency.*``).
    sim_overrides
        Simulator parameters of this trial: the loop latency (``command_delay_steps``,
        ``actuator_time_constant``) and the odometry faults of the command line.
    bag_custom_data
        ``custom_data`` of the bag's ``metadata.yaml`` (the latency the trial flies).
    storage
        Bag storage of the recorder, ``mcap`` or ``sqlite3``.
    compression
        MCAP chunk compression of the bag, ``none`` or ``zstd`` (not with sqlite3).
    odometry_timeout
        Vehicle trials: how long to wait for the driver's first odometry [s].
    timing_report
        Where the simulator writes the loop's latency and late steps at shutdown, or None.

    """

    config_dir: Path
    bag: Path
    controller_type: str = 'arc'
    profile: Path | None = None
    vehicle: bool = False
    real_time_factor: float | None = None
    controller_overrides: Mapping[str, ParamValue] = field(default_factory=dict)
    sim_overrides: Mapping[str, ParamValue] = field(default_factory=dict)
    bag_custom_data: Mapping[str, str] = field(default_factory=dict)
    storage: str = 'mcap'
    odometry_timeout: float = ODOMETRY_TIMEOUT_S
    compression: str = 'none'
    timing_report: Path | None = None


def plan_stack(settings: StackSettings) -> list[NodeProcess]:
    """Return the processes of a trial, the simulator (if any) first, the recorder last."""
    if settings.controller_type not in CONTROLLER_TYPES:
        raise ValueError(f'controller type {settings.controller_type!r} is unknown; use one '
                         f'of {CONTROLLER_TYPES}')
    if settings.compression != 'none' and settings.storage != 'mcap':
        raise ParameterError(f'{settings.storage} storage cannot compress; --bag-compression '
                             f'{settings.compression} needs --storage mcap')
    if settings.vehicle and settings.sim_overrides:
        raise ParameterError('a command delay, an actuator lag or odometry faults are '
                             'simulator settings; a vehicle trial has its own: drop them or '
                             'the vehicle')
    config = settings.config_dir
    sim_time = not settings.vehicle
    common: dict[str, ParamValue] = {'use_sim_time': sim_time}
    trajectory: dict[str, ParamValue] = {**common, 'exit_when_complete': True}
    if sim_time:
        trajectory['trial_start'] = 0.0
    else:
        # Start once guidance and the recorder listen and the driver's odometry is in.
        trajectory.update(trial_start=-1.0, start_after_subscribers=2,
                          odometry_timeout=settings.odometry_timeout)
    lockstep = sim_time and settings.real_time_factor is None
    # In lockstep the plant waits for the stack, so the trajectory publisher may wait for
    # its readers' acknowledgements before it ends the trial; on the wall clock it may not.
    trajectory['exit_after_readers'] = lockstep
    guidance: dict[str, ParamValue] = {
        **common, 'profile': '' if settings.profile is None else str(settings.profile)}
    if lockstep:
        # Pair each odometry with the reference of its own clock value, as the embedded
        # runner does, instead of extrapolating the previous one.
        guidance['max_reference_age'] = 0.0
    processes = []
    if sim_time:
        sim: dict[str, ParamValue] = {
            # The simulator owns /clock: it does not run on it (its timers are steady).
            'use_sim_time': False, 'lockstep': lockstep,
            # Lockstep stays within the recorder's reach (its queues hold 10 s).
            'max_recorder_lag': RECORDER_LAG_S if lockstep else 0.0,
            'lockstep_timeout': LOCKSTEP_TIMEOUT_S, 'start_timeout': START_TIMEOUT_S,
            # auv/odometry: guidance, controller, recorder. /clock: the time source of each
            # node on sim time (4), the trajectory publisher's clock-following subscription
            # and the recorder's. auv/wrench_command: the controller.
            'start_after_subscribers': 3, 'start_after_clock_subscribers': 6,
            'start_after_command_publishers': 1, **settings.sim_overrides}
        if not lockstep:
            assert settings.real_time_factor is not None
            sim['real_time_factor'] = float(settings.real_time_factor)
        if settings.timing_report is not None:
            sim['timing_report'] = str(settings.timing_report)
        processes.append(NodeProcess('auv_sim_node', 'auv_sim_node', 'auv_sim_node',
                                     (config / SIM_PARAMS,), sim, role='simulator'))
    processes += [
        NodeProcess('trajectory_publisher', 'larc_guidance', 'trajectory_publisher',
                    (config / GUIDANCE_PARAMS,), trajectory, role='done'),
        NodeProcess('ffc_los_guidance', 'larc_guidance', 'ffc_los_guidance',
                    (config / GUIDANCE_PARAMS,), guidance),
        NodeProcess('larc_controller', 'larc_dynamics_ctrl', 'larc_controller',
                    (config / CONTROLLER_PARAMS,),
                    {**common, 'controller_type': settings.controller_type,
                     **settings.controller_overrides}),
    ]
    if settings.vehicle:
        # Without the simulator nothing else ties the maritime frames to REP-105.
        for parent, child, rotation in (
                (topics.FRAME_ODOM, topics.FRAME_ODOM_NED, frames.Q_ENU_FROM_NED),
                (topics.FRAME_BASE_LINK, topics.FRAME_BASE_LINK_FSD, frames.Q_FLU_FROM_FSD)):
            qx, qy, qz, qw = rotation
            processes.append(NodeProcess(
                f'{parent}_to_{child}', 'tf2_ros', 'static_transform_publisher',
                arguments=('--frame-id', parent, '--child-frame-id', child, '--qx', repr(qx),
                           '--qy', repr(qy), '--qz', repr(qz), '--qw', repr(qw)),
                requires=('tf2_ros',)))
    # The topic whose subscriptions the trial's start gate counts, and the published ones the
    # recorder connects to before it subscribes to that (see larc_recorder).
    gate_topic = topics.ODOMETRY.name if sim_time else topics.REFERENCE.name
    unpublished = {gate_topic, topics.TF.name, topics.TF_STATIC.name}
    if not sim_time:
        unpublished |= {topics.CLOCK.name, topics.DISTURBANCE.name}
    if settings.controller_type == 'pid':  # PID estimates nothing
        unpublished.add(topics.PARAMETER_ESTIMATES.name)
    connect_first = tuple(spec.name for spec in topics.TRIAL_TOPICS
                          if spec.name not in unpublished)
    recorder: dict[str, ParamValue] = {
        **common, 'output': str(settings.bag), 'storage': settings.storage,
        'compression': settings.compression, 'subscribe_last': (gate_topic,),
        'connect_first': connect_first}
    if settings.bag_custom_data:  # an empty list would have no parameter type in rcl
        recorder['custom_data'] = tuple(f'{key}={value}' for key, value
                                        in settings.bag_custom_data.items())
    processes.append(NodeProcess('larc_recorder', 'larc_recording', 'larc_recorder',
                                 overrides=recorder, role='recorder'))
    return processes


def overrides_document(process: NodeProcess) -> dict[str, object]:
    """Return the node-qualified parameter file of ``process``'s overrides."""
    values = {name: list(value) if isinstance(value, tuple) else value
              for name, value in process.overrides.items()}
    return {f'/{process.name}': {'ros__parameters': values}}
