"""
The embedded lockstep runner: the stack's cores in one process, no ROS needed.

Every control step ``dt`` it does what the ROS graph does, in the graph's order: the
simulator publishes the clock and the odometry of time ``t``; the trajectory publisher the
reference of trial time ``t``; guidance the setpoints; the controller the wrench command
stamped ``t``; the simulator applies that command over ``[t, t + dt]``. With odometry faults
(``faults.*``) a step whose odometry does not go out on time is neither guided nor controlled:
the plant keeps the last command, as the lockstep simulator node does. It is deterministic,
much faster than real time, and flies the lockstep graph's trajectory bit for bit
(:func:`as_received`); its bag is the graph's (:mod:`larc_bringup.lockstep_recording`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import math
from pathlib import Path
import time

from auv_sim_node.command_hold import ZERO_COMMAND
from auv_sim_node.config import build_faults, build_noise, build_plant
from auv_sim_node.faults import FaultCounts
from larc_bringup.lockstep_recording import LockstepRecorder
from larc_bringup.trial_inputs import latency_custom_data, load_trial_inputs, TrialSettings
from larc_common import conversions as cv
from larc_common import frames, topics
from larc_common.stamps import NS_PER_S, seconds_from_sec_nanosec, stamp_ns, stamp_sec_nanosec
from larc_common.state import VehicleState
from larc_dynamics_ctrl.config import controller_from_config
from larc_guidance.ffc_los import FfcLosGuidance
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

    """

    bag: Path | None
    steps: int
    simulated_s: float
    wall_s: float
    record_s: float
    messages: int
    saturated_steps: tuple[int, int, int]
    faults: FaultCounts | None = None

    @property
    def real_time_factor(self) -> float:
        """Return the simulated seconds per wall-clock second."""
        return self.simulated_s / self.wall_s if self.wall_s > 0.0 else math.inf


def run_trial(settings: TrialSettings,
              progress: Callable[[float, float], None] | None = None) -> TrialResult:
    """
    Fly one trial and return what it produced.

    ``progress(t, duration)`` [s] is called at every 1 % of the route's steps and at its end.

    Raises
    ------
    larc_common.params.ParameterError, larc_guidance.profile.ProfileError
        For bad parameter files or profiles (before anything is written).
    auv_sim_node.plant.PlantError
        If the vehicle leaves the model's domain (the partial bag is removed).

    """
    inputs = load_trial_inputs(settings)
    sim = inputs.sim
    trajectory = inputs.trajectory
    guidance = FfcLosGuidance(inputs.gains, trajectory.trajectory_id, inputs.profile,
                              profile_source=str(settings.profile))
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
    counts = controller.saturation_counts
    return TrialResult(bag=written, steps=steps, simulated_s=trajectory.duration,
                       wall_s=time.perf_counter() - start, record_s=record_s,
                       messages=0 if recorder is None else recorder.message_count,
                       saturated_steps=(counts[0], counts[1], counts[2]),
                       faults=None if faults is None else faults.counts)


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
    sec, nanosec = divmod(ns, NS_PER_S)
    x, y, z, theta, psi = measured.eta
    u, v, w, q, r = measured.nu
    received = cv.state_from_pose_twist(
        seconds_from_sec_nanosec(sec, nanosec), topics.FRAME_ODOM_NED,
        topics.FRAME_BASE_LINK_FSD, (x, y, z), frames.euler_zyx_to_quaternion(0.0, theta, psi),
        (u, v, w), (0.0, q, r))
    sample = trajectory.sample(min(ns * 1e-9, trajectory.duration))
    transform, velocity, acceleration = reference_fields(sample)
    dsec, dnanosec = stamp_sec_nanosec(sample.t)
    reference = sample_from_reference_fields(seconds_from_sec_nanosec(dsec, dnanosec), transform,
                                             velocity, acceleration)
    return received, reference, ns * 1e-9
