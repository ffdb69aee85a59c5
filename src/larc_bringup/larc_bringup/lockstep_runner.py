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
(:class:`TrialCollector`), so a campaign learns without bags on disk. The references are
functions of the route and the stamp alone, computed once per process for all the flights on
one route (:class:`RouteReferences`). With the compiled kernels a trial without odometry
faults or a progress callback, of ARC or RC without a latency predictor, flies as one kernel
(:mod:`larc_bringup.kernel_flight`), with the same numbers and bag.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Callable, Sequence
from dataclasses import dataclass
import math
from pathlib import Path
import time
from typing import Any

from auv_sim_node.command_hold import ZERO_COMMAND
from auv_sim_node.config import build_faults, build_noise, build_plant
from auv_sim_node.faults import FaultCounts
from ilc_learner.trial import Trial, trial_from_arrays
from larc_bringup import kernel_flight
from larc_bringup.lockstep_recording import LockstepRecorder
from larc_bringup.trial_inputs import (
    describe_profile,
    latency_custom_data,
    load_trial_inputs,
    TrialSettings,
)
from larc_common import conversions as cv
from larc_common import kernels
from larc_common.lanes import LANES, SCALAR
from larc_common.stamps import NS_PER_S, seconds_from_sec_nanosec, stamp_ns, stamp_sec_nanosec
from larc_common.state import Eta, Nu, VehicleState, WrenchCommand
from larc_dynamics_ctrl.config import controller_from_config
from larc_dynamics_ctrl.controller import (
    active_status,
    ControlOutput,
    diagnostic_values,
    DynamicController,
)
from larc_guidance.ffc_los import FfcLosGuidance, GuidanceOutput
from larc_guidance.messages import (
    reference_fields,
    ReferenceFields,
    sample_from_reference_fields,
)
from larc_guidance.trajectory import (
    concatenate_samples,
    full_samples,
    ReferenceSample,
    stack_samples,
    take_samples,
    Trajectory,
    unstack_samples,
)
import numpy as np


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
    loop
        What flew it: ``kernel`` (:mod:`larc_bringup.kernel_flight`) or ``objects`` (also
        when the kernel left its usual path and the objects flew the trial again).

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
    loop: str = 'objects'

    @property
    def real_time_factor(self) -> float:
        """Return the simulated seconds per wall-clock second."""
        return self.simulated_s / self.wall_s if self.wall_s > 0.0 else math.inf


LOOPS = ('auto', 'objects', 'kernel')
"""What :func:`run_trial` flies a trial with (its ``loop``)."""


