"""
Velocity-tracking laws of the inner loop: ARC (seed eqs. (11)-(14)), RC and PID.

Each law maps the measured state and the setpoint to an unsaturated command [N, N m, N m];
:class:`~larc_dynamics_ctrl.controller.DynamicController` saturates it and hands the applied
command back through :meth:`VelocityLaw.applied`, so the identifier, the bound estimate and
the integrators see what really acted on the vehicle. Errors are ``e_v = nu - nu_d``.

Decisions (reasoning and measurements: doc/controller.md, sections 3 and 4): the signs of
eqs. (12)-(18) are the ones that make (18) follow from (9), (11) and (12); RC holds
``h_hat = h_max``, the known bound ``h`` of eq. (14), not ARC's starting value (test_laws.py).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Protocol

from larc_common import kernels
from larc_common.frames import Vector3
from larc_dynamics_ctrl.identification import ParameterEstimator, RlsSettings
from larc_dynamics_ctrl.latency import LatencyPredictor
from larc_dynamics_ctrl.model import KnownModel, PARAMETER_NAMES, ParameterSet


def sampled_data_gain_limit(inertia: float, dt: float) -> float:
    """
    Return the largest velocity-feedback gain that keeps a sampled channel stable.

    For ``m nu_dot = tau`` with ``tau = -K nu`` held over each step ``dt``, the closed-loop
    pole is ``1 - K dt / m``; it leaves the unit circle at ``K = 2 m / dt``. With the
    damping compensated by the model term this is the limit; plant damping adds margin.
    The configuration refuses ``K_D + h_max / delta`` (ARC, RC) or ``K_P`` (PID) at or above it.

    Parameters
    ----------
    inertia
        ``m_ii`` [kg or kg m^2].
    dt
        Control period [s].

    Returns
    -------
    float
        ``2 m / dt`` [N s/m or N m s/rad].

    """
    return 2.0 * inertia / dt


class VelocityLaw(Protocol):
    """What the controller needs from a law."""

    estimate_names: tuple[str, ...]
    """Names of :meth:`estimates` (empty for a law without estimates)."""

    def reset(self) -> None:
        """Return to the initial state (estimates, integrators, filters)."""

    def restart(self) -> None:
        """Restart the filters after a gap in the data; keep estimates and integrators."""

    def compute(self, dt: float, theta: float, u: float, v: float, w: float, q: float,
                r: float, u_d: float, q_d: float, r_d: float, du_d: float, dq_d: float,
                dr_d: float) -> Vector3:
        """
        Return the unsaturated command (N, N m, N m) for the state at the step's end.

        ``dt`` is the time since the previous call [s] (0 on the first call after a reset
        or restart); ``theta`` the pitch [rad]; ``u..r`` the body velocity [m/s, rad/s];
        ``u_d, q_d, r_d`` the setpoint [m/s, rad/s] and ``du_d, dq_d, dr_d`` its time
        derivative [m/s^2, rad/s^2].
        """

    def applied(self, tau1: float, tau2: float, tau3: float, sat1: bool, sat2: bool,
                sat3: bool) -> None:
        """Take the command that will act until the next step, after saturation."""

    def estimates(self) -> tuple[float, ...]:
        """Return the current values of :attr:`estimate_names`."""


@dataclass(frozen=True)
class RobustSettings:
    """
    Gains of the ARC/RC feedback, eqs. (13)-(14a).

    ``k_d``, ``delta`` and ``gamma_p`` default to the seed's Sec. 4; the seed gives no ``h``:
    why these bounds, doc/controller.md, section 3.

    Attributes
    ----------
    k_d
        ``K_D`` per channel: [N s/m], [N m s/rad], [N m s/rad].
    delta
        Boundary-layer thickness of the saturation, in the unit of each error [m/s, rad/s].
    gamma_p
        Adaptation gain of the bound estimate of eq. (14a) [N/m in surge, N m/rad in
        pitch and yaw].
    h_initial
        ARC's ``h_hat(0)`` per channel [N, N m, N m].
    h_max
        The known bound ``h`` of eq. (14) per channel [N, N m, N m]: the cap of ARC's
        ``h_hat`` and RC's fixed bound.

    """

    k_d: Vector3 = (2.5, 8.0, 7.5)
    delta: float = 0.05
    gamma_p: float = 0.5
    h_initial: Vector3 = (2.0, 0.025, 0.025)
    h_max: Vector3 = (8.0, 0.05, 0.05)

    def __post_init__(self) -> None:
        for name in ('k_d', 'h_initial', 'h_max'):
            if any(not (math.isfinite(x) and x >= 0.0) for x in getattr(self, name)):
                raise ValueError(f'{name} must be three non-negative numbers, got '
                                 f'{getattr(self, name)!r}')
        if any(h0 > hm for h0, hm in zip(self.h_initial, self.h_max, strict=True)):
            raise ValueError(f'h_initial {self.h_initial!r} must not exceed h_max '
                             f'{self.h_max!r}')
        if not (math.isfinite(self.delta) and self.delta > 0.0):
            raise ValueError(f'delta must be positive, got {self.delta!r}')
        if not (math.isfinite(self.gamma_p) and self.gamma_p >= 0.0):
            raise ValueError(f'gamma_p must be non-negative, got {self.gamma_p!r}')


class AdaptiveRobustLaw:
    """
    ARC of eqs. (11)-(14a) with RLS, or RC when ``adaptive`` is false.

    ::

        tau   = tau_a + tau_s                                                  (11)
        tau_a = M nu_d_dot - Phi(nu, eta2) Theta_hat - g0(eta2)                 (12)
        tau_s = -K_D e_v + tau_s2,   tau_s2 = -h_hat sat(e_v / delta)           (13)
        h_hat_dot = gamma_p e_v sat(e_v / delta),   h_hat in [0, h_max]         (14a)

    The saturation keeps ``|tau_s2| <= h_hat`` (eq. (14)) and is continuous, so it does not
    chatter. (14a), the bound adaptation the seed names but does not print, cancels
    ``tau_s2`` in the derivative of ``V + h_tilde^2 / (2 gamma_p)`` and stops while its
    channel saturates. RC: ``Theta_hat`` = nominal and ``h_hat = h_max``, fixed (seed Sec. 4).

    Parameters
    ----------
    known
        Inertias, hydrostatics and limits.
    parameters : ParameterSet
        Nominal Theta (the initial estimate of ARC, the fixed model of RC) and its bounds.
    robust
        ``K_D``, ``delta``, ``gamma_p`` and ``h_max``.
    rls
        Identifier settings; unused by RC.
    adaptive
        True for ARC, False for RC.
    predictor
        The loop latency's compensation (doc/controller.md, section 8), None for none: the
        law then flies the predicted state towards the setpoint of the time its command
        acts, and the identifier regresses on the actuator output that acted.

    """

    estimate_names: tuple[str, ...] = (*PARAMETER_NAMES, 'h_u', 'h_q', 'h_r')

    def __init__(self, known: KnownModel, parameters: ParameterSet, robust: RobustSettings,
                 rls: RlsSettings, *, adaptive: bool = True,
                 predictor: LatencyPredictor | None = None) -> None:
        self.known = known
        self.predictor = predictor
        self._horizon = 0.0 if predictor is None else \
            predictor.latency.command_delay_steps * predictor.dt
        self.robust = robust
        self.adaptive = adaptive
        self.estimator = ParameterEstimator(known, parameters, rls) if adaptive else None
        self._nominal = parameters.nominal
        self._m = known.inertia
        self._wb = known.weight - known.buoyancy
        self._bg = known.restoring_moment
        self._inv_delta = 1.0 / robust.delta
        self.reset()

    def reset(self) -> None:
        """Return to the nominal model, ``P(0)`` and ``h_hat(0)`` (RC: ``h_max``)."""
        if self.estimator is not None:
            self.estimator.reset()
        if self.predictor is not None:
            self.predictor.reset()
        self._h = self.robust.h_initial if self.adaptive else self.robust.h_max
        self._tau: Vector3 = (0.0, 0.0, 0.0)
        self._e_sat: Vector3 = (0.0, 0.0, 0.0)
        self._dt = 0.0

    def restart(self) -> None:
        """Restart the identifier's filters at the next sample."""
        if self.estimator is not None:
            self.estimator.restart()
        if self.predictor is not None:
            self.predictor.restart()
        self._e_sat = (0.0, 0.0, 0.0)

    def kernel_terms(self) -> tuple[Vector3, float, float, float, Vector3, Vector3, Vector3,
                                    float, tuple[float, ...]]:
        """
        Return the constants :func:`arc_command` and :func:`bound_update` take.

        The inertias, ``W - B``, ``B z_g``, ``1 / delta``, ``K_D``, ``h_hat(0)`` (RC:
        ``h_max``), ``h_max``, ``gamma_p`` and the nominal Theta.
        """
        robust = self.robust
        h0 = robust.h_initial if self.adaptive else robust.h_max
        return (self._m, self._wb, self._bg, self._inv_delta, robust.k_d, h0, robust.h_max,
                robust.gamma_p, self._nominal)

    @property
    def h_hat(self) -> Vector3:
        """Return the uncertainty bound estimates (N, N m, N m)."""
        return self._h

    def compute(self, dt: float, theta: float, u: float, v: float, w: float, q: float,
                r: float, u_d: float, q_d: float, r_d: float, du_d: float, dq_d: float,
                dr_d: float) -> Vector3:
        """Return ``tau_a + tau_s`` of eqs. (11)-(13), unsaturated (N, N m, N m)."""
        estimator = self.estimator
        predictor = self.predictor
        if estimator is not None:
            t1, t2, t3 = self._tau if predictor is None else predictor.acted
            estimator.update(dt, theta, u, v, w, q, r, t1, t2, t3)
            model = estimator.theta
        else:
            model = self._nominal
        if predictor is not None:
            # Fly the state the command will meet, towards the setpoint of that time.
            theta, u, q, r = predictor.predict(theta, u, v, w, q, r, model)
            horizon = self._horizon
            u_d, q_d, r_d = u_d + horizon * du_d, q_d + horizon * dq_d, r_d + horizon * dr_d
        tau, self._e_sat = arc_command(model, self._m, self._wb, self._bg, self._inv_delta,
                                       self.robust.k_d, self._h, theta, u, v, w, q, r, u_d,
                                       q_d, r_d, du_d, dq_d, dr_d)
        self._dt = dt
        return tau

    def applied(self, tau1: float, tau2: float, tau3: float, sat1: bool, sat2: bool,
                sat3: bool) -> None:
        """Store the applied command for the identifier; integrate eq. (14a)."""
        self._tau = (tau1, tau2, tau3)
        if self.predictor is not None:
            self.predictor.push(tau1, tau2, tau3)
        if self.estimator is None:
            return
        self._h = bound_update(self._h, self._e_sat, self.robust.h_max,
                               self.robust.gamma_p * self._dt, sat1, sat2, sat3)

    def estimates(self) -> tuple[float, ...]:
        """Theta_hat (nine values) followed by ``h_hat`` (three)."""
        theta = self._nominal if self.estimator is None else self.estimator.theta
        return theta + self._h


