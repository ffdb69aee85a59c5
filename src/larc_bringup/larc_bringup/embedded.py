"""
The embedded lockstep runner: the stack's cores in one process, no ROS needed.

Every control step ``dt`` (0.01 s) it does what the ROS graph does, in the graph's order:
the simulator publishes the clock and the odometry of time ``t``; the trajectory publisher
the reference of trial time ``t``; guidance the setpoints; the controller the wrench
command stamped ``t``; the simulator applies that command over ``[t, t + dt]``. It is
deterministic and much faster than real time, and it records a rosbag2 (MCAP by default)
with the topics, message types, frames, stamps and offered QoS of the ROS graph, so the
learner, the metrics and the plots cannot tell which executor produced a bag.

Recording uses the byte-exact encoders of :mod:`larc_common.cdr` on the per-step topics,
since building and serialising message objects would cost more than the simulation.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
import math
from pathlib import Path
import time
from typing import Any

from auv_sim_node.config import build_noise, build_plant, SimConfig
from auv_sim_node.config import NODE_NAME as SIM_NODE
from auv_sim_node.config import SCHEMA as SIM_SCHEMA
from larc_common import conversions as cv
from larc_common import frames, topics
from larc_common.params import load_parameters, ParameterError, ParamValue
from larc_common.state import VehicleState
from larc_dynamics_ctrl.config import build_controller, CONTROLLER_TYPES
from larc_dynamics_ctrl.config import NODE_NAME as CONTROLLER_NODE
from larc_dynamics_ctrl.config import SCHEMA as CONTROLLER_SCHEMA
from larc_dynamics_ctrl.controller import Decimator, DiagnosticThrottle
from larc_dynamics_ctrl.messages import diagnostics_msg
from larc_guidance.config import (
    build_gains,
    build_trajectory,
    GUIDANCE_NODE,
    GUIDANCE_SCHEMA,
    PUBLISHER_NODE,
    PUBLISHER_SCHEMA,
)
from larc_guidance.ffc_los import FfcLosGuidance
from larc_guidance.messages import path_msg, reference_fields, sample_from_reference_fields
from larc_guidance.profile import load_profile
from larc_guidance.trajectory import ReferenceSample, Trajectory
from larc_recording import cdr
from larc_recording.bag import BagRecorder

_NS_PER_S = 1_000_000_000
RECORDED_TOPICS = topics.TRIAL_TOPICS
"""What the runner records, as ``ros2 bag record`` of the graph's topics would."""


@dataclass(frozen=True)
class TrialSettings:
    """
    One trial of the embedded runner.

    Attributes
    ----------
    controller_type
        ``arc``, ``rc`` or ``pid`` (LARC is ``arc`` with a profile).
    profile
        ILC feedforward profile, or None.
    bag
        Bag directory to write, or None to record nothing.
    sim_config, guidance_config, controller_config
        ROS 2 parameter files; None uses each node's defaults (the seed scenario).
    storage
        ``mcap`` or ``sqlite3``.
    overwrite
        Replace an existing bag.
    model_error
        Parametric uncertainty: the controller's nominal hydrodynamic coefficients (RC's
        model, ARC's initial estimate) are the configured ones times ``1 - model_error``,
        while the simulated vehicle keeps its true values (the seed's Table 3 is "under
        parametric uncertainty"; 0.3 is a 30 % underestimate).

    """

    controller_type: str = 'arc'
    profile: Path | None = None
    bag: Path | None = None
    sim_config: Path | None = None
    guidance_config: Path | None = None
    controller_config: Path | None = None
    storage: str = 'mcap'
    overwrite: bool = False
    model_error: float = 0.0


@dataclass(frozen=True)
class TrialResult:
    """
    What a trial produced and what it cost.

    Attributes
    ----------
    bag
        The bag written, or None.
    steps
        Control steps simulated.
    simulated_s
        Trial duration [s].
    wall_s, record_s
        Wall time of the whole trial and the part spent recording [s].
    messages
        Messages recorded.
    saturated_steps
        Steps in which each actuator saturated.

    """

    bag: Path | None
    steps: int
    simulated_s: float
    wall_s: float
    record_s: float
    messages: int
    saturated_steps: tuple[int, int, int]

    @property
    def real_time_factor(self) -> float:
        """Return the simulated seconds per wall-clock second."""
        return self.simulated_s / self.wall_s if self.wall_s > 0.0 else math.inf


