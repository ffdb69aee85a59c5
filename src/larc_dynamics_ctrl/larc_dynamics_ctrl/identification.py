"""
Online identification of Theta: projection-based, rate-limited RLS (seed Sec. 3.2.1).

Each channel fits ``y = phi_f^T Theta`` [N or N m], eq. (9) filtered by ``F(s) = a / (s + a)``
so that no derivative of the measured velocity is formed; the prediction error is the
seed's ``e_v,f``. One three-parameter RLS per channel, with the forgetting factor
``lambda`` per control step (the sampled form of eq. (10), ``Gamma = P``), a rate limit,
bounds, and a ``trace(P)`` guard against covariance wind-up.

Decision: an update that leaves the box of rate limit and bounds is projected onto it in
the metric of ``P^-1`` (:func:`_project`), not clipped per coefficient, so RLS stays a
least-squares estimate. Derivation, eq. (10) mapping, measurements: doc/controller.md, sec. 2.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from larc_common import kernels
from larc_common.frames import Vector3
from larc_dynamics_ctrl.model import KnownModel, ParameterSet, PER_CHANNEL


@dataclass(frozen=True)
class RlsSettings:
    """
    Settings of the identifier (seed Sec. 4 values as defaults).

    Attributes
    ----------
    forgetting_factor
        ``lambda`` in (0, 1], per control step [-].
    initial_covariance
        ``p0`` of ``P(0) = p0 I`` [unit of Theta^2 / N^2].
    rate_limit
        Bound on ``|dTheta_hat/dt|`` per element [unit of Theta per s].
    filter_bandwidth
        ``a`` of the state-variable filter ``a / (s + a)`` [rad/s].
    max_trace
        Bound on ``trace(P)`` per channel, the wind-up guard; ``None`` uses
        ``trace(P(0))``.

    """

    forgetting_factor: float = 0.98
    initial_covariance: float = 100.0
    rate_limit: float = 10.0
    filter_bandwidth: float = 10.0
    max_trace: float | None = None

    def __post_init__(self) -> None:
        if not 0.0 < self.forgetting_factor <= 1.0:
            raise ValueError('forgetting_factor (lambda) must be in (0, 1], got '
                             f'{self.forgetting_factor!r}')
        for name in ('initial_covariance', 'rate_limit', 'filter_bandwidth'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'{name} must be positive and finite, got {value!r}')
        if self.max_trace is not None and not (
                math.isfinite(self.max_trace) and self.max_trace > 0.0):
            raise ValueError(f'max_trace must be positive and finite, got {self.max_trace!r}')

    def trace_bound(self, size: int) -> float:
        """Return the ``trace(P)`` bound in force for ``size`` parameters."""
        if self.max_trace is None:
            return size * self.initial_covariance
        return self.max_trace


class ChannelRls:
    """
    Three-parameter RLS with forgetting, rate limit, box projection and trace guard.

    Plain floats: a 3x3 symmetric covariance is six numbers, and CPython handles those several
    times faster than numpy handles a 3x3 array (see ``benchmarks/bench_controller.py``).

    Parameters
    ----------
    theta0, minimum, maximum
        Initial estimate and bounds of the three coefficients (units of
        :data:`~larc_dynamics_ctrl.model.PARAMETER_UNITS`).
    settings
        Forgetting factor, ``P(0)``, rate limit and trace bound.

    """

    __slots__ = ('_hi', '_lam', '_lo', '_p', '_p0', '_rate', '_theta', '_theta0',
                 '_trace_max', 'resets')

    def __init__(self, theta0: Vector3, minimum: Vector3, maximum: Vector3,
                 settings: RlsSettings) -> None:
        self._theta0 = theta0
        self._lo = minimum
        self._hi = maximum
        self._lam = settings.forgetting_factor
        self._p0 = settings.initial_covariance
        self._rate = settings.rate_limit
        self._trace_max = settings.trace_bound(PER_CHANNEL)
        self.resets = 0
        """How often ``P`` was reset after a numerical breakdown."""
        self.reset()

    def reset(self) -> None:
        """Return to ``Theta_hat(0)`` and ``P(0)``."""
        self._theta = self._theta0
        self._p = self._initial_covariance()

    def _initial_covariance(self) -> tuple[float, float, float, float, float, float]:
        p0 = self._p0
        return (p0, 0.0, 0.0, p0, 0.0, p0)

    @property
    def theta(self) -> Vector3:
        """Return the current estimate."""
        return self._theta

    @property
    def covariance(self) -> tuple[float, float, float, float, float, float]:
        """Upper triangle of ``P`` by rows: (p11, p12, p13, p22, p23, p33)."""
        return self._p

    @property
    def trace(self) -> float:
        """Return the trace of ``P``."""
        p = self._p
        return p[0] + p[3] + p[5]

    def update(self, f1: float, f2: float, f3: float, y: float, dt: float) -> float:
        """
        Take one sample ``y = phi^T Theta + noise`` and return the prediction error.

        Parameters
        ----------
        f1, f2, f3
            Filtered regressor ``phi_f`` of the channel [N or N m per unit of its coefficient].
        y
            Filtered measurement ``m a (nu - nu_f) - g0_f - tau_f`` [N or N m].
        dt
            Time since the previous update [s], for the rate limit.

        """
        return self.take(_rls_step(self._p, self._theta, self._lam, self._p0,
                                   self._trace_max, self._rate, self._lo, self._hi, f1, f2,
                                   f3, y, dt))

    def state(self) -> ChannelState:
        """Return ``P``, the estimate and the settings, as :func:`_rls_step` takes them."""
        return (self._p, self._theta, self._lam, self._p0, self._trace_max, self._rate,
                self._lo, self._hi)

    def take(self, update: ChannelOutput) -> float:
        """Keep an update of :func:`_rls_step` on :meth:`state`; return its prediction error."""
        self._p, self._theta, error, broke = update
        if broke:
            self.resets += 1
        return error


Covariance = tuple[float, float, float, float, float, float]
"""The upper triangle of a channel's ``P`` by rows: (p11, p12, p13, p22, p23, p33)."""