@kernels.helper
def arc_command(model: tuple[float, ...], m: Vector3, wb: float, bg: float, inv_delta: float,
                k_d: Vector3, h: Vector3, theta: float, u: float, v: float, w: float,
                q: float, r: float, u_d: float, q_d: float, r_d: float, du_d: float,
                dq_d: float, dr_d: float) -> tuple[Vector3, Vector3]:
    """
    Return ``tau_a + tau_s`` of eqs. (11)-(13), unsaturated, and ``e_v sat(e_v / delta)``.

    ``model``: Theta_hat; ``m``: the inertias; ``wb``, ``bg``: ``W - B`` and ``B z_g``;
    ``h``: ``h_hat``. The second value is what eq. (14a) integrates (:func:`bound_update`).
    """
    c_u, d_u, d_uu, c_q, d_q, d_qq, c_r, d_r, d_rr = model
    m11, m55, m66 = m
    sin_theta = math.sin(theta)
    # tau_a = M nu_d_dot - Phi Theta_hat - g0, eq. (12)
    a1 = m11 * du_d - c_u * (v * r - w * q) + (d_u + d_uu * abs(u)) * u + wb * sin_theta
    a2 = m55 * dq_d - c_q * u * w + (d_q + d_qq * abs(q)) * q + bg * sin_theta
    a3 = m66 * dr_d + c_r * u * v + (d_r + d_rr * abs(r)) * r
    e1, e2, e3 = u - u_d, q - q_d, r - r_d
    # sat(e / delta) = min(max(e / delta, -1), 1), written out (no builtin calls).
    s1, s2, s3 = e1 * inv_delta, e2 * inv_delta, e3 * inv_delta
    if -1.0 > s1:
        s1 = -1.0
    if 1.0 < s1:
        s1 = 1.0
    if -1.0 > s2:
        s2 = -1.0
    if 1.0 < s2:
        s2 = 1.0
    if -1.0 > s3:
        s3 = -1.0
    if 1.0 < s3:
        s3 = 1.0
    h1, h2, h3 = h
    k1, k2, k3 = k_d
    # tau_s = -K_D e_v - h_hat sat(e_v / delta), eq. (13)
    return ((a1 - k1 * e1 - h1 * s1, a2 - k2 * e2 - h2 * s2, a3 - k3 * e3 - h3 * s3),
            (e1 * s1, e2 * s2, e3 * s3))


