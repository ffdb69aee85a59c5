"""
A flight as one kernel: the lockstep runner's loop over the cores' own functions.

:func:`larc_bringup.lockstep_runner.run_trial` flies every step through the objects of the
stack (the plant, the noise, guidance, the controller), as the nodes do. A flight without
odometry faults or a progress callback, flying ARC or RC without a latency predictor (every
Monte Carlo flight of ARC, LARC and RC unless ``--latency-known``), takes the controller's
usual path at every step. :func:`fly` flies such a flight as one loop over the functions
those objects call (:mod:`larc_common.kernels` helpers and entries: the plant's RK4, the
disturbance, the noise, the odometry's quaternion round trip, FFC-LOS, the command filter,
the profile, the estimator, the ARC law and its bound, the clip), carrying their state from
step to step in tuples and writing each step's values into arrays; compiled
(``kernels.use('compiled')``) the whole flight runs in numba. With ``record`` it also keeps
what the bag's messages carry, which the runner writes through the same recorder.

No law has a second copy here. What this loop writes itself, as the objects do it, is the
glue between those functions: the order of the calls; the controller's checks of its usual
path, its step interval (clamped at zero) and whether the feedforward is fresh; the
estimator's start at the first sample and its skip of a step of zero length; the bound's
rate ``gamma_p dt``; and the plant's command queue. A change to that glue in
``DynamicController.step``, ``AdaptiveRobustLaw`` or ``ParameterEstimator.update`` must be
made here too: the tests fly both and compare every bit.

A step the objects would take off the usual path (an input missing, stale or not finite,
odometry going back in time, a law's non-finite command, a state leaving the model's
domain) ends the loop: :func:`fly` returns None and the caller flies the trial again
through the objects, which handle that step (and raise their errors) as always. Tested bit
for bit, and byte for byte for the bag, against the objects on both backends
(``test_kernel_flight.py``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math
from typing import Any

from auv_sim_node import disturbance as disturbance_module
from auv_sim_node import plant as plant_module
from auv_sim_node.plant import Plant
from auv_sim_node.sensor_noise import noisy, OdometryNoise
from larc_common import conversions as cv
from larc_common import kernels
from larc_dynamics_ctrl import identification
from larc_dynamics_ctrl.controller import clip_command, DynamicController
from larc_dynamics_ctrl.laws import AdaptiveRobustLaw, arc_command, bound_update
from larc_guidance import ffc_los
from larc_guidance.ffc_los import FfcLosGuidance, filter_step
from larc_guidance.profile import profile_offset, profile_rate, profile_segment
from larc_guidance.trajectory import ReferenceSample
import numpy as np

REFERENCE_COLUMNS = 9
"""Columns of :func:`reference_rows`: t, position (3), theta_d, psi_d, their rates, speed."""


@dataclass(frozen=True)
class KernelFlight:
    """
    What :func:`fly` returns of a flight flown to its end.

    Attributes
    ----------
    received
        Per step, the odometry as guidance read it: ``eta + nu``, shape (steps + 1, 10).
    feedforward
        Per step, ``eta_ILC`` guidance applied [m], shape (steps + 1, 3).
    saturated_steps
        Steps in which each actuator's command was clipped.
    recorded
        With ``record``, what the flight's messages carry besides those; else None.

    """

    received: np.ndarray
    feedforward: np.ndarray
    saturated_steps: tuple[int, int, int]
    recorded: Recorded | None = None


@dataclass(frozen=True)
class Recorded:
    """
    Per step, what a flight's messages carry besides the odometry read and the feedforward.

    Attributes
    ----------
    measured
        The odometry the simulator published: ``eta + nu``, shape (steps + 1, 10).
    guidance
        ``u_d, q_d, r_d``, their rates, the path error (3), ``theta_e``, ``psi_e``,
        ``theta_los``, ``psi_los``: shape (steps + 1, 13).
    command
        The saturated command [N, N m, N m], shape (steps + 1, 3).
    flags
        Each actuator saturated, the feedforward off (0 or 1), then the saturated steps
        so far per actuator: shape (steps + 1, 7).
    estimates
        Theta_hat and ``h_hat`` after the step (``DynamicController.estimates``), shape
        (steps + 1, 12).
    disturbance
        ``tau_d`` at the step's time [N, N m], shape (steps + 1, 5).
    newest
        The newest time the controller has seen [s], shape (steps + 1,).

    """

    measured: np.ndarray
    guidance: np.ndarray
    command: np.ndarray
    flags: np.ndarray
    estimates: np.ndarray
    disturbance: np.ndarray
    newest: np.ndarray


def supports(controller: DynamicController) -> str | None:
    """Return None when :func:`fly` can fly ``controller``, else why not (one line)."""
    law = controller.law
    if not isinstance(law, AdaptiveRobustLaw):
        return f'the {controller.controller_type.upper()} law is flown through its object'
    if law.predictor is not None:
        return 'a latency predictor is flown through its object'
    return None


def reference_rows(samples: ReferenceSample) -> np.ndarray:
    """Return a table's received references, as lanes, in the rows :func:`fly` reads."""
    p = samples.position
    return np.column_stack([samples.t, p[0], p[1], p[2], samples.theta_d, samples.psi_d,
                            samples.theta_d_rate, samples.psi_d_rate, samples.speed])


