"""
The embedded lockstep runner: the stack's cores in one process, no ROS needed.

Every control step ``dt`` it does what the ROS graph does, in the graph's order: the
simulator publishes the clock and the odometry of time ``t``; the trajectory publisher the
reference of trial time ``t``; guidance the setpoints; the controller the wrench command
stamped ``t``; the simulator applies that command over ``[t, t + dt]``. With odometry faults
(``faults.*``) a step whose odometry does not go out on time is neither guided nor controlled:
the plant keeps the last command, as the lockstep simulator node does. It is deterministic,
much faster than real time, and flies the lockstep graph's trajectory bit for bit
(:func:`as_received`); its bag is the graph's (:mod:`larc_bringup.lockstep_recording`). With
``collect=True`` it also keeps, in memory, the trial the learner would read from that bag
(:class:`TrialCollector`), so a campaign learns without bags on disk.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
import math
from pathlib import Path
import time

from auv_sim_node.command_hold import ZERO_COMMAND
from auv_sim_node.config import build_faults, build_noise, build_plant
from auv_sim_node.faults import FaultCounts
from ilc_learner.trial import Trial, trial_from_messages
from larc_bringup.lockstep_recording import LockstepRecorder
from larc_bringup.trial_inputs import (
    describe_profile,
    latency_custom_data,
    load_trial_inputs,
    TrialSettings,
)
from larc_common import conversions as cv
from larc_common import frames, topics
from larc_common.stamps import NS_PER_S, seconds_from_sec_nanosec, stamp_ns, stamp_sec_nanosec
from larc_common.state import VehicleState
from larc_dynamics_ctrl.config import controller_from_config
from larc_guidance.ffc_los import FfcLosGuidance, GuidanceOutput
from larc_guidance.messages import reference_fields, sample_from_reference_fields
from larc_guidance.trajectory import ReferenceSample, Trajectory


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
    faults
        What the odometry faults did, or None without faults.
    trial
        With ``collect``: the trial as :func:`ilc_learner.trial.read_trial` reads it from
        this run's bag (with ``duration`` the route's), built in memory; else None.

    """

    bag: Path | None
    steps: int
    simulated_s: float
    wall_s: float
    record_s: float
    messages: int
    saturated_steps: tuple[int, int, int]
    faults: FaultCounts | None = None
    trial: Trial | None = None

    @property
    def real_time_factor(self) -> float:
        """Return the simulated seconds per wall-clock second."""
        return self.simulated_s / self.wall_s if self.wall_s > 0.0 else math.inf