class _Recorder:
    """The per-step recording of the graph's topics through the fast encoders."""

    def __init__(self, bag: BagRecorder, estimate_names: tuple[str, ...],
                 noise_variances: tuple[tuple[float, ...], tuple[float, ...]]) -> None:
        self.bag = bag
        fsd, path_frame = topics.FRAME_BASE_LINK_FSD, topics.FRAME_PATH
        self.clock = cdr.ClockEncoder()
        self.odometry = cdr.OdometryEncoder(topics.FRAME_ODOM_NED, fsd)
        self.wrench = cdr.StampedVectorsEncoder(fsd, 6)
        self.twist = cdr.StampedVectorsEncoder(fsd, 6)
        self.path_vector = cdr.StampedVectorsEncoder(path_frame, 3)
        self.reference = cdr.ReferenceEncoder(topics.FRAME_ODOM_NED, fsd)
        self.tf = cdr.TransformEncoder(topics.FRAME_ODOM, topics.FRAME_BASE_LINK)
        self.estimates = (cdr.Float64ArrayEncoder(','.join(estimate_names),
                                                  len(estimate_names))
                          if estimate_names else None)
        pose_var, twist_var = noise_variances
        self.pose_cov = tuple(pose_var[i] if i == j else 0.0 for i in range(6)
                              for j in range(6))
        self.twist_cov = tuple(twist_var[i] if i == j else 0.0 for i in range(6)
                               for j in range(6))


def load_trial_inputs(settings: TrialSettings) -> dict[str, Any]:
    """Load and validate every parameter file and the profile (raises on bad input)."""
    if settings.controller_type not in CONTROLLER_TYPES:
        raise ParameterError(f'controller type {settings.controller_type!r} is unknown; use '
                             f'one of {CONTROLLER_TYPES}')
    sim = SimConfig.from_values(load_parameters(SIM_SCHEMA, settings.sim_config, SIM_NODE))
    guidance_values = load_parameters(GUIDANCE_SCHEMA, settings.guidance_config,
                                      GUIDANCE_NODE)
    publisher_values = load_parameters(PUBLISHER_SCHEMA, settings.guidance_config,
                                       PUBLISHER_NODE)
    trajectory = build_trajectory(publisher_values)
    if build_trajectory(guidance_values).trajectory_id != trajectory.trajectory_id:
        raise ParameterError('the trajectory publisher and guidance sections describe '
                             'different routes; keep trajectory.* in the /** section')
    rate = publisher_values['rate']
    assert isinstance(rate, float)
    if not math.isclose(1.0 / rate, sim.dt, rel_tol=1e-9):
        raise ParameterError(f'the lockstep runner needs the reference rate ({rate} Hz) to '
                             f'match the simulator step dt = {sim.dt} s')
    profile = load_profile(settings.profile) if settings.profile is not None else None
    controller_values = load_parameters(CONTROLLER_SCHEMA, settings.controller_config,
                                        CONTROLLER_NODE)
    controller_values = {**controller_values,
                         **model_error_overrides(controller_values, settings.model_error)}
    return {'sim': sim, 'trajectory': trajectory, 'gains': build_gains(guidance_values),
            'profile': profile, 'controller_values': controller_values}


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


def run_trial(settings: TrialSettings,
              progress: Callable[[float, float], None] | None = None) -> TrialResult:
    """
    Fly one trial and return what it produced.

    ``progress(t, duration)`` is called every 10 s of simulated time.

    Raises
    ------
    larc_common.params.ParameterError, larc_guidance.profile.ProfileError
        For bad parameter files or profiles (before anything is written).
    auv_sim_node.plant.PlantError
        If the vehicle leaves the model's domain (the partial bag is removed).

    """
    inputs = load_trial_inputs(settings)
    sim: SimConfig = inputs['sim']
    trajectory = inputs['trajectory']
    guidance = FfcLosGuidance(inputs['gains'], trajectory.trajectory_id, inputs['profile'],
                              profile_source=str(settings.profile))
    controller = build_controller(inputs['controller_values'],
                                  controller_type=settings.controller_type)
    plant = build_plant(sim)
    noise = build_noise(sim)
    dt = sim.dt
    steps = round(trajectory.duration / dt)
    start = time.perf_counter()
    record_s = 0.0
    bag = None
    rec = None
    if settings.bag is not None:
        bag = BagRecorder(settings.bag, RECORDED_TOPICS, storage=settings.storage,
                          overwrite=settings.overwrite)
    next_progress = 10.0
    # The node's publication rules: estimates decimated, diagnostics on change and
    # periodically.
    values = inputs['controller_values']
    estimates_gate = Decimator(float(values['estimates_period']))
    diagnostics_gate = DiagnosticThrottle(float(values['diagnostics_period']))
    try:
        if bag is not None:
            variances = ((0.0,) * 6, (0.0,) * 6) if noise is None else (
                noise.levels.pose_variance(), noise.levels.twist_variance())
            rec = _Recorder(bag, controller.estimate_names, variances)
            bag.write(topics.TF_STATIC, bag.types.TFMessage(
                transforms=cv.static_frame_transforms(bag.types)), 0)
            bag.write(topics.PATH, path_msg(bag.types, 0.0, trajectory, 1.0), 0)
        for k in range(steps + 1):
            t = plant.t
            truth = plant.state()
            measured = truth if noise is None else noise.apply(truth)
            # What the graph's nodes read from their messages, so that both executors fly
            # the same numbers (see as_received).
            received, reference, t_step = as_received(measured, trajectory)
            g = guidance.step(received, reference)
            controller.set_odometry(received)
            controller.set_velocity_setpoint(received.t, g.u_d, g.q_d, g.r_d)
            controller.set_acceleration_setpoint(received.t, g.du_d, g.dq_d, g.dr_d)
            out = controller.step(t_step)
            command = out.command
            if rec is not None:
                t_rec = time.perf_counter()
                _record_step(rec, t, measured, reference, g, command, plant)
                if rec.estimates is not None and estimates_gate.due(t):
                    rec.bag.write_raw(topics.PARAMETER_ESTIMATES,
                                      rec.estimates.encode(controller.estimates()),
                                      round(t * 1e9))
                if diagnostics_gate.due(t, out.level, out.message):
                    rec.bag.write(topics.DIAGNOSTICS, diagnostics_msg(
                        rec.bag.types, t, controller, out), round(t * 1e9))
                record_s += time.perf_counter() - t_rec
            if progress is not None and t >= next_progress:
                next_progress += 10.0
                progress(t, trajectory.duration)
            if k < steps:
                plant.step(command.tau1, command.tau2, command.tau3)
    except BaseException:
        if bag is not None:
            bag.abort()
        raise
    written = None
    if bag is not None:
        t_rec = time.perf_counter()
        written = bag.close()
        record_s += time.perf_counter() - t_rec
    counts = controller.saturation_counts
    return TrialResult(bag=written, steps=steps, simulated_s=trajectory.duration,
                       wall_s=time.perf_counter() - start, record_s=record_s,
                       messages=0 if bag is None else bag.message_count,
                       saturated_steps=(counts[0], counts[1], counts[2]))