@kernels.helper
def _rls_step(p: Covariance, theta: Vector3, lam: float, p0: float, trace_max: float,
              rate: float, lo: Vector3, hi: Vector3, f1: float, f2: float, f3: float,
              y: float, dt: float) -> tuple[Covariance, Vector3, float, bool]:
    """
    Return :meth:`ChannelRls.update`'s new ``P`` and estimate, prediction error, breakdown.

    A breakdown (``lambda + phi^T P phi`` not positive and finite, or a non-finite error)
    restarts ``P`` from ``p0 I`` and keeps the estimate.
    """
    p11, p12, p13, p22, p23, p33 = p
    t1, t2, t3 = theta
    g1 = p11 * f1 + p12 * f2 + p13 * f3
    g2 = p12 * f1 + p22 * f2 + p23 * f3
    g3 = p13 * f1 + p23 * f2 + p33 * f3
    s = lam + f1 * g1 + f2 * g2 + f3 * g3
    error = y - (f1 * t1 + f2 * t2 + f3 * t3)
    if not (s > 0.0 and math.isfinite(s) and math.isfinite(error)):
        return (p0, 0.0, 0.0, p0, 0.0, p0), theta, error, True
    w = 1.0 / s
    h1, h2, h3 = g1 * w, g2 * w, g3 * w
    n11 = p11 - g1 * h1
    n22 = p22 - g2 * h2
    n33 = p33 - g3 * h3
    trace = n11 + n22 + n33
    # Forgetting divides by lambda; the trace guard scales instead when that would take
    # trace(P) above its bound.
    scale = 1.0 / lam
    if trace * scale > trace_max:
        scale = trace_max / trace
    new_p = (n11 * scale, (p12 - g1 * h2) * scale, (p13 - g1 * h3) * scale,
             n22 * scale, (p23 - g2 * h3) * scale, n33 * scale)
    e1, e2, e3 = t1 + h1 * error, t2 + h2 * error, t3 + h3 * error
    # The rate limit and the bounds together confine the new estimate to one box, which
    # contains the previous estimate.
    limit = rate * dt
    lo1, lo2, lo3 = lo
    hi1, hi2, hi3 = hi
    # max(lo, x) and min(hi, x) written out: the same values (the builtins keep the
    # first argument unless the second is strictly beyond it), without six calls.
    l1, u1 = t1 - limit, t1 + limit
    l2, u2 = t2 - limit, t2 + limit
    l3, u3 = t3 - limit, t3 + limit
    if not l1 > lo1:
        l1 = lo1
    if not u1 < hi1:
        u1 = hi1
    if not l2 > lo2:
        l2 = lo2
    if not u2 < hi2:
        u2 = hi2
    if not l3 > lo3:
        l3 = lo3
    if not u3 < hi3:
        u3 = hi3
    if l1 <= e1 <= u1 and l2 <= e2 <= u2 and l3 <= e3 <= u3:
        return new_p, (e1, e2, e3), error, False
    return new_p, _project((e1, e2, e3), (l1, l2, l3), (u1, u2, u3), new_p), error, False