def fly(plant: Plant, noise: OdometryNoise | None, guidance: FfcLosGuidance,
        controller: DynamicController, steps: int, odometry_t: Any, step_t: Any,
        references: np.ndarray, *, record: bool = False) -> KernelFlight | None:
    """
    Fly ``steps`` steps from the objects' initial states; None if a step leaves the usual path.

    The objects must be as built (:func:`supports` ``controller``); they are not advanced,
    but ``noise`` is: its draws are taken for the whole flight. ``odometry_t`` and
    ``step_t`` [s] are, per step, the odometry's stamp as read back and the controller's
    step time (:func:`larc_bringup.lockstep_runner.as_received`); ``references`` the
    reference guidance reads at each step (:func:`reference_rows`). ``record`` keeps what
    the flight's messages need (:attr:`KernelFlight.recorded`).
    """
    reason = supports(controller)
    if reason is not None:
        raise ValueError(f'fly() cannot fly this controller: {reason}')
    if not (guidance.fresh and plant.fresh and controller.last_output is None):
        raise ValueError('fly() starts from objects as built: reset them first')
    law = controller.law
    assert isinstance(law, AdaptiveRobustLaw)
    c, limits, lag_half, lag_full = plant.kernel_terms()
    dist = plant.disturbance
    terms: tuple[Sequence[int], Sequence[float], Sequence[float], Sequence[float]]
    if dist is None:
        active, onset, terms = False, 0.0, ((0,), (0.0,), (0.0,), (0.0,))
    else:
        active, onset, terms = dist.active, float(dist.onset), dist.terms()
        if not terms[0]:
            terms = ((0,), (0.0,), (0.0,), (0.0,))
    if noise is None:
        normals, levels = np.zeros((0, 10)), (0.0, 0.0, 0.0, 0.0)
    else:
        normals = noise.normals(steps + 1)
        n = noise.levels
        levels = (float(n.position), float(n.attitude), float(n.linear_velocity),
                  float(n.angular_velocity))
    guidance_law, frequency = guidance.kernel_terms()
    profile = guidance.profile
    if profile is None:
        p_times, p_rows, uniform, p_t0, p_dt = np.zeros(2), np.zeros((2, 3)), True, 0.0, 1.0
    else:
        p_times, p_rows, uniform, p_t0, p_dt = profile.kernel_terms()
    m, wb, bg, inv_delta, k_d, h0, h_max, gamma_p, nominal = law.kernel_terms()
    estimator = law.estimator
    channels: tuple[Any, ...]
    if estimator is None:
        filters = (1.0, 1.0, 1.0, 1.0, 0.0, 0.0)
        channels = (_NO_CHANNEL, _NO_CHANNEL, _NO_CHANNEL)
    else:
        filters = estimator.kernel_terms()
        channels = tuple(channel.state() for channel in estimator.channels)
    # Floats and C-ordered arrays throughout, so that numba compiles the loop once.
    channels = tuple(_floats(channel) for channel in channels)
    limits, m, k_d, h0, h_max, nominal, c = (
        _floats(v) for v in (limits, m, k_d, h0, h_max, nominal, c))
    received = np.empty((steps + 1, 10))
    feedforward = np.empty((steps + 1, 3))
    saturated = np.zeros(3, dtype=np.int64)
    x0 = tuple(float(v) for v in plant.eta + plant.nu)
    rows = steps + 1 if record else 0  # nothing kept without record
    recorded = Recorded(
        measured=np.empty((rows, 10)), guidance=np.empty((rows, 13)),
        command=np.empty((rows, 3)), flags=np.empty((rows, 7), dtype=np.int64),
        estimates=np.empty((rows, 12)), disturbance=np.empty((rows, 5)),
        newest=np.empty(rows))
    ended = _fly(
        steps, np.asarray(plant.step_times(steps), dtype=float),
        np.asarray(odometry_t, dtype=float), np.asarray(step_t, dtype=float),
        np.ascontiguousarray(references, dtype=float),
        c, x0, limits, lag_half, lag_full, plant.dt, plant.command_delay_steps,
        active, onset, np.asarray(terms[0], dtype=np.int64), np.asarray(terms[1], dtype=float),
        np.asarray(terms[2], dtype=float), np.asarray(terms[3], dtype=float),
        noise is not None, normals, levels,
        guidance_law, frequency, profile is not None, np.asarray(p_times, dtype=float),
        np.ascontiguousarray(p_rows, dtype=float), bool(uniform), float(p_t0), float(p_dt),
        float(controller.stale_timeout), _floats(controller.known.tau_max), law.adaptive,
        m, float(wb), float(bg), float(inv_delta), k_d, h0, h_max, float(gamma_p), nominal,
        _floats(filters),
        channels[0], channels[1], channels[2], received, feedforward, saturated, record,
        *(recorded.measured, recorded.guidance, recorded.command, recorded.flags,
          recorded.estimates, recorded.disturbance, recorded.newest))
    if ended >= 0:
        return None
    return KernelFlight(received=received, feedforward=feedforward,
                        saturated_steps=(int(saturated[0]), int(saturated[1]),
                                         int(saturated[2])),
                        recorded=recorded if record else None)