def run_trial(settings: TrialSettings,
              progress: Callable[[float, float], None] | None = None, *,
              collect: bool = False, loop: str = 'auto') -> TrialResult:
    """
    Fly one trial and return what it produced.

    ``progress(t, duration)`` [s] is called at every 1 % of the route's steps and at its end.
    ``collect`` keeps the trial the learner would read from the bag (``TrialResult.trial``),
    with a bag or without one (``settings.bag`` None: nothing is written).

    ``loop``: ``auto`` flies a trial without faults or ``progress`` whose controller
    :func:`larc_bringup.kernel_flight.supports` as one kernel when the kernels are compiled
    (the same numbers and bag; a 600 s flight 0.13 s instead of 2.1 s), any other through
    the objects; ``objects`` flies every trial through the objects; ``kernel`` flies such a
    trial as the kernel on either backend and refuses (ValueError, before anything is
    written) any other. ``TrialResult.loop`` says which flew it.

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
    if loop not in LOOPS:
        choices = ', '.join(LOOPS)
        raise ValueError(f'unknown loop {loop!r}: use one of {choices}')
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
    # Which loop flies it, decided before anything is written.
    why_not = kernel_flight.supports(controller)
    if why_not is None and faults is not None:
        why_not = 'odometry faults are flown through the objects'
    if why_not is None and progress is not None:
        why_not = "a progress callback is called from the objects' loop"
    if loop == 'kernel' and why_not is not None:
        raise ValueError(f'loop=kernel: {why_not}; fly it with loop=auto or objects')
    # Interpreted, the kernel's loop costs more than the objects' (arrays read element by
    # element): auto takes it only compiled.
    use_kernel = why_not is None and (
        loop == 'kernel' or (loop == 'auto' and kernels.backend() == 'compiled'))
    command = ZERO_COMMAND  # the simulator's hold, before the first command
    dt = sim.dt
    steps = round(trajectory.duration / dt)
    start = time.perf_counter()
    # Before the recorder opens its bag: nothing is written if the route cannot be sampled.
    references = route_references(trajectory)
    # stamp_ns of every step's time, on lanes (the same rounding, half to even).
    times = plant.step_times(steps)
    ns = LANES.round(np.array(times) * NS_PER_S)
    stamps: list[int] = ns.tolist()
    references.prepare(stamps)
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
    collector = TrialCollector(references) if collect else None
    if use_kernel:
        odometry_t: np.ndarray = seconds_from_sec_nanosec(  # type: ignore[assignment]
            ns // NS_PER_S, ns % NS_PER_S, LANES)
        received_lanes = references.received_lanes(stamps)
        try:
            flown = kernel_flight.fly(
                plant, noise, guidance, controller, steps, odometry_t, ns * 1e-9,
                kernel_flight.reference_rows(received_lanes), record=recorder is not None)
        except BaseException:
            if recorder is not None:
                recorder.abort()
            raise
        if flown is not None:
            written = None
            if recorder is not None:
                t_rec = time.perf_counter()
                try:
                    _record_kernel_flight(recorder, flown, times, odometry_t.tolist(),
                                          received_lanes, controller)
                except BaseException:
                    recorder.abort()
                    raise
                written = recorder.close()
                record_s = time.perf_counter() - t_rec
            trial = None
            if collect:
                source = IN_MEMORY_SOURCE if settings.bag is None else str(settings.bag)
                trial = trial_from_arrays(
                    ns, flown.received, ns, references.recorded_lanes(stamps),
                    list(zip(stamps, map(tuple, flown.feedforward.tolist()), strict=True)),
                    source=source, duration=trajectory.duration)
            return TrialResult(bag=written, steps=steps, simulated_s=trajectory.duration,
                               wall_s=time.perf_counter() - start, record_s=record_s,
                               messages=0 if recorder is None else recorder.message_count,
                               saturated_steps=flown.saturated_steps, trial=trial,
                               loop='kernel')
        # A step off the usual path: the objects fly the trial from its start, and handle
        # that step as always (the noise drawn again from its seed).
        noise = build_noise(sim)
    report_every = max(1, steps // 100)
    try:
        for k in range(steps + 1):
            t = plant.t
            truth = plant.state()
            measured = truth if noise is None else noise.apply(truth)
            # What the graph's nodes read from their messages, so that both executors fly
            # the same numbers (see as_received); the reference from the route's table.
            received, reference, t_step = references.as_received(measured)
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
                collector.record_step(stamp_ns(t), published, g, measured, received)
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


def _record_kernel_flight(recorder: LockstepRecorder, flown: kernel_flight.KernelFlight,
                          times: Sequence[float], odometry_t: Sequence[float],
                          references: ReferenceSample, controller: DynamicController) -> None:
    """
    Write a flight flown as one kernel, step by step, as the objects' loop writes it.

    ``references``: the references guidance read at the steps, as lanes; their messages'
    fields are computed on the lanes at once (:mod:`larc_common.lanes`: the same bits).
    """
    recorded = flown.recorded
    assert recorded is not None
    status = _StatusAt(controller, recorded, odometry_t)
    # Column by column: a list per column, not one per step, keeps the garbage collector
    # from walking 60 000 new lists (it doubled the cost of the conversion).
    columns = [np.ascontiguousarray(array.T).tolist() for array in (
        recorded.measured, recorded.guidance, flown.feedforward, recorded.command,
        recorded.flags[:, :4], recorded.disturbance)]
    count = len(times)
    transform, velocity, acceleration = (
        zip(*(np.broadcast_to(c, (count,)).tolist() for c in field), strict=True)
        for field in reference_fields(references, LANES))
    fields = map(ReferenceFields, transform, velocity, acceleration,
                 np.broadcast_to(references.t, (count,)).tolist())
    rows = zip(times, fields, odometry_t, *(column for array in columns for column in array),
               strict=True)
    for k, (t, reference, t_odom, x, y, z, theta, psi, u, v, w, q, r, u_d, q_d, r_d, du_d, dq_d,
            dr_d, e_x, e_y, e_z, theta_e, psi_e, theta_los, psi_los, f_x, f_y, f_z, c1, c2,
            c3, s1, s2, s3, no_feedforward, d_u, d_v, d_w, d_q, d_r) in enumerate(rows):
        saturated = (s1 == 1, s2 == 1, s3 == 1)
        level, message = active_status(*saturated, no_feedforward == 1)
        command = WrenchCommand(c1, c2, c3)
        status.at(k, command)
        recorder.record_step(
            t, (VehicleState(t, (x, y, z, theta, psi), (u, v, w, q, r)),),
            reference,
            GuidanceOutput(t_odom, u_d, q_d, r_d, du_d, dq_d, dr_d, (e_x, e_y, e_z),
                           (f_x, f_y, f_z), theta_e, psi_e, theta_los, psi_los),
            ControlOutput(t_odom, command, saturated, True, level, message),
            (d_u, d_v, d_w, d_q, d_r), status)


class _StatusAt:
    """The controller's status after one step of a flight flown as one kernel."""

    def __init__(self, controller: DynamicController, recorded: kernel_flight.Recorded,
                 odometry_t: Sequence[float]) -> None:
        self._controller = controller
        self._recorded = recorded
        self._odometry_t = odometry_t
        self._k = 0
        self._command = ZERO_COMMAND

    def at(self, k: int, command: WrenchCommand) -> None:
        """Stand for the status after step ``k``, whose command was ``command``."""
        self._k, self._command = k, command

    def estimates(self) -> tuple[float, ...]:
        """Return :meth:`DynamicController.estimates` after the step."""
        return tuple(self._recorded.estimates[self._k].tolist())

    def diagnostic_values(self, t: float) -> list[tuple[str, str]]:
        """Return :meth:`DynamicController.diagnostic_values` after the step, at ``t``."""
        recorded, k, controller = self._recorded, self._k, self._controller
        # The usual path: every input stamped with the step's odometry, no zero wrench, no
        # reset.
        t_input = self._odometry_t[k]
        return diagnostic_values(
            controller.controller_type, max(float(recorded.newest[k]), t), t_input, t_input,
            t_input, controller.stale_timeout, recorded.flags[k, 4:7].tolist(), 0, 0,
            self._command)