@kernels.helper
def bound_update(h: Vector3, e_sat: Vector3, h_max: Vector3, rate: float, sat1: bool,
                 sat2: bool, sat3: bool) -> Vector3:
    """
    Return ``h_hat`` after eq. (14a)'s step: ``rate`` is ``gamma_p dt`` [s * gain].

    The bound estimate integrates over the step that just ended, with the error at its end
    (explicit Euler); a saturated channel does not raise its bound, and none passes
    ``h_max``.
    """
    h1, h2, h3 = h
    x1, x2, x3 = e_sat
    hm1, hm2, hm3 = h_max
    if not sat1:
        h1 = h1 + rate * x1
        if hm1 < h1:
            h1 = hm1
    if not sat2:
        h2 = h2 + rate * x2
        if hm2 < h2:
            h2 = hm2
    if not sat3:
        h3 = h3 + rate * x3
        if hm3 < h3:
            h3 = hm3
    return (h1, h2, h3)


@dataclass(frozen=True)
class PidSettings:
    """
    Gains of the PID baseline, per channel (u, q, r).

    Attributes
    ----------
    kp
        Proportional gains [N s/m, N m s/rad, N m s/rad].
    ki
        Integral gains [N/m, N m/rad, N m/rad].
    kd
        Derivative gains on the measured acceleration [N s^2/m, N m s^2/rad, ...].
    tracking_time_constant
        ``T_t`` of the back-calculation anti-windup [s], > 0.
    filter_bandwidth
        Bandwidth of the derivative filter ``a / (s + a)`` [rad/s].

    """

    kp: Vector3 = (2.5, 8.0, 7.5)
    ki: Vector3 = (4.9, 315.0, 277.0)
    kd: Vector3 = (0.0, 0.0, 0.0)
    tracking_time_constant: Vector3 = (0.51, 0.025, 0.027)
    filter_bandwidth: float = 10.0

    def __post_init__(self) -> None:
        for name in ('kp', 'ki', 'kd'):
            if any(not (math.isfinite(x) and x >= 0.0) for x in getattr(self, name)):
                raise ValueError(f'{name} must be three non-negative numbers, got '
                                 f'{getattr(self, name)!r}')
        if any(not (math.isfinite(x) and x > 0.0) for x in self.tracking_time_constant):
            raise ValueError('tracking_time_constant must be three positive numbers, got '
                             f'{self.tracking_time_constant!r}')
        if not (math.isfinite(self.filter_bandwidth) and self.filter_bandwidth > 0.0):
            raise ValueError(f'filter_bandwidth must be positive, got {self.filter_bandwidth!r}')


