"""
Tuning of the PID baseline by Skogestad's SIMC rules on the nominal model.

Each velocity channel of eq. (3), linearised at the helix cruise ``nu0``, is a first-order
lag ``m e_dot = -d_lin e + tau`` with ``d_lin = d + 2 d_2 |nu0|`` and ``tau1 = m / d_lin``;
SIMC (J. Process Control 13, 2003) gives the PI controller ``K_c = m / (tau_c + theta)``,
``T_i = min(tau1, 4 (tau_c + theta))`` and no derivative action. Decision: for a fair
comparison ``K_P`` equals the ARC/RC ``K_D`` (same stiffness, same share of the sampled-data
margin), which fixes ``tau_c + theta = m / K_D``; the anti-windup uses ``T_t = T_i``.
Resulting gains and the derivative trial: doc/controller.md, section 4. The PID's latency
rating (:func:`latency_gain_limit`, :func:`pid_latency_rated`): section 8.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import math

from larc_common.frames import Vector3
from larc_dynamics_ctrl.latency import lag_coefficients
from larc_dynamics_ctrl.model import KnownModel, ParameterSet
import numpy as np

DESIGN_SPEED = 9.7 * 2.0 * math.pi / 45.0
"""Route speed of the seed's side-wall helix, eq. (22) [m/s]."""

DESIGN_YAW_RATE = 2.0 * math.pi / 45.0
"""Yaw rate of the side-wall helix, eq. (22) [rad/s]."""


@dataclass(frozen=True)
class PiTuning:
    """
    SIMC PI gains per channel (u, q, r) and the quantities behind them.

    Attributes
    ----------
    kp, ki
        Proportional [N s/m, N m s/rad] and integral [N/m, N m/rad] gains.
    integral_time
        ``T_i = K_P / K_I`` [s], also the anti-windup tracking time constant.
    linear_damping
        ``d_lin`` at the operating point [kg/s, N m s].
    time_constant
        Open-loop ``tau1 = m / d_lin`` [s].

    """

    kp: Vector3
    ki: Vector3
    integral_time: Vector3
    linear_damping: Vector3
    time_constant: Vector3


def simc_pi(known: KnownModel, parameters: ParameterSet, kp: Vector3, *,
            operating_point: Vector3 = (DESIGN_SPEED, 0.0, DESIGN_YAW_RATE)) -> PiTuning:
    """
    Return the SIMC PI gains with the proportional gains fixed at ``kp``.

    Parameters
    ----------
    known
        Inertias ``m11, m55, m66``.
    parameters : ParameterSet
        Nominal damping coefficients (the knowledge RC and ARC start from).
    kp
        Proportional gains, > 0 (the ARC/RC ``K_D``).
    operating_point
        ``(u0 [m/s], q0, r0 [rad/s])`` of the linearisation: the seed's helix.

    """
    if any(not k > 0.0 for k in kp):
        raise ValueError(f'SIMC needs positive proportional gains, got {kp!r}')
    nominal = parameters.nominal
    out: dict[str, list[float]] = {'ki': [], 'ti': [], 'd': [], 'tau1': []}
    for i, (m, k, x0) in enumerate(zip(known.inertia, kp, operating_point, strict=True)):
        d_lin = nominal[3 * i + 1] + 2.0 * nominal[3 * i + 2] * abs(x0)
        tau1 = m / d_lin
        ti = min(tau1, 4.0 * m / k)
        out['ki'].append(k / ti)
        out['ti'].append(ti)
        out['d'].append(d_lin)
        out['tau1'].append(tau1)

    def three(values: list[float]) -> Vector3:
        return (values[0], values[1], values[2])
    return PiTuning(kp=kp, ki=three(out['ki']), integral_time=three(out['ti']),
                    linear_damping=three(out['d']), time_constant=three(out['tau1']))


def _spectral_radius(inertia: float, damping: float, compensated_damping: float,
                     gain: float, integral_gain: float, dt: float, delay_steps: int,
                     actuator_time_constant: float) -> float:
    """
    Return the largest pole modulus of one velocity channel's sampled closed loop.

    Plant ``m nu_dot = -d nu + a`` with ``a`` the actuator output: the command held over each
    step ``dt``, ``delay_steps`` steps late, through the lag ``1 / (T s + 1)`` (integrated
    exactly, as the simulator does); law ``tau = (d_hat - K) nu + I``,
    ``I_k+1 = I_k - K_I dt nu_k``. States: ``nu``, the lag output, ``I``, the queue.
    """
    f, g = lag_coefficients(actuator_time_constant, dt)
    n = 3 + delay_steps
    law = np.zeros(n)
    law[0], law[2] = compensated_damping - gain, 1.0
    acting = np.zeros(n)
    if delay_steps:
        acting[3] = 1.0
    else:
        acting = law.copy()
    mean_output = (1.0 - g) * acting
    mean_output[1] += g
    a = np.zeros((n, n))
    a[0] = dt / inertia * mean_output
    a[0, 0] += 1.0 - dt * damping / inertia
    a[1] = (1.0 - f) * acting
    a[1, 1] += f
    a[2, 0] = -dt * integral_gain
    a[2, 2] = 1.0 if integral_gain else 0.0
    for i in range(delay_steps - 1):
        a[3 + i, 4 + i] = 1.0
    if delay_steps:
        a[2 + delay_steps] = law
    return float(max(abs(np.linalg.eigvals(a))))


