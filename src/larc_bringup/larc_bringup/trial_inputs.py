"""
What one trial is asked to fly, and its inputs loaded and validated before anything runs.

:func:`load_trial_inputs` reads the three ROS 2 parameter files and the profile as the nodes
will, and refuses inputs the lockstep runner or the graph cannot fly; nothing is written
before it returns.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
import math
from pathlib import Path

from auv_sim_node.config import NODE_NAME as SIM_NODE
from auv_sim_node.config import SCHEMA as SIM_SCHEMA
from auv_sim_node.config import SimConfig
from larc_common.params import (
    load_parameters,
    MissingParametersError,
    ParameterError,
    ParamSpec,
    ParamValue,
    resolve_parameters,
)
from larc_dynamics_ctrl.config import CONTROLLER_TYPES, ControllerConfig
from larc_dynamics_ctrl.config import NODE_NAME as CONTROLLER_NODE
from larc_dynamics_ctrl.config import SCHEMA as CONTROLLER_SCHEMA
from larc_guidance.config import (
    build_gains,
    build_trajectory,
    GUIDANCE_NODE,
    GUIDANCE_SCHEMA,
    PUBLISHER_NODE,
    PUBLISHER_SCHEMA,
)
from larc_guidance.ffc_los import GuidanceGains
from larc_guidance.profile import FeedforwardProfile, load_profile
from larc_guidance.trajectory import Trajectory


@dataclass(frozen=True)
class TrialSettings:
    """
    One trial of the embedded runner.

    Attributes
    ----------
    sim_config, guidance_config, controller_config
        ROS 2 parameter files of the simulator, the trajectory publisher and guidance, and
        the controller. Required: the route, the step and the vehicle have no defaults.
    controller_type
        ``arc``, ``rc`` or ``pid`` (LARC is ``arc`` with a profile); None flies the
        ``controller_type`` of ``controller_config`` (``arc`` by default), so a command line
        overrides the file only when the user asks it to.
    profile
        ILC feedforward profile: a profile file, a profile in memory (a campaign passing
        each learned profile to the next trial without a file), or None.
    bag
        Bag directory to write, or None to record nothing.
    storage
        ``mcap`` or ``sqlite3``.
    compression
        MCAP chunk compression of the bag, ``none`` or ``zstd``.
    overwrite
        Replace an existing bag.
    model_error
        Parametric uncertainty: the controller's nominal hydrodynamic coefficients (RC's
        model, ARC's initial estimate) are the configured ones times ``1 - model_error``,
        while the simulated vehicle keeps its true values (the seed's Table 3 is "under
        parametric uncertainty"; 0.3 is a 30 % underestimate).
    sim_overrides
        Simulator parameters of this trial over ``sim_config`` (the odometry faults of the
        command line), by name.
    guidance_overrides
        Route, gain and rate parameters of this trial over ``guidance_config``, by name
        (``trajectory.cage_radius``, ``gains.k_x``, ``rate``), for both the trajectory
        publisher and guidance: the trial flies, and its route identity names, the route an
        edited file would describe (a campaign's drawn cage).
    command_delay_steps, actuator_time_constant
        Loop latency of the simulated vehicle: the command acts this many whole steps late
        [steps], through a first-order actuator lag [s]; None keeps the simulator file's.
    latency_known
        Configure the controllers for the latency the simulator flies (their ``latency.*``
        parameters, :func:`controller_latency_overrides`), as a vehicle's controller is
        configured for its measured latency; False keeps the controller file's (a latency
        the controllers do not know of, as a Monte Carlo draw's).

    """

    sim_config: Path
    guidance_config: Path
    controller_config: Path
    controller_type: str | None = None
    profile: Path | FeedforwardProfile | None = None
    bag: Path | None = None
    storage: str = 'mcap'
    compression: str = 'none'
    overwrite: bool = False
    model_error: float = 0.0
    sim_overrides: Mapping[str, ParamValue] = field(default_factory=dict)
    guidance_overrides: Mapping[str, ParamValue] = field(default_factory=dict)
    command_delay_steps: int | None = None
    actuator_time_constant: float | None = None
    latency_known: bool = False


@dataclass(frozen=True)
class TrialInputs:
    """
    The validated inputs of one trial.

    Attributes
    ----------
    sim
        Simulator settings: step ``dt`` [s], vehicle, disturbance, odometry noise.
    trajectory
        The route; the trajectory publisher and guidance describe the same one.
    gains
        FFC-LOS guidance gains.
    profile
        ILC feedforward profile, or None.
    controller
        Controller settings of the trial's controller type, with the model error applied.

    """

    sim: SimConfig
    trajectory: Trajectory
    gains: GuidanceGains
    profile: FeedforwardProfile | None
    controller: ControllerConfig


def load_trial_inputs(settings: TrialSettings) -> TrialInputs:
    """
    Load and validate every parameter file and the profile of ``settings``.

    Raises
    ------
    larc_common.params.ParameterError
        For an unknown controller type, a bad parameter file, an unknown or bad override,
        guidance and publisher sections on different routes, a reference rate other than
        ``1 / dt``, a model error the controller's bounds do not allow, or odometry delayed
        by the controller's ``stale_timeout`` or more.
    larc_guidance.profile.ProfileError
        For an unreadable profile file.

    """
    if settings.controller_type is not None and settings.controller_type not in \
            CONTROLLER_TYPES:
        raise ParameterError(f'controller type {settings.controller_type!r} is unknown; use '
                             f'one of {CONTROLLER_TYPES}')
    sim_values, publisher_values, guidance_values, controller_values = load_all_parameters(
        (SIM_SCHEMA, settings.sim_config, SIM_NODE),
        (PUBLISHER_SCHEMA, settings.guidance_config, PUBLISHER_NODE),
        (GUIDANCE_SCHEMA, settings.guidance_config, GUIDANCE_NODE),
        (CONTROLLER_SCHEMA, settings.controller_config, CONTROLLER_NODE))
    specs = {spec.name: spec for spec in SIM_SCHEMA}
    unknown = sorted(set(settings.sim_overrides) - set(specs))
    if unknown:
        named = ', '.join(unknown)
        raise ParameterError(f'sim_overrides names {named}, not parameters of {SIM_NODE}; '
                             f'use the names of {settings.sim_config}, such as faults.drop')
    sim = SimConfig.from_values({
        **sim_values, **{name: specs[name].check(value, source='the command line')
                         for name, value in settings.sim_overrides.items()},
        **latency_overrides(settings.command_delay_steps, settings.actuator_time_constant)})
    overrides = checked_guidance_overrides(settings.guidance_overrides)
    publisher_values = overridden(PUBLISHER_SCHEMA, publisher_values, overrides,
                                  source=f'{settings.guidance_config} with guidance_overrides')
    guidance_values = overridden(GUIDANCE_SCHEMA, guidance_values, overrides,
                                 source=f'{settings.guidance_config} with guidance_overrides')
    trajectory = build_trajectory(publisher_values)
    if build_trajectory(guidance_values).trajectory_id != trajectory.trajectory_id:
        raise ParameterError('the trajectory publisher and guidance sections describe '
                             'different routes; keep trajectory.* in the /** section')
    rate = publisher_values['rate']
    assert isinstance(rate, float)
    if not math.isclose(1.0 / rate, sim.dt, rel_tol=1e-9):
        raise ParameterError(f'the lockstep runner needs the reference rate ({rate} Hz) to '
                             f'match the simulator step dt = {sim.dt} s')
    profile = settings.profile
    if isinstance(profile, Path):
        profile = load_profile(profile)
    configured = configured_controller_type(controller_values, settings.controller_config)
    controller = ControllerConfig.from_values({
        **controller_values, **model_error_overrides(controller_values, settings.model_error),
        **(controller_latency_overrides(sim) if settings.latency_known else {}),
        'controller_type': settings.controller_type or configured})
    if settings.latency_known and controller.latency.present \
            and not math.isclose(controller.control_period, sim.dt, rel_tol=1e-9):
        raise ParameterError(
            f"the controller's control_period ({controller.control_period:g} s) is not the "
            f"simulator's dt ({sim.dt:g} s), so the simulator's latency in steps would mean "
            'another time to the controllers; set control_period to dt')
    late = sim.faults.delay_steps * sim.dt
    if sim.faults.delay and late >= controller.stale_timeout:
        raise ParameterError(
            f'odometry delayed by {sim.faults.delay_steps} steps ({late:g} s) is not below the '
            f"controller's stale_timeout ({controller.stale_timeout:g} s), which takes "
            'odometry that far back for a simulator restart and resets; delay fewer steps')
    return TrialInputs(sim=sim, trajectory=trajectory, gains=build_gains(guidance_values),
                       profile=profile, controller=controller)


def checked_guidance_overrides(overrides: Mapping[str, ParamValue]) -> dict[str, ParamValue]:
    """
    Return ``TrialSettings.guidance_overrides``, each value checked by its parameter's spec.

    Only what the embedded runner flies can be overridden: the route (``trajectory.*``), the
    gains (``gains.*``) and the reference ``rate``. The other parameters of the guidance file
    configure the ROS nodes (start gates, ``max_reference_age``, the ``profile`` file), which
    the runner does not run, so overriding them would change nothing.

    Raises
    ------
    larc_common.params.ParameterError
        Naming an unknown parameter, one the runner does not fly, or a value of the wrong
        type or out of range.

    """
    specs = {spec.name: spec for spec in (*PUBLISHER_SCHEMA, *GUIDANCE_SCHEMA)}
    checked: dict[str, ParamValue] = {}
    for name, value in overrides.items():
        spec = specs.get(name)
        if spec is None:
            raise ParameterError(f'guidance_overrides names {name!r}, not a parameter of the '
                                 'trajectory publisher or guidance; use a name of the guidance '
                                 'file, such as trajectory.cage_radius')
        if not (name.startswith(('trajectory.', 'gains.')) or name == 'rate'):
            raise ParameterError(f'guidance_overrides sets {name}, which only configures the ROS '
                                 'node: the embedded runner flies trajectory.*, gains.* and rate '
                                 '(a profile is TrialSettings.profile)')
        checked[name] = spec.check(value, source='guidance_overrides')
    return checked


def overridden(schema: Iterable[ParamSpec], values: Mapping[str, ParamValue],
               overrides: Mapping[str, ParamValue], *, source: str) -> dict[str, ParamValue]:
    """
    Return a node's ``values`` with those of ``overrides`` its ``schema`` declares.

    The result is resolved again, so a parameter an override makes needed (the waypoints file
    of ``trajectory.kind: waypoints``) must be set.

    Raises
    ------
    larc_common.params.MissingParametersError
        Naming, under ``source``, a parameter the overrides make needed and nothing sets.

    """
    schema = tuple(schema)
    declared = {spec.name for spec in schema}
    mine = {name: value for name, value in overrides.items() if name in declared}
    if not mine:
        return dict(values)
    return resolve_parameters(schema, {**values, **mine}, source=source)


def describe_profile(profile: Path | FeedforwardProfile) -> str:
    """Return how errors name a trial's profile: its file, or the iteration it holds."""
    if isinstance(profile, FeedforwardProfile):
        learned_from = profile.metadata.source_bag or 'an unnamed trial'
        return (f'the in-memory profile of iteration {profile.metadata.iteration} (learned '
                f'from {learned_from})')
    return str(profile)


def load_all_parameters(*files: tuple[Iterable[ParamSpec], Path, str]
                        ) -> list[dict[str, ParamValue]]:
    """
    Load ``(schema, path, node name)`` files; one error names every missing parameter.

    Raises
    ------
    larc_common.params.MissingParametersError
        Naming, file by file, every parameter without a default that is not set.
    larc_common.params.ParameterError
        For any other problem, of the first file that has one.

    """
    values, missing = [], []
    for schema, path, node_name in files:
        try:
            values.append(load_parameters(schema, path, node_name))
        except MissingParametersError as exc:
            missing.append(exc)
    if missing:
        raise MissingParametersError.merged(missing)
    return values


def configured_controller_type(controller_values: Mapping[str, ParamValue],
                               controller_config: Path) -> str:
    """
    Return the ``controller_type`` a controller parameter file sets, checked.

    A file's unknown value is refused even when the trial overrides it: the same file
    configures the controller node on the vehicle, where nothing overrides it.

    Raises
    ------
    larc_common.params.ParameterError
        Naming the file, if its ``controller_type`` is not one of :data:`CONTROLLER_TYPES`.

    """
    kind = controller_values['controller_type']
    assert isinstance(kind, str)
    if kind not in CONTROLLER_TYPES:
        choices = ', '.join(CONTROLLER_TYPES)
        raise ParameterError(f'controller_type {kind!r} in {controller_config} is unknown; '
                             f'write one of {choices} there (LARC is arc with a profile)')
    return kind


def latency_custom_data(sim: SimConfig) -> dict[str, str]:
    """Return the loop latency a trial flies, as its bag's ``custom_data`` states it."""
    return {f'{SIM_NODE}.command_delay_steps': str(sim.command_delay_steps),
            f'{SIM_NODE}.actuator_time_constant': repr(sim.actuator_time_constant)}


def latency_overrides(command_delay_steps: int | None,
                      actuator_time_constant: float | None) -> dict[str, ParamValue]:
    """
    Return the simulator parameters of a trial's loop latency, by name (None: not set).

    Raises
    ------
    larc_common.params.ParameterError
        For a delay that is not a whole number of steps >= 0 or a negative or non-finite
        time constant.

    """
    overrides: dict[str, ParamValue] = {}
    if command_delay_steps is not None:
        if isinstance(command_delay_steps, bool) or not isinstance(command_delay_steps, int) \
                or command_delay_steps < 0:
            raise ParameterError(f'command delay {command_delay_steps!r} must be a whole '
                                 'number of steps >= 0')
        overrides['command_delay_steps'] = command_delay_steps
    if actuator_time_constant is not None:
        if not (math.isfinite(actuator_time_constant) and actuator_time_constant >= 0.0):
            raise ParameterError(f'actuator time constant {actuator_time_constant!r} must be '
                                 '>= 0 s (0 disables the lag)')
        overrides['actuator_time_constant'] = float(actuator_time_constant)
    return overrides


def controller_latency_overrides(sim: SimConfig) -> dict[str, ParamValue]:
    """Return the controller parameters that configure it for the simulator's latency."""
    return {'latency.command_delay_steps': sim.command_delay_steps,
            'latency.actuator_time_constant': sim.actuator_time_constant}


def model_error_overrides(controller_values: Mapping[str, ParamValue],
                          model_error: float) -> dict[str, ParamValue]:
    """
    Return the controller's nominal coefficients times ``1 - model_error``, by name.

    The parametric uncertainty of the seed's comparison: the controller's model is off
    while the simulated vehicle is not. Empty for a model error of 0.

    Raises
    ------
    larc_common.params.ParameterError
        If ``model_error`` is outside [0, 1) or puts a nominal below its lower bound.

    """
    if not 0.0 <= model_error < 1.0:
        raise ParameterError(f'model error {model_error!r} must be in [0, 1)')
    scaled: dict[str, ParamValue] = {}
    if not model_error:
        return scaled
    scale = 1.0 - model_error
    for name, value in controller_values.items():
        if name.startswith('model.') and name.endswith('.nominal'):
            assert isinstance(value, float)
            low = controller_values[name[:-len('nominal')] + 'min']
            assert isinstance(low, float)
            if value * scale < low:
                raise ParameterError(f'model error {model_error} puts {name} '
                                     f'({value * scale:.4g}) below its bound {low}')
            scaled[name] = value * scale
    return scaled