@kernels.helper
def _project(theta: Vector3, lower: Vector3, upper: Vector3,
             p: tuple[float, float, float, float, float, float]) -> Vector3:
    """
    Project ``theta`` onto the box ``[lower, upper]`` in the metric of ``P^-1``.

    Active set, the most violated coordinate first (in units of ``sqrt(P_jj)``): coordinate
    ``j`` goes to its bound ``b_j`` and the free ones move by the regression of their errors
    on its error, ``theta_i <- theta_i - P_ij (theta_j - b_j) / P_jj``; then ``P`` is
    conditioned on ``theta_j`` and the next violated coordinate is treated alike. Unrolled
    for three coordinates: it runs at nearly every step while a disturbance holds the
    estimates on their bounds. Derivation: doc/controller.md, section 2.
    """
    p11, p12, p13, p22, p23, p33 = p
    t1, t2, t3 = theta
    l1, l2, l3 = lower
    u1, u2, u3 = upper
    free1 = free2 = free3 = True
    inf = math.inf
    for _ in range(3):
        s1 = s2 = s3 = 0.0
        if free1:
            excess = l1 - t1 if t1 < l1 else t1 - u1
            if excess > 0.0:
                s1 = excess * excess / p11 if p11 > 0.0 else inf
        if free2:
            excess = l2 - t2 if t2 < l2 else t2 - u2
            if excess > 0.0:
                s2 = excess * excess / p22 if p22 > 0.0 else inf
        if free3:
            excess = l3 - t3 if t3 < l3 else t3 - u3
            if excess > 0.0:
                s3 = excess * excess / p33 if p33 > 0.0 else inf
        if s1 == 0.0 and s2 == 0.0 and s3 == 0.0:
            break
        if s1 >= s2 and s1 >= s3:
            bound = l1 if t1 < l1 else u1
            free1 = False
            if p11 > 0.0:
                gain = (t1 - bound) / p11
                t2 -= p12 * gain
                t3 -= p13 * gain
                k = 1.0 / p11
                p22, p23, p33 = p22 - p12 * p12 * k, p23 - p12 * p13 * k, p33 - p13 * p13 * k
                p12 = p13 = 0.0
            t1 = bound
        elif s2 >= s3:
            bound = l2 if t2 < l2 else u2
            free2 = False
            if p22 > 0.0:
                gain = (t2 - bound) / p22
                t1 -= p12 * gain
                t3 -= p23 * gain
                k = 1.0 / p22
                p11, p13, p33 = p11 - p12 * p12 * k, p13 - p12 * p23 * k, p33 - p23 * p23 * k
                p12 = p23 = 0.0
            t2 = bound
        else:
            bound = l3 if t3 < l3 else u3
            free3 = False
            if p33 > 0.0:
                gain = (t3 - bound) / p33
                t1 -= p13 * gain
                t2 -= p23 * gain
                k = 1.0 / p33
                p11, p12, p22 = p11 - p13 * p13 * k, p12 - p13 * p23 * k, p22 - p23 * p23 * k
                p13 = p23 = 0.0
            t3 = bound
    # min(max(t, l), u) per coordinate, written out as in ChannelRls.update.
    if l1 > t1:
        t1 = l1
    if u1 < t1:
        t1 = u1
    if l2 > t2:
        t2 = l2
    if u2 < t2:
        t2 = u2
    if l3 > t3:
        t3 = l3
    if u3 < t3:
        t3 = u3
    return (t1, t2, t3)