IN_MEMORY_SOURCE = 'the in-memory trial (no bag)'
"""How a trial collected without a bag names itself (``Trial.source``, the learner's errors)."""


class TrialCollector:
    """
    The trial :func:`ilc_learner.trial.read_trial` would read from a run's bag, in memory.

    Each step hands it what the recorder writes of ``auv/odometry``, ``auv/reference`` and
    ``auv/guidance/feedforward``, taken through the round trips of their messages as the
    reader decodes them (header stamps in integer ns, the attitude as a quaternion, the
    reference's fields, :func:`as_received`); :meth:`trial` pairs them with the reader's own
    code (:func:`ilc_learner.trial.trial_from_arrays`, which the reader calls on what it
    decodes), so both trials are equal bit for bit, odometry faults included.

    The references are the route's: it keeps their stamps and takes the samples from the
    route's table (:meth:`RouteReferences.recorded_lanes`) when it builds the trial,
    computed once for every flight on the route.
    """

    def __init__(self, references: RouteReferences) -> None:
        self._route = references
        self._odometry: list[tuple[int, float, Eta, Nu]] = []
        self._reference_stamps: list[int] = []
        self._feedforward: list[tuple[int, tuple[float, ...]]] = []

    def record_step(self, stamp: int, published: Sequence[VehicleState],
                    guidance: GuidanceOutput | None, measured: VehicleState,
                    received: VehicleState) -> None:
        """
        Keep the step stamped ``stamp`` [ns], as :meth:`LockstepRecorder.record_step` records it.

        ``published`` is the odometry the simulator published this step and ``measured``
        the odometry of the step's time, whose message reads as ``received``
        (:func:`as_received`), reused when it is published; ``guidance`` is the guidance
        step or None. The step's reference is the route's at ``stamp``.
        """
        # The plant raises before a state turns non-finite, so no message is a NaN one.
        if len(published) == 1 and published[0] is measured:
            self._odometry.append((stamp, received.t, received.eta, received.nu))
        else:
            for state in published:
                read = received if state is measured else received_odometry(state)
                self._odometry.append((stamp_ns(state.t), read.t, read.eta, read.nu))
        self._reference_stamps.append(stamp)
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
        odometry = self._odometry
        stamps = np.array([entry[0] for entry in odometry], dtype=np.int64)
        states = np.array([(*entry[2], *entry[3]) for entry in odometry], dtype=float)
        references = self._route.recorded_lanes(self._reference_stamps)
        return trial_from_arrays(
            stamps, states, np.array(self._reference_stamps, dtype=np.int64), references,
            self._feedforward, source=source, duration=duration)