def _floats(values: Any) -> Any:
    """Return ``values`` (numbers, or tuples of them) with every number a float."""
    if isinstance(values, tuple):
        return tuple(_floats(v) for v in values)
    return float(values)


_NO_CHANNEL = ((1.0, 0.0, 0.0, 1.0, 0.0, 1.0), (0.0, 0.0, 0.0), 1.0, 1.0, 1.0, 0.0,
               (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
"""A channel's state for RC, which has no estimator (never read)."""


@kernels.entry
def _fly(steps: int, times: Any, odometry_t: Any, step_t: Any, refs: Any,
         c: tuple[float, ...], x: Any, limits: tuple[float, float, float],
         lag_half: float, lag_full: float, dt: float, delay: int, d_active: bool,
         d_onset: float, d_channels: Any, d_amplitudes: Any, d_frequencies: Any,
         d_phases: Any, has_noise: bool, normals: Any,
         levels: tuple[float, float, float, float], law: ffc_los.Law, frequency: float,
         has_profile: bool, p_times: Any, p_rows: Any, p_uniform: bool, p_t0: float,
         p_dt: float, timeout: float, tau_max: tuple[float, float, float], adaptive: bool,
         m: tuple[float, float, float], wb: float, bg: float, inv_delta: float,
         k_d: tuple[float, float, float], h: tuple[float, float, float],
         h_max: tuple[float, float, float], gamma_p: float, model: tuple[float, ...],
         filters: tuple[float, float, float, float, float, float],
         ch1: Any, ch2: Any, ch3: Any, received_out: Any, feedforward_out: Any,
         saturated_out: Any, record: bool, measured_out: Any, guidance_out: Any,
         command_out: Any, flags_out: Any, estimates_out: Any, disturbance_out: Any,
         newest_out: Any) -> int:
    """
    Fly the steps, writing each step's received odometry and feedforward (a kernel).

    With ``record``, also what its messages need (:class:`Recorded`). Returns -1 when every
    step took the usual path, else the first step that did not.
    """
    sp, sa, sv, sw = levels
    a_f, m11, m55, m66, e_wb, e_bg = filters
    # The plant: its applied output and the FIFO of commands in flight (zero at first).
    applied = (0.0, 0.0, 0.0)
    queue = np.zeros((delay if delay > 0 else 1, 3))
    head = 0
    # Guidance: the command filters and the newest trial time.
    g_last = math.nan
    fu, ru, fq, rq, fr, rr = math.nan, 0.0, math.nan, 0.0, math.nan, 0.0
    # The controller and its law.
    newest = -math.inf
    t_odom = math.nan
    active = False
    t_control = math.nan
    tau = (0.0, 0.0, 0.0)
    e_sat = (0.0, 0.0, 0.0)
    started = False
    raw = xf = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    tau_f = (0.0, 0.0, 0.0)
    p1, th1 = ch1[0], ch1[1]
    p2, th2 = ch2[0], ch2[1]
    p3, th3 = ch3[0], ch3[1]
    if adaptive:
        model = (th1[0], th1[1], th1[2], th2[0], th2[1], th2[2], th3[0], th3[1], th3[2])
    for k in range(steps + 1):
        # The simulator's odometry, as guidance and the controller read it.
        eta = (x[0], x[1], x[2], x[3], x[4])
        nu = (x[5], x[6], x[7], x[8], x[9])
        if has_noise:
            eta, nu = noisy(eta, nu, normals[k], sp, sa, sv, sw)
        eta_measured = eta
        theta_r, psi_r = cv.received_attitude(eta[3], eta[4])
        eta = (eta[0], eta[1], eta[2], theta_r, psi_r)
        t_r = odometry_t[k]
        for i in range(5):
            received_out[k, i] = eta[i]
            received_out[k, 5 + i] = nu[i]
        # Guidance (FfcLosGuidance.step).
        ref = refs[k]
        ref_t = ref[0]
        if has_profile:
            segment = profile_segment(p_times, p_uniform, p_t0, p_dt, ref_t)
            eta_ilc = profile_offset(p_times, p_rows, segment, ref_t)
            eta_ilc_rate = profile_rate(p_times, p_rows, segment)
        else:
            eta_ilc = eta_ilc_rate = (0.0, 0.0, 0.0)
        feedforward_out[k, 0] = eta_ilc[0]
        feedforward_out[k, 1] = eta_ilc[1]
        feedforward_out[k, 2] = eta_ilc[2]
        command = ffc_los._ffc_los(law, eta, nu, (ref[1], ref[2], ref[3]), ref[4], ref[5],
                                   ref[6], ref[7], ref[8], eta_ilc, eta_ilc_rate)
        g_dt = ref_t - g_last if g_last == g_last else 0.0
        g_last = ref_t
        fu, ru = filter_step(fu, ru, command[0], g_dt, frequency)
        fq, rq = filter_step(fq, rq, command[1], g_dt, frequency)
        fr, rr = filter_step(fr, rr, command[2], g_dt, frequency)
        # The controller (DynamicController.set_* and step), its usual path only.
        if t_r < t_odom:
            return k
        theta, u, v, w, q, r = eta[3], nu[0], nu[1], nu[2], nu[3], nu[4]
        t_odom = t_r
        odometry_valid = math.isfinite(theta + u + v + w + q + r)
        if t_r > newest:
            newest = t_r
        setpoint_valid = math.isfinite(fu + fq + fr)
        acceleration_valid = math.isfinite(ru + rq + rr)
        t_step = step_t[k]
        if t_step > newest:
            newest = t_step
        if record:
            for i in range(5):
                measured_out[k, i] = eta_measured[i]
                measured_out[k, 5 + i] = nu[i]
            guidance_out[k, 0] = fu
            guidance_out[k, 1] = fq
            guidance_out[k, 2] = fr
            guidance_out[k, 3] = ru
            guidance_out[k, 4] = rq
            guidance_out[k, 5] = rr
            for i in range(3):
                guidance_out[k, 6 + i] = command[3][i]
            guidance_out[k, 9] = command[4]
            guidance_out[k, 10] = command[5]
            guidance_out[k, 11] = command[6]
            guidance_out[k, 12] = command[7]
        if not (odometry_valid and setpoint_valid and newest - t_odom <= timeout
                and newest - t_r <= timeout):
            return k
        if active:
            c_dt = t_odom - t_control
            if c_dt < 0.0:
                c_dt = 0.0
        else:
            c_dt = 0.0
            active = True
        t_control = t_odom
        no_feedforward = not acceleration_valid or newest - t_r > timeout
        du_d, dq_d, dr_d = (0.0, 0.0, 0.0) if no_feedforward else (ru, rq, rr)
        if adaptive:  # ParameterEstimator.update
            if not started:
                raw, xf, tau_f = identification.filters_start(e_wb, e_bg, theta, u, v, w,
                                                              q, r)
                started = True
            elif c_dt > 0.0:
                raw, xf, tau_f, o1, o2, o3 = identification._estimate(
                    a_f, m11, m55, m66, e_wb, e_bg, raw, xf, tau_f, theta, u, v, w, q, r,
                    tau[0], tau[1], tau[2], c_dt, (p1, th1, ch1[2], ch1[3], ch1[4], ch1[5],
                                                   ch1[6], ch1[7]),
                    (p2, th2, ch2[2], ch2[3], ch2[4], ch2[5], ch2[6], ch2[7]),
                    (p3, th3, ch3[2], ch3[3], ch3[4], ch3[5], ch3[6], ch3[7]))
                p1, th1 = o1[0], o1[1]
                p2, th2 = o2[0], o2[1]
                p3, th3 = o3[0], o3[1]
            model = (th1[0], th1[1], th1[2], th2[0], th2[1], th2[2], th3[0], th3[1], th3[2])
        wanted, e_sat = arc_command(model, m, wb, bg, inv_delta, k_d, h, theta, u, v, w, q,
                                    r, fu, fq, fr, du_d, dq_d, dr_d)
        if not math.isfinite(wanted[0] + wanted[1] + wanted[2]):
            return k
        c1, c2, c3, s1, s2, s3 = clip_command(wanted[0], wanted[1], wanted[2], tau_max)
        tau = (c1, c2, c3)
        if adaptive:
            h = bound_update(h, e_sat, h_max, gamma_p * c_dt, s1, s2, s3)
        if s1:
            saturated_out[0] += 1
        if s2:
            saturated_out[1] += 1
        if s3:
            saturated_out[2] += 1
        t = times[k]
        d0 = disturbance_module.disturbance_value(d_active, d_onset, d_channels,
                                                  d_amplitudes, d_frequencies, d_phases, t)
        if record:
            command_out[k, 0] = c1
            command_out[k, 1] = c2
            command_out[k, 2] = c3
            flags_out[k, 0] = 1 if s1 else 0
            flags_out[k, 1] = 1 if s2 else 0
            flags_out[k, 2] = 1 if s3 else 0
            flags_out[k, 3] = 1 if no_feedforward else 0
            for i in range(3):
                flags_out[k, 4 + i] = saturated_out[i]
            for i in range(9):
                estimates_out[k, i] = model[i]
            for i in range(3):
                estimates_out[k, 9 + i] = h[i]
            for i in range(5):
                disturbance_out[k, i] = d0[i]
            newest_out[k] = newest
        if k == steps:
            break
        # The plant (Plant.step): the command given `delay` steps ago acts over this one.
        if delay > 0:
            acting = (queue[head, 0], queue[head, 1], queue[head, 2])
            queue[head, 0] = c1
            queue[head, 1] = c2
            queue[head, 2] = c3
            head = (head + 1) % delay
        else:
            acting = tau
        d1 = disturbance_module.disturbance_value(d_active, d_onset, d_channels,
                                                  d_amplitudes, d_frequencies, d_phases,
                                                  t + 0.5 * dt)
        d2 = disturbance_module.disturbance_value(d_active, d_onset, d_channels,
                                                  d_amplitudes, d_frequencies, d_phases,
                                                  t + dt)
        new, applied, _ = plant_module._advance(c, x, limits, lag_half, lag_full, acting,
                                                applied, d0, d1, d2, dt)
        if not plant_module.in_domain(new):
            return k
        x = new
    return -1