class PidLaw:
    """
    Classical PID on the velocity errors with back-calculation anti-windup.

    Per channel, no model, ``e = nu_d - nu``::

        tau = K_P e + I - K_D' d(nu_f)/dt,   I_dot = K_I e + (tau_sat - tau) / T_t

    The derivative is taken on the measurement through a first-order state-variable filter
    (no kick on setpoint steps); ``T_t`` is the tracking time constant of the anti-windup
    (Astrom and Hagglund). Tuning: :mod:`larc_dynamics_ctrl.tuning`.

    Parameters
    ----------
    settings
        Gains, tracking time constants and derivative filter bandwidth.

    """

    estimate_names: tuple[str, ...] = ()

    def __init__(self, settings: PidSettings) -> None:
        self.settings = settings
        self._inv_tt = tuple(1.0 / x for x in settings.tracking_time_constant)
        self.reset()

    def reset(self) -> None:
        """Zero the integrators; restart the derivative filters."""
        self.integral: list[float] = [0.0, 0.0, 0.0]
        """Integral terms ``I`` per channel [N, N m, N m]."""
        self._started = False
        self._x: Vector3 = (0.0, 0.0, 0.0)
        self._xf: Vector3 = (0.0, 0.0, 0.0)
        self._e: Vector3 = (0.0, 0.0, 0.0)
        self._v: Vector3 = (0.0, 0.0, 0.0)
        self._dt = 0.0

    def restart(self) -> None:
        """Restart the derivative filters; keep the integrators."""
        self._started = False

    def compute(self, dt: float, theta: float, u: float, v: float, w: float, q: float,
                r: float, u_d: float, q_d: float, r_d: float, du_d: float, dq_d: float,
                dr_d: float) -> Vector3:
        """Return ``K_P e + I - K_D' d(nu_f)/dt`` per channel, unsaturated."""
        s = self.settings
        if not self._started or dt <= 0.0:
            if not self._started:
                self._x = self._xf = (u, q, r)
                self._started = True
            d1 = d2 = d3 = 0.0
        else:
            # Tustin state-variable filter: a (x - x_f) is the filtered derivative.
            a = s.filter_bandwidth
            half = 0.5 * a * dt
            c = (1.0 - half) / (1.0 + half)
            g = 0.5 * (1.0 - c)
            x1, x2, x3 = self._x
            f1, f2, f3 = self._xf
            f1 = c * f1 + g * (u + x1)
            f2 = c * f2 + g * (q + x2)
            f3 = c * f3 + g * (r + x3)
            self._x, self._xf = (u, q, r), (f1, f2, f3)
            d1, d2, d3 = a * (u - f1), a * (q - f2), a * (r - f3)
        e1, e2, e3 = u_d - u, q_d - q, r_d - r
        kp1, kp2, kp3 = s.kp
        kd1, kd2, kd3 = s.kd
        i1, i2, i3 = self.integral
        self._e = (e1, e2, e3)
        self._dt = dt
        self._v = (kp1 * e1 + i1 - kd1 * d1, kp2 * e2 + i2 - kd2 * d2, kp3 * e3 + i3 - kd3 * d3)
        return self._v

    def applied(self, tau1: float, tau2: float, tau3: float, sat1: bool, sat2: bool,
                sat3: bool) -> None:
        """Integrate ``I_dot = K_I e + (tau_sat - tau) / T_t`` over the step just ended."""
        dt = self._dt
        ki1, ki2, ki3 = self.settings.ki
        w1, w2, w3 = self._inv_tt
        e1, e2, e3 = self._e
        v1, v2, v3 = self._v
        integral = self.integral
        integral[0] += dt * (ki1 * e1 + (tau1 - v1) * w1)
        integral[1] += dt * (ki2 * e2 + (tau2 - v2) * w2)
        integral[2] += dt * (ki3 * e3 + (tau3 - v3) * w3)

    def estimates(self) -> tuple[float, ...]:
        """Return nothing: PID has no estimates."""
        return ()