def as_received(measured: VehicleState, trajectory: Trajectory
                ) -> tuple[VehicleState, ReferenceSample, float]:
    """
    Return the odometry, reference and step time the graph's nodes would work with.

    In the graph every value crosses a message: stamps are integer nanoseconds (read back
    as ``sec + nanosec * 1e-9``, or as ``ns * 1e-9`` by the trajectory publisher's clock and
    the controller's step), attitudes are quaternions. Taking the same round trips here keeps
    the runner's trajectory bit-identical to the lockstep graph's (``doc/embedded.md``).
    :meth:`RouteReferences.as_received` returns the same, its reference from the table.
    """
    ns = stamp_ns(measured.t)
    return received_odometry(measured), reference_at(trajectory, ns), ns * 1e-9


def reference_at(trajectory: Trajectory, ns: int) -> ReferenceSample:
    """
    Return the reference guidance reads at ROS time ``ns`` [ns], the trial time's in lockstep.

    The trajectory publisher samples its clock ``ns * 1e-9`` [s] (held at the route's end)
    and publishes the sample; guidance reads it back (:func:`received_reference`).
    """
    return received_reference(trajectory.sample(min(ns * 1e-9, trajectory.duration)))


class RouteReferences:
    """
    One route's references by stamp, as guidance receives them and as the learner reads them.

    Every flight on a route samples the same reference at the same stamps and takes it
    through the same message round trips, so the values are functions of the route and the
    stamp alone; a campaign flies ARC, LARC k = 1..K, RC and PID on one route and computes
    them once (:func:`route_references`). A flight first hands the table its stamps
    (:meth:`prepare`), whose samples and round trips are computed all at once on arrays of
    them (:mod:`larc_common.lanes`: the same code as for one sample, the same bits); a stamp
    asked for without that is prepared alone. Either way a table serves bit for bit what the
    uncached round trips (:func:`reference_at`, :func:`received_reference`) give.

    Memory: the received references are kept as arrays (6 MB for a 600 s route at
    dt = 0.01 s), and as samples, about 0.9 kB each (53 MB), once a flight through the
    objects asks for one (:meth:`received`); the recorded ones, which only a trial's build
    reads (:meth:`recorded_lanes`), as arrays, 6 MB.
    """

    def __init__(self, trajectory: Trajectory) -> None:
        self.key = route_key(trajectory)
        self._trajectory = trajectory
        self._received: dict[int, ReferenceSample] = {}
        self._row: dict[int, int] = {}  # stamp -> its row in the blocks' lanes, end to end
        self._blocks: list[ReferenceSample] = []  # received, one per prepare(), as lanes
        self._block_stamps: list[list[int]] = []  # the stamps of each block, in its order
        self._starts: list[int] = []  # the first row of each block
        self._recorded: list[ReferenceSample | None] = []  # each block's, once asked for

    def __len__(self) -> int:
        """Return the stamps whose references are kept."""
        return len(self._row)

    def prepare(self, stamps: Sequence[int]) -> None:
        """Compute the references of ``stamps`` [ns] not yet kept, all at once."""
        row = self._row
        missing = sorted({ns for ns in stamps if ns not in row})
        if not missing:
            return
        trajectory = self._trajectory
        if len(missing) < _FEW:
            samples = [reference_at(trajectory, ns) for ns in missing]
            lanes = stack_samples(samples)
            self._received.update(zip(missing, samples, strict=True))
        else:
            # min(ns * 1e-9, duration), reference_at's trial time, for every stamp at once.
            times = np.minimum(np.array(missing, dtype=np.int64) * 1e-9, trajectory.duration)
            lanes = full_samples(received_reference(trajectory.sample(times, LANES), LANES),
                                 len(missing))
            # Its samples are made when a flight first asks for one (received()): a flight
            # as one kernel reads the lanes only (received_lanes()).
        first = len(row)
        row.update((ns, first + k) for k, ns in enumerate(missing))
        self._blocks.append(lanes)
        self._block_stamps.append(missing)
        self._starts.append(first)
        self._recorded.append(None)

    def received(self, ns: int) -> ReferenceSample:
        """Return the reference guidance reads at ROS time ``ns`` (:func:`reference_at`)."""
        sample = self._received.get(ns)
        if sample is None:
            row = self._row.get(ns)
            if row is None:
                self.prepare((ns,))
            else:  # the samples of its block, all at once
                block = bisect_right(self._starts, row) - 1
                stamps = self._block_stamps[block]
                self._received.update(zip(stamps, unstack_samples(self._blocks[block],
                                                                  len(stamps)),
                                          strict=True))
            sample = self._received[ns]
        return sample

    def recorded_lanes(self, stamps: Sequence[int]) -> ReferenceSample:
        """
        Return the references of ``stamps`` [ns] as the learner decodes them, as lanes.

        The recorder writes the received reference's fields (:meth:`received`) and the
        reader reads them back: a second round trip, not the first one's value (the
        quaternion's normalisation moves the last bits of about half the samples).
        """
        return self._lanes(stamps, self._recorded_block)

    def received_lanes(self, stamps: Sequence[int]) -> ReferenceSample:
        """Return the references guidance reads at ``stamps`` [ns] (:meth:`received`), as lanes."""
        return self._lanes(stamps, self._blocks.__getitem__)

    def _lanes(self, stamps: Sequence[int], block_lanes: Callable[[int], ReferenceSample]
               ) -> ReferenceSample:
        self.prepare(stamps)
        if not stamps:  # no lanes: every field an empty array
            return full_samples(self._trajectory.sample(0.0), 0)
        row = self._row
        rows = np.array([row[ns] for ns in stamps], dtype=np.intp)
        starts = self._starts
        first = bisect_right(starts, int(rows.min())) - 1
        last = bisect_right(starts, int(rows.max())) - 1
        blocks = [block_lanes(b) for b in range(first, last + 1)]
        lanes = blocks[0] if len(blocks) == 1 else concatenate_samples(blocks)
        return take_samples(lanes, rows - starts[first])

    def _recorded_block(self, block: int) -> ReferenceSample:
        """Return the recorded references of one block of :meth:`prepare`, as lanes."""
        recorded = self._recorded[block]
        if recorded is None:
            received = self._blocks[block]
            count = len(received.t)  # type: ignore[arg-type]
            if count < _FEW:
                recorded = stack_samples([received_reference(sample) for sample in
                                          unstack_samples(received, count)])
            else:
                recorded = full_samples(received_reference(received, LANES), count)
            self._recorded[block] = recorded
        return recorded

    def recorded(self, ns: int) -> ReferenceSample:
        """Return the reference of ``ns`` as the learner decodes it (:meth:`recorded_lanes`)."""
        return unstack_samples(self.recorded_lanes((ns,)), 1)[0]

    def as_received(self, measured: VehicleState
                    ) -> tuple[VehicleState, ReferenceSample, float]:
        """Return :func:`as_received` of ``measured`` on this route, bit for bit."""
        ns = stamp_ns(measured.t)
        return received_odometry(measured), self.received(ns), ns * 1e-9