def as_received(measured: VehicleState, trajectory: Trajectory
                ) -> tuple[VehicleState, ReferenceSample, float]:
    """
    Return the odometry, reference and step time the graph's nodes would work with.

    In the graph every value crosses a message: stamps are integer nanoseconds (read back
    as ``sec + nanosec * 1e-9``, or as ``ns * 1e-9`` by the trajectory publisher's clock and
    the controller's step), attitudes are quaternions. Taking the same round trips here keeps
    the embedded runner's trajectory bit-identical to the lockstep graph's instead of 4e-15 m
    away, which a learned profile's last digits would amplify.
    """
    ns = round(measured.t * _NS_PER_S)
    sec, nanosec = divmod(ns, _NS_PER_S)
    x, y, z, theta, psi = measured.eta
    u, v, w, q, r = measured.nu
    received = cv.state_from_pose_twist(
        float(sec) + float(nanosec) * 1e-9, topics.FRAME_ODOM_NED, topics.FRAME_BASE_LINK_FSD,
        (x, y, z), frames.euler_zyx_to_quaternion(0.0, theta, psi), (u, v, w), (0.0, q, r))
    sample = trajectory.sample(min(ns * 1e-9, trajectory.duration))
    transform, velocity, acceleration = reference_fields(sample)
    dsec, dnanosec = divmod(round(sample.t * _NS_PER_S), _NS_PER_S)
    reference = sample_from_reference_fields(float(dsec) + 1e-9 * float(dnanosec), transform,
                                             velocity, acceleration)
    return received, reference, ns * 1e-9


def _record_step(rec: _Recorder, t: float, measured: VehicleState, reference: Any, g: Any,
                 command: Any, plant: Any) -> None:
    write = rec.bag.write_raw
    stamp = round(t * 1e9)
    x, y, z, theta, psi = measured.eta
    u, v, w, q, r = measured.nu
    orientation = frames.euler_zyx_to_quaternion(0.0, theta, psi)
    write(topics.CLOCK, rec.clock.encode(t), stamp)
    write(topics.ODOMETRY, rec.odometry.encode(t, (x, y, z), orientation, rec.pose_cov,
                                               (u, v, w), (0.0, q, r), rec.twist_cov), stamp)
    du, dv, dw, dq, dr = plant.disturbance_at(t)
    write(topics.DISTURBANCE, rec.wrench.encode(t, du, dv, dw, 0.0, dq, dr), stamp)
    write(topics.WRENCH_COMMAND, rec.wrench.encode(t, command.tau1, 0.0, 0.0, 0.0,
                                                   command.tau2, command.tau3), stamp)
    transform, velocity, acceleration = reference_fields(reference)
    write(topics.REFERENCE, rec.reference.encode(t, transform, velocity, acceleration,
                                                 reference.t), stamp)
    write(topics.VELOCITY_SETPOINT, rec.twist.encode(t, g.u_d, 0.0, 0.0, 0.0, g.q_d, g.r_d),
          stamp)
    write(topics.ACCELERATION_SETPOINT, rec.twist.encode(t, g.du_d, 0.0, 0.0, 0.0, g.dq_d,
                                                         g.dr_d), stamp)
    write(topics.FEEDFORWARD, rec.path_vector.encode(t, *g.feedforward), stamp)
    write(topics.PATH_ERROR, rec.path_vector.encode(t, *g.path_error), stamp)
    write(topics.ATTITUDE_ERROR, rec.path_vector.encode(t, 0.0, g.theta_e, g.psi_e), stamp)
    position, rotation = frames.pose_ned_fsd_to_enu_flu((x, y, z), orientation)
    write(topics.TF, rec.tf.encode(t, position, rotation), stamp)