class ParameterEstimator:
    """
    State-variable filters and one :class:`ChannelRls` per actuated channel.

    Parameters
    ----------
    known
        Inertias and hydrostatics (used in the filtered measurement ``y``).
    parameters : ParameterSet
        Nominal values (the initial estimate) and bounds of Theta.
    settings
        RLS settings, shared by the three channels.

    """

    def __init__(self, known: KnownModel, parameters: ParameterSet,
                 settings: RlsSettings) -> None:
        self.known = known
        self.parameters = parameters
        self.settings = settings
        self.channels = tuple(ChannelRls(*parameters.channel(i), settings) for i in range(3))
        self._a = settings.filter_bandwidth
        self._wb = known.weight - known.buoyancy
        self._bg = known.restoring_moment
        self.last_error: Vector3 = (0.0, 0.0, 0.0)
        """Prediction errors ``epsilon`` of the last update (N, N m, N m)."""
        self._started = False
        self._x: Signals = (0.0,) * 14
        self._xf: Signals = (0.0,) * 14
        self._tau_f: Vector3 = (0.0, 0.0, 0.0)

    def reset(self) -> None:
        """Return to the nominal estimate and ``P(0)``; the filters restart on new data."""
        for channel in self.channels:
            channel.reset()
        self._started = False
        self.last_error = (0.0, 0.0, 0.0)

    def restart(self) -> None:
        """Restart the filters at the next sample (after a gap in the data); keep Theta_hat."""
        self._started = False

    @property
    def theta(self) -> tuple[float, ...]:
        """Return the estimates in :data:`~larc_dynamics_ctrl.model.PARAMETER_NAMES` order."""
        a, b, c = self.channels
        return a.theta + b.theta + c.theta

    def kernel_terms(self) -> tuple[float, float, float, float, float, float]:
        """Return the constants :func:`_estimate` takes: ``a``, inertias, ``W - B``, ``B z_g``."""
        known = self.known
        return self._a, known.m11, known.m55, known.m66, self._wb, self._bg

    def update(self, dt: float, theta: float, u: float, v: float, w: float, q: float,
               r: float, tau1: float, tau2: float, tau3: float) -> None:
        """
        Take the sample at the end of a step and update the estimates.

        Parameters
        ----------
        dt
            Length of the step that just ended [s]; ignored on the first sample.
        theta, u, v, w, q, r
            Pitch [rad] and body velocity [m/s, rad/s] at the end of the step.
        tau1, tau2, tau3
            Input applied during the step (after saturation) [N, N m, N m].

        """
        if not self._started:
            self._x, self._xf, self._tau_f = filters_start(self._wb, self._bg, theta, u, v,
                                                           w, q, r)
            self._started = True
            return
        if dt <= 0.0:
            return
        known = self.known
        c1, c2, c3 = self.channels
        self._x, self._xf, self._tau_f, out1, out2, out3 = _estimate(
            self._a, known.m11, known.m55, known.m66, self._wb, self._bg, self._x, self._xf,
            self._tau_f, theta, u, v, w, q, r, tau1, tau2, tau3, dt, c1.state(), c2.state(),
            c3.state())
        self.last_error = (c1.take(out1), c2.take(out2), c3.take(out3))


Signals = tuple[float, float, float, float, float, float, float, float, float, float, float,
                float, float, float]
"""The estimator's 14 raw signals: ``u, q, r``, the nine regressor entries, the two ``g0``."""
ChannelState = tuple[Covariance, Vector3, float, float, float, float, Vector3, Vector3]
"""What :func:`_rls_step` needs of a channel besides the sample (:meth:`ChannelRls.state`)."""
ChannelOutput = tuple[Covariance, Vector3, float, bool]
"""What :func:`_rls_step` returns (:meth:`ChannelRls.take`)."""