_FEW = 64
"""Below this many stamps at once, one at a time costs less than NumPy's overhead."""


def route_key(trajectory: Trajectory) -> tuple[str, str, float]:
    """
    Return what identifies a route's references: its kind, ``trajectory_id`` and duration [s].

    ``trajectory_id`` hashes the whole definition (kind, geometry, waypoints, smoothing), so
    two routes with one key sample the same reference at every trial time.
    """
    return type(trajectory).__qualname__, trajectory.trajectory_id, trajectory.duration


_ROUTE_REFERENCES: RouteReferences | None = None


def route_references(trajectory: Trajectory) -> RouteReferences:
    """
    Return this process's table of ``trajectory``'s references, a new one for a new route.

    One route is kept at a time: a trial on another route replaces the table, so a campaign
    (its trials one route after another) holds at most one route's references. A trial keeps
    the table it started with, so replacing it never changes a trial in flight.
    """
    global _ROUTE_REFERENCES
    table = _ROUTE_REFERENCES
    if table is None or table.key != route_key(trajectory):
        table = _ROUTE_REFERENCES = RouteReferences(trajectory)
    return table


def forget_route_references() -> None:
    """Drop this process's table of references (its memory; the next trial fills a new one)."""
    global _ROUTE_REFERENCES
    _ROUTE_REFERENCES = None