def run_trial(settings: TrialSettings,
              progress: Callable[[float, float], None] | None = None, *,
              collect: bool = False) -> TrialResult:
    """
    Fly one trial and return what it produced.

    ``progress(t, duration)`` [s] is called at every 1 % of the route's steps and at its end.
    ``collect`` keeps the trial the learner would read from the bag (``TrialResult.trial``),
    with a bag or without one (``settings.bag`` None: nothing is written).

    Raises
    ------
    larc_common.params.ParameterError, larc_guidance.profile.ProfileError
        For bad parameter files or profiles, or a profile made for another route (before
        anything is written).
    auv_sim_node.plant.PlantError
        If the vehicle leaves the model's domain (the partial bag is removed).
    ilc_learner.trial.BagError
        With ``collect``, for a trial the learner would refuse from its bag (odometry faults
        that leave a gap beyond ``max_gap``); the bag, if any, is written by then.

    """
    inputs = load_trial_inputs(settings)
    sim = inputs.sim
    trajectory = inputs.trajectory
    # The route check of the profile, a file or one in memory, with the name errors give it.
    profile_source = '' if settings.profile is None else describe_profile(settings.profile)
    guidance = FfcLosGuidance(inputs.gains, trajectory.trajectory_id, inputs.profile,
                              profile_source=profile_source)
    controller = controller_from_config(inputs.controller)
    plant = build_plant(sim)
    noise = build_noise(sim)
    faults = build_faults(sim)
    command = ZERO_COMMAND  # the simulator's hold, before the first command
    dt = sim.dt
    steps = round(trajectory.duration / dt)
    start = time.perf_counter()
    record_s = 0.0
    recorder = None
    if settings.bag is not None:
        variances = ((0.0,) * 6, (0.0,) * 6) if noise is None else (
            noise.levels.pose_variance(), noise.levels.twist_variance())
        recorder = LockstepRecorder(
            settings.bag, storage=settings.storage, compression=settings.compression,
            overwrite=settings.overwrite,
            trajectory=trajectory, controller=controller,
            estimates_period=inputs.controller.estimates_period,
            diagnostics_period=inputs.controller.diagnostics_period, noise_variances=variances,
            custom_data=latency_custom_data(sim))
    collector = TrialCollector() if collect else None
    report_every = max(1, steps // 100)
    try:
        for k in range(steps + 1):
            t = plant.t
            truth = plant.state()
            measured = truth if noise is None else noise.apply(truth)
            # What the graph's nodes read from their messages, so that both executors fly
            # the same numbers (see as_received).
            received, reference, t_step = as_received(measured, trajectory)
            published = (measured,)
            g = out = None
            if faults is not None:
                # Late and repeated odometry changes nothing: guidance and the controller
                # ignore a stamp not newer than their newest (doc/faults.md).
                release = faults.offer(measured)
                published = release.messages
            if faults is None or release.on_time:
                g = guidance.step(received, reference)
                controller.set_odometry(received)
                controller.set_velocity_setpoint(received.t, g.u_d, g.q_d, g.r_d)
                controller.set_acceleration_setpoint(received.t, g.du_d, g.dq_d, g.dr_d)
                out = controller.step(t_step)
                command = out.command
            else:
                # The node's watchdog, checked at every step here (on its timer in the graph).
                out = controller.watchdog(t_step)
                if out is not None:
                    command = out.command
            if recorder is not None:
                t_rec = time.perf_counter()
                recorder.record_step(t, published, reference, g, out, plant.disturbance_at(t))
                record_s += time.perf_counter() - t_rec
            if collector is not None:
                collector.record_step(t, published, reference, g, measured, received)
            if progress is not None and k and (k % report_every == 0 or k == steps):
                progress(t, trajectory.duration)
            if k < steps:
                plant.step(command.tau1, command.tau2, command.tau3)
    except BaseException:
        if recorder is not None:
            recorder.abort()
        raise
    written = None
    if recorder is not None:
        t_rec = time.perf_counter()
        written = recorder.close()
        record_s += time.perf_counter() - t_rec
    trial = None
    if collector is not None:
        source = IN_MEMORY_SOURCE if settings.bag is None else str(settings.bag)
        trial = collector.trial(trajectory.duration, source=source)
    counts = controller.saturation_counts
    return TrialResult(bag=written, steps=steps, simulated_s=trajectory.duration,
                       wall_s=time.perf_counter() - start, record_s=record_s,
                       messages=0 if recorder is None else recorder.message_count,
                       saturated_steps=(counts[0], counts[1], counts[2]),
                       faults=None if faults is None else faults.counts, trial=trial)


IN_MEMORY_SOURCE = 'the in-memory trial (no bag)'
"""How a trial collected without a bag names itself (``Trial.source``, the learner's errors)."""


class TrialCollector:
    """
    The trial :func:`ilc_learner.trial.read_trial` would read from a run's bag, in memory.

    Each step hands it what the recorder writes of ``auv/odometry``, ``auv/reference`` and
    ``auv/guidance/feedforward``, taken through the round trips of their messages as the
    reader decodes them (header stamps in integer ns, the attitude as a quaternion, the
    reference's fields, :func:`as_received`); :meth:`trial` pairs them with the reader's own
    code (:func:`ilc_learner.trial.trial_from_messages`), so both trials are equal bit for
    bit, odometry faults included.
    """

    def __init__(self) -> None:
        self._odometry: list[tuple[int, VehicleState | None]] = []
        self._references: list[tuple[int, ReferenceSample]] = []
        self._feedforward: list[tuple[int, tuple[float, ...]]] = []

    def record_step(self, t: float, published: Sequence[VehicleState],
                    reference: ReferenceSample, guidance: GuidanceOutput | None,
                    measured: VehicleState, received: VehicleState) -> None:
        """
        Keep the step at ``t`` [s], as :meth:`LockstepRecorder.record_step` records it.

        ``published`` is the odometry the simulator published this step, ``reference`` the
        reference sample, ``guidance`` the guidance step or None; ``received`` is
        ``measured``'s odometry as read (:func:`as_received`), reused when it is published.
        """
        # The plant raises before a state turns non-finite, so no message is a NaN one.
        self._odometry.extend(
            (stamp_ns(state.t), received if state is measured else received_odometry(state))
            for state in published)
        stamp = stamp_ns(t)
        self._references.append((stamp, received_reference(reference)))
        if guidance is not None:
            self._feedforward.append((stamp, guidance.feedforward))

    def trial(self, duration: float, *, source: str) -> Trial:
        """
        Return the trial of the steps kept, paired up to ``duration`` [s] (the route's).

        Raises
        ------
        ilc_learner.trial.BagError
            As :func:`ilc_learner.trial.read_trial` would for the run's bag, naming
            ``source``.

        """
        return trial_from_messages(self._odometry, self._references, self._feedforward,
                                   source=source, duration=duration)


def as_received(measured: VehicleState, trajectory: Trajectory
                ) -> tuple[VehicleState, ReferenceSample, float]:
    """
    Return the odometry, reference and step time the graph's nodes would work with.

    In the graph every value crosses a message: stamps are integer nanoseconds (read back
    as ``sec + nanosec * 1e-9``, or as ``ns * 1e-9`` by the trajectory publisher's clock and
    the controller's step), attitudes are quaternions. Taking the same round trips here keeps
    the runner's trajectory bit-identical to the lockstep graph's (``doc/embedded.md``).
    """
    ns = stamp_ns(measured.t)
    sample = trajectory.sample(min(ns * 1e-9, trajectory.duration))
    return received_odometry(measured), received_reference(sample), ns * 1e-9


def received_odometry(measured: VehicleState) -> VehicleState:
    """Return ``measured`` as read from its ``auv/odometry`` message (stamp, quaternion)."""
    sec, nanosec = divmod(stamp_ns(measured.t), NS_PER_S)
    x, y, z, theta, psi = measured.eta
    u, v, w, q, r = measured.nu
    return cv.state_from_pose_twist(
        seconds_from_sec_nanosec(sec, nanosec), topics.FRAME_ODOM_NED,
        topics.FRAME_BASE_LINK_FSD, (x, y, z), frames.euler_zyx_to_quaternion(0.0, theta, psi),
        (u, v, w), (0.0, q, r))


def received_reference(sample: ReferenceSample) -> ReferenceSample:
    """Return ``sample`` as read from its ``auv/reference`` message (fields, trial time)."""
    transform, velocity, acceleration = reference_fields(sample)
    dsec, dnanosec = stamp_sec_nanosec(sample.t)
    return sample_from_reference_fields(seconds_from_sec_nanosec(dsec, dnanosec), transform,
                                        velocity, acceleration)