@kernels.helper
def filters_start(wb: float, bg: float, theta: float, u: float, v: float, w: float, q: float,
                  r: float) -> tuple[Signals, Signals, Vector3]:
    """
    Return the raw signals, filters and filtered input at the first sample (a helper).

    The filters of the velocities start at the velocities, all others at zero, so that
    (9f) holds from the first sample on.
    """
    return (_raw_signals(wb, bg, math.sin(theta), u, v, w, q, r),
            (u, q, r, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


@kernels.helper
def _raw_signals(wb: float, bg: float, sin_theta: float, u: float, v: float, w: float,
                 q: float, r: float) -> Signals:
    """Return the velocities, the regressor of eq. (9) and ``g0`` for one sample."""
    return (u, q, r,
            v * r - w * q, -u, -abs(u) * u,
            u * w, -q, -abs(q) * q,
            -u * v, -r, -abs(r) * r,
            -wb * sin_theta, -bg * sin_theta)


@kernels.entry
def _estimate(a: float, m11: float, m55: float, m66: float, wb: float, bg: float,
              before: Signals, filtered: Signals, tau_filtered: Vector3, theta: float, u: float,
              v: float, w: float, q: float, r: float, tau1: float, tau2: float, tau3: float,
              dt: float, ch1: ChannelState, ch2: ChannelState, ch3: ChannelState
              ) -> tuple[Signals, Signals, Vector3, ChannelOutput, ChannelOutput,
                         ChannelOutput]:
    """
    Return :meth:`ParameterEstimator.update`'s new filters and its three channels' updates.

    A kernel: the Tustin step of the state-variable filters from the previous sample
    ``before``, the filtered measurements ``y`` and one :func:`_rls_step` per channel.
    """
    x = _raw_signals(wb, bg, math.sin(theta), u, v, w, q, r)
    half = 0.5 * a * dt
    c = (1.0 - half) / (1.0 + half)
    gain = 1.0 - c
    hgain = 0.5 * gain
    # Tustin step of the 14 filters, written out (a loop over them costs more than the
    # arithmetic): xf = c xf + (1 - c) / 2 (x + x_before).
    f0, f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11, f12, f13 = filtered
    b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12, b13 = before
    x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11, x12, x13 = x
    xf = (c * f0 + hgain * (x0 + b0), c * f1 + hgain * (x1 + b1),
          c * f2 + hgain * (x2 + b2), c * f3 + hgain * (x3 + b3),
          c * f4 + hgain * (x4 + b4), c * f5 + hgain * (x5 + b5),
          c * f6 + hgain * (x6 + b6), c * f7 + hgain * (x7 + b7),
          c * f8 + hgain * (x8 + b8), c * f9 + hgain * (x9 + b9),
          c * f10 + hgain * (x10 + b10), c * f11 + hgain * (x11 + b11),
          c * f12 + hgain * (x12 + b12), c * f13 + hgain * (x13 + b13))
    tau_f1 = c * tau_filtered[0] + gain * tau1
    tau_f2 = c * tau_filtered[1] + gain * tau2
    tau_f3 = c * tau_filtered[2] + gain * tau3
    y1 = m11 * a * (u - xf[0]) - xf[12] - tau_f1
    y2 = m55 * a * (q - xf[1]) - xf[13] - tau_f2
    y3 = m66 * a * (r - xf[2]) - tau_f3
    out1 = _rls_step(ch1[0], ch1[1], ch1[2], ch1[3], ch1[4], ch1[5], ch1[6], ch1[7],
                     xf[3], xf[4], xf[5], y1, dt)
    out2 = _rls_step(ch2[0], ch2[1], ch2[2], ch2[3], ch2[4], ch2[5], ch2[6], ch2[7],
                     xf[6], xf[7], xf[8], y2, dt)
    out3 = _rls_step(ch3[0], ch3[1], ch3[2], ch3[3], ch3[4], ch3[5], ch3[6], ch3[7],
                     xf[9], xf[10], xf[11], y3, dt)
    return x, xf, (tau_f1, tau_f2, tau_f3), out1, out2, out3