def received_odometry(measured: VehicleState) -> VehicleState:
    """
    Return ``measured`` as read from its ``auv/odometry`` message (stamp, quaternion).

    :func:`larc_common.conversions.state_from_pose_twist` of the message's fields, whose
    frames are the stack's own: the stamp's seconds and the attitude's quaternion round
    trip (:func:`_received_attitude`); positions and velocities cross unchanged.
    """
    sec, nanosec = divmod(stamp_ns(measured.t), NS_PER_S)
    x, y, z, theta, psi = measured.eta
    theta, psi = _received_attitude(theta, psi)
    return VehicleState(seconds_from_sec_nanosec(sec, nanosec), (x, y, z, theta, psi),
                        measured.nu)


@kernels.entry
def _received_attitude(theta: float, psi: float) -> tuple[float, float]:
    """Return the pitch and yaw [rad] guidance reads from the odometry's quaternion."""
    return cv.received_attitude(theta, psi)


def received_reference(sample: ReferenceSample, xp: Any = SCALAR) -> ReferenceSample:
    """
    Return ``sample`` as read from its ``auv/reference`` message (fields, trial time).

    ``xp``: a sample of floats, or of arrays of lanes (:mod:`larc_common.lanes`).
    """
    transform, velocity, acceleration = reference_fields(sample, xp)
    dsec, dnanosec = stamp_sec_nanosec(sample.t, xp)
    return sample_from_reference_fields(seconds_from_sec_nanosec(dsec, dnanosec, xp),
                                        transform, velocity, acceleration, xp)