def latency_gain_limit(inertia: float, damping: float, *, dt: float, delay_steps: int,
                       actuator_time_constant: float, compensated_damping: float = 0.0,
                       integral_time: Callable[[float], float] | None = None) -> float:
    """
    Return the velocity-feedback gain at which one channel's sampled loop becomes unstable.

    The channel is ``m nu_dot = -d nu + tau`` linearised at the design point; the command
    acts ``delay_steps`` steps of ``dt`` late, through a first-order actuator lag. ARC and RC
    add ``d_hat nu`` (``compensated_damping``, the damping the model term cancels); PID adds
    the integral ``K / T_i`` with ``T_i = integral_time(K)`` (SIMC's rule depends on ``K``).
    Without damping, lag or integral the limit is analytic: ``2 m / dt`` without delay (the
    sampled-data limit), ``m / dt`` one step late, ``0.618 m / dt`` two steps late.

    Parameters
    ----------
    inertia, damping
        ``m`` [kg or kg m^2] and the linearised damping ``d_lin`` [kg/s or N m s].
    dt
        Control period [s].
    delay_steps, actuator_time_constant
        The design latency: whole steps [-] and the lag [s].
    compensated_damping
        ``d_hat`` [kg/s or N m s] of the model term (0 for PID).
    integral_time
        ``K -> T_i`` [s] for a PI law, None for a proportional one.

    Returns
    -------
    float
        The limit [N s/m or N m s/rad], to 1e-9 relative.

    """
    def stable(gain: float) -> bool:
        ki = 0.0 if integral_time is None else gain / integral_time(gain)
        return _spectral_radius(inertia, damping, compensated_damping, gain, ki, dt,
                                delay_steps, actuator_time_constant) < 1.0

    low, high = 0.0, 4.0 * inertia / dt + 2.0 * (damping + compensated_damping)
    if stable(high):
        raise ValueError(f'no stability limit below {high!r}: check the channel model')
    while high - low > 1e-9 * high:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if stable(middle) else (low, middle)
    return low


@dataclass(frozen=True)
class PidLatencyRating:
    """
    The PID's gains rated for a loop latency, per channel (u, q, r), and the limits behind.

    Attributes
    ----------
    tuning
        SIMC gains with ``K_P = min(configured K_P, limit / gain_margin)``.
    limit
        ``K_P`` at which the PI loop with SIMC's ``T_i(K_P)`` turns unstable.
    lowered
        Per channel, whether the configured ``K_P`` exceeded ``limit / gain_margin``.

    """

    tuning: PiTuning
    limit: Vector3
    lowered: tuple[bool, bool, bool]


def pid_latency_rated(known: KnownModel, parameters: ParameterSet, kp: Vector3, *, dt: float,
                      delay_steps: int, actuator_time_constant: float, gain_margin: float,
                      operating_point: Vector3 = (DESIGN_SPEED, 0.0, DESIGN_YAW_RATE)
                      ) -> PidLatencyRating:
    """
    Return the PID's gains rated for a latency: every PI loop keeps ``gain_margin``.

    PID has no model to predict the latency away with (ARC and RC do:
    :mod:`larc_dynamics_ctrl.latency`), so its gains must respect the delayed loop's
    stability limit. Per channel, linearised at ``operating_point`` as in :func:`simc_pi`,
    ``K_P`` is lowered (never raised) to ``latency_gain_limit(..., integral_time=SIMC) /
    gain_margin`` and ``K_I`` follows by SIMC's rule. The limit scales with the inertia, so
    the small pitch and yaw inertias pay the latency.
    """
    if not gain_margin >= 1.0:
        raise ValueError(f'gain_margin must be >= 1, got {gain_margin!r}')
    nominal = parameters.nominal
    limits, rated = [], []
    for i, (m, x0) in enumerate(zip(known.inertia, operating_point, strict=True)):
        d_lin = nominal[3 * i + 1] + 2.0 * nominal[3 * i + 2] * abs(x0)
        tau1 = m / d_lin

        def integral_time(gain: float, m: float = m, tau1: float = tau1) -> float:
            return min(tau1, 4.0 * m / gain)  # SIMC, as simc_pi
        limit = latency_gain_limit(m, d_lin, dt=dt, delay_steps=delay_steps,
                                   actuator_time_constant=actuator_time_constant,
                                   integral_time=integral_time)
        limits.append(limit)
        rated.append(min(kp[i], limit / gain_margin))

    def three(values: list[float]) -> Vector3:
        return (values[0], values[1], values[2])
    return PidLatencyRating(
        tuning=simc_pi(known, parameters, three(rated), operating_point=operating_point),
        limit=three(limits),
        lowered=(rated[0] < kp[0], rated[1] < kp[1], rated[2] < kp[2]))
