"""
The 5-DOF plant of the underactuated torpedo AUV: seed eqs. (1)-(3), integrated by RK4.

``eta = (x, y, z, theta, psi)`` (NED [m], pitch and yaw [rad]), ``nu = (u, v, w, q, r)``
(FSD [m/s], [rad/s]), input ``tau = (tau1, tau2, tau3)`` [N, N m, N m] held over a step,
optionally delayed by whole steps, saturated and optionally lagged, plus the disturbance
``tau_d`` in all five channels. Three misprints of the seed are corrected (eq. (1), damping,
hydrostatics; each tested). Equations, corrections and integration:
``src/auv_sim_node/doc/plant.md``.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math
from math import cos, sin

from auv_sim_node.disturbance import CompositeDisturbance
from auv_sim_node.vehicle import VehicleParameters
from larc_common import kernels
from larc_common.errors import UserError
from larc_common.frames import Vector3
from larc_common.kinematics import eta_rate
from larc_common.state import Eta, Nu, VehicleState, Wrench5

_ZERO5: Wrench5 = (0.0, 0.0, 0.0, 0.0, 0.0)
State10 = tuple[float, float, float, float, float, float, float, float, float, float]
"""``eta + nu``: the integrated state."""
_MAX_PITCH = 0.5 * math.pi - 1e-3


class PlantError(UserError, RuntimeError):
    """The simulation left the model's domain (non-finite state or |pitch| near pi/2)."""


@dataclass(frozen=True, slots=True)
class AppliedInput:
    """
    What acted on the vehicle over the last step.

    Attributes
    ----------
    tau
        Actuator output at the end of the step (after saturation and lag) [N, N m, N m].
    saturated
        Per actuator, whether the last command exceeded its limit and was clipped.

    """

    tau: tuple[float, float, float]
    saturated: tuple[bool, bool, bool]


def rates(p: VehicleParameters, eta: Eta, nu: Nu, tau: tuple[float, float, float],
          tau_d: Wrench5) -> tuple[Eta, Nu]:
    """
    Return the time derivatives ``(eta', nu')`` of eqs. (1) and (3).

    ``tau`` is the actuator output (thrust [N], pitch and yaw moments [N m]) and ``tau_d``
    the disturbance in the five channels; no saturation is applied here.
    """
    x_dot, nu_dot = _rates(_coefficients(p), eta[3], eta[4], nu[0], nu[1], nu[2], nu[3],
                           nu[4], tau[0] + tau_d[0], tau_d[1], tau_d[2], tau[1] + tau_d[3],
                           tau[2] + tau_d[4])
    return x_dot, nu_dot


def _coefficients(p: VehicleParameters) -> tuple[float, ...]:
    return (1.0 / p.m11, 1.0 / p.m22, 1.0 / p.m33, 1.0 / p.m55, 1.0 / p.m66,
            p.m11, p.m22, p.m33, p.m33 - p.m11, p.m22 - p.m11,
            p.d_u, p.d_v, p.d_w, p.d_q, p.d_r, p.d_uu, p.d_vv, p.d_ww, p.d_qq, p.d_rr,
            p.weight - p.buoyancy, p.restoring_moment)


@kernels.helper
def _rates(c: tuple[float, ...], th: float, ps: float, u: float, v: float, w: float,
           q: float, r: float, fx: float, fy: float, fz: float, mq: float,
           mr: float) -> tuple[Eta, Nu]:
    (i11, i22, i33, i55, i66, m11, m22, m33, m33_11, m22_11,
     du, dv, dw, dq, dr, duu, dvv, dww, dqq, drr, wb, bgw) = c
    st, ct = sin(th), cos(th)
    sp, cp = sin(ps), cos(ps)
    eta_dot = eta_rate(ct, st, cp, sp, u, v, w, q, r)
    nu_dot = ((m22 * v * r - m33 * w * q - (du + duu * abs(u)) * u - wb * st + fx) * i11,
              (-m11 * u * r - (dv + dvv * abs(v)) * v + fy) * i22,
              (m11 * u * q - (dw + dww * abs(w)) * w + wb * ct + fz) * i33,
              (m33_11 * u * w - (dq + dqq * abs(q)) * q - bgw * st + mq) * i55,
              (-m22_11 * u * v - (dr + drr * abs(r)) * r + mr) * i66)
    return eta_dot, nu_dot


@kernels.entry
def _advance(c: tuple[float, ...], x: State10, lim: Vector3, lag_half: float,
             lag_full: float, tau: Vector3, applied: Vector3, d0: Wrench5, d1: Wrench5,
             d2: Wrench5, dt: float) -> tuple[State10, Vector3, tuple[bool, bool, bool]]:
    """
    Return one RK4 step of ``x = eta + nu`` holding the command ``tau`` (a kernel).

    ``tau`` is saturated to ``lim`` and, with ``lag_full`` > 0, lagged from the actuator
    output ``applied`` (``lag_half``, ``lag_full``: the lag's decay over half a step and a
    step); ``d0``, ``d1``, ``d2`` are the disturbance at the step's start, middle and end.
    Returns the new state, the actuator output at the step's end and the saturation flags.
    """
    tau1, tau2, tau3 = tau
    lim1, lim2, lim3 = lim
    # min(max(tau, -lim), lim), written out: the same values without six builtin calls.
    c1 = -lim1 if -lim1 > tau1 else tau1
    c2 = -lim2 if -lim2 > tau2 else tau2
    c3 = -lim3 if -lim3 > tau3 else tau3
    if lim1 < c1:
        c1 = lim1
    if lim2 < c2:
        c2 = lim2
    if lim3 < c3:
        c3 = lim3
    saturated = (c1 != tau1, c2 != tau2, c3 != tau3)
    a1, a2, a3 = applied
    if lag_full != 0.0:
        h, f = lag_half, lag_full
        mid = (c1 + (a1 - c1) * h, c2 + (a2 - c2) * h, c3 + (a3 - c3) * h)
        end = (c1 + (a1 - c1) * f, c2 + (a2 - c2) * f, c3 + (a3 - c3) * f)
        start = (a1, a2, a3)
    else:
        start = mid = end = (c1, c2, c3)
    x0, y0, z0, th0, ps0, u0, v0, w0, q0, r0 = x
    hdt = 0.5 * dt
    e1, n1 = _rates(c, th0, ps0, u0, v0, w0, q0, r0, start[0] + d0[0], d0[1], d0[2],
                    start[1] + d0[3], start[2] + d0[4])
    e2, n2 = _rates(c, th0 + hdt * e1[3], ps0 + hdt * e1[4], u0 + hdt * n1[0],
                    v0 + hdt * n1[1], w0 + hdt * n1[2], q0 + hdt * n1[3],
                    r0 + hdt * n1[4], mid[0] + d1[0], d1[1], d1[2], mid[1] + d1[3],
                    mid[2] + d1[4])
    e3, n3 = _rates(c, th0 + hdt * e2[3], ps0 + hdt * e2[4], u0 + hdt * n2[0],
                    v0 + hdt * n2[1], w0 + hdt * n2[2], q0 + hdt * n2[3],
                    r0 + hdt * n2[4], mid[0] + d1[0], d1[1], d1[2], mid[1] + d1[3],
                    mid[2] + d1[4])
    e4, n4 = _rates(c, th0 + dt * e3[3], ps0 + dt * e3[4], u0 + dt * n3[0],
                    v0 + dt * n3[1], w0 + dt * n3[2], q0 + dt * n3[3], r0 + dt * n3[4],
                    end[0] + d2[0], d2[1], d2[2], end[1] + d2[3], end[2] + d2[4])
    s = dt / 6.0
    new = (x0 + s * (e1[0] + 2.0 * (e2[0] + e3[0]) + e4[0]),
           y0 + s * (e1[1] + 2.0 * (e2[1] + e3[1]) + e4[1]),
           z0 + s * (e1[2] + 2.0 * (e2[2] + e3[2]) + e4[2]),
           th0 + s * (e1[3] + 2.0 * (e2[3] + e3[3]) + e4[3]),
           ps0 + s * (e1[4] + 2.0 * (e2[4] + e3[4]) + e4[4]),
           u0 + s * (n1[0] + 2.0 * (n2[0] + n3[0]) + n4[0]),
           v0 + s * (n1[1] + 2.0 * (n2[1] + n3[1]) + n4[1]),
           w0 + s * (n1[2] + 2.0 * (n2[2] + n3[2]) + n4[2]),
           q0 + s * (n1[3] + 2.0 * (n2[3] + n3[3]) + n4[3]),
           r0 + s * (n1[4] + 2.0 * (n2[4] + n3[4]) + n4[4]))
    return new, end, saturated


@kernels.helper
def in_domain(x: State10) -> bool:
    """Return whether ``x = eta + nu`` is finite with ``|theta| < pi/2`` (a helper)."""
    total = 0.0
    for value in x:
        total += value
    return abs(x[3]) < _MAX_PITCH and math.isfinite(total)


def kinetic_energy(p: VehicleParameters, nu: Nu) -> float:
    """``T = 1/2 nu^T M nu`` [J] with the diagonal inertia of eq. (3)."""
    u, v, w, q, r = nu
    return 0.5 * (p.m11 * u * u + p.m22 * v * v + p.m33 * w * w + p.m55 * q * q
                  + p.m66 * r * r)


def potential_energy(p: VehicleParameters, eta: Eta) -> float:
    """
    Hydrostatic potential [J], zero at the surface level attitude.

    ``V = -(W - B) z + (z_G W - z_B B)(1 - cos(theta))``: net weight sinking along NED z,
    and the pendulum of the metacentric height in pitch.
    """
    return (-(p.weight - p.buoyancy) * eta[2]
            + p.restoring_moment * (1.0 - math.cos(eta[3])))


class Plant:
    """
    Fixed-step RK4 simulation of the vehicle.

    Parameters
    ----------
    vehicle
        Model coefficients (true plant values).
    dt
        Integration and control step [s]; the seed uses 0.01 s.
    actuator_time_constant
        First-order actuator lag [s]; 0 applies the (saturated) command at once.
    command_delay_steps
        Transport delay of the command in whole steps ``N``: the command given at step
        ``k`` acts over step ``k + N`` (a FIFO; zero before the first arrives); 0: none.
    disturbance
        External disturbance ``tau_d(t)``; None for none.
    eta0, nu0, t0
        Initial state and time [s].

    """

    def __init__(self, vehicle: VehicleParameters, *, dt: float = 0.01,
                 actuator_time_constant: float = 0.0, command_delay_steps: int = 0,
                 disturbance: CompositeDisturbance | None = None,
                 eta0: Eta = (0.0, 0.0, 0.0, 0.0, 0.0), nu0: Nu = (0.0, 0.0, 0.0, 0.0, 0.0),
                 t0: float = 0.0) -> None:
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f'dt must be a positive number of seconds, got {dt!r}')
        if not (math.isfinite(actuator_time_constant) and actuator_time_constant >= 0.0):
            raise ValueError('actuator_time_constant must be >= 0 s (0 disables the lag), '
                             f'got {actuator_time_constant!r}')
        if isinstance(command_delay_steps, bool) or not isinstance(command_delay_steps, int) \
                or command_delay_steps < 0:
            raise ValueError('command_delay_steps must be a whole number of steps >= 0, got '
                             f'{command_delay_steps!r}')
        self.vehicle = vehicle
        self.dt = dt
        self.actuator_time_constant = actuator_time_constant
        self.command_delay_steps = command_delay_steps
        self.disturbance = disturbance
        self._c = _coefficients(vehicle)
        self._tau_max = vehicle.tau_max()
        if actuator_time_constant > 0.0:
            self._lag_half = math.exp(-0.5 * dt / actuator_time_constant)
            self._lag_full = math.exp(-dt / actuator_time_constant)
        else:
            self._lag_half = self._lag_full = 0.0
        self.reset(eta0, nu0, t0)

    def reset(self, eta: Eta, nu: Nu, t: float = 0.0) -> None:
        """Put the vehicle at ``eta``, ``nu`` at time ``t`` with the actuators at rest."""
        values = tuple(eta) + tuple(nu)
        if len(values) != 10 or not all(math.isfinite(x) for x in values):
            raise ValueError(f'initial state must be 5 + 5 finite numbers, got {eta!r}, {nu!r}')
        if abs(eta[3]) >= _MAX_PITCH:
            raise ValueError(f'initial pitch {eta[3]!r} rad is outside |theta| < pi/2 '
                             '(seed Assumption 1)')
        self._x: State10 = tuple(float(x) for x in values)  # type: ignore[assignment]
        self._t0 = float(t)
        self._steps = 0
        self._tau = (0.0, 0.0, 0.0)
        self._pending: deque[tuple[float, float, float]] = deque(
            [(0.0, 0.0, 0.0)] * self.command_delay_steps)
        self._saturated = (False, False, False)
        self._d_cache_t = math.nan
        self._d_cache: Wrench5 = _ZERO5

    @property
    def t(self) -> float:
        """Return the simulation time [s] (``t0 + k dt``, free of accumulated rounding)."""
        return self._t0 + self._steps * self.dt

    def step_times(self, steps: int) -> list[float]:
        """Return :attr:`t` now and after each of the next ``steps`` steps [s], bit for bit."""
        t0, k0, dt = self._t0, self._steps, self.dt
        return [t0 + (k0 + k) * dt for k in range(steps + 1)]

    @property
    def eta(self) -> Eta:
        """Return the current pose ``(x, y, z, theta, psi)``."""
        x = self._x
        return (x[0], x[1], x[2], x[3], x[4])

    @property
    def nu(self) -> Nu:
        """Return the current body velocity ``(u, v, w, q, r)``."""
        x = self._x
        return (x[5], x[6], x[7], x[8], x[9])

    def state(self) -> VehicleState:
        """Snapshot of the true state."""
        x = self._x
        return VehicleState(self._t0 + self._steps * self.dt, (x[0], x[1], x[2], x[3], x[4]),
                            (x[5], x[6], x[7], x[8], x[9]))

    @property
    def fresh(self) -> bool:
        """Return whether the plant has not been stepped since it was built or reset."""
        return self._steps == 0

    def kernel_terms(self) -> tuple[tuple[float, ...], Vector3, float, float]:
        """
        Return what :func:`_advance` takes of the plant itself, for a loop that steps it.

        The model's coefficients, the actuator limits and the lag's decay over half a step
        and a step.
        """
        return self._c, self._tau_max, self._lag_half, self._lag_full

    @property
    def applied(self) -> AppliedInput:
        """Return the actuator output and saturation flags of the last step."""
        return AppliedInput(tau=self._tau, saturated=self._saturated)

    def disturbance_at(self, t: float) -> Wrench5:
        """Return the disturbance ``tau_d(t)`` acting on the vehicle [N, N m]."""
        if self.disturbance is None:
            return _ZERO5
        if t == self._d_cache_t:
            return self._d_cache
        value = self.disturbance.value(t)
        self._d_cache_t, self._d_cache = t, value
        return value

    def step(self, tau1: float, tau2: float, tau3: float) -> None:
        """
        Advance one step ``dt`` holding the command ``(tau1, tau2, tau3)``.

        With ``command_delay_steps`` N > 0 the command is queued and the one given N steps
        earlier acts instead. The acting command is saturated to the actuator limits; a
        non-finite command raises ValueError (the node filters those before they get here).

        Raises
        ------
        PlantError
            If the state becomes non-finite or the pitch reaches pi/2, where the 5-DOF
            kinematics are singular.

        """
        isfinite = math.isfinite
        if not (isfinite(tau1) and isfinite(tau2) and isfinite(tau3)):
            raise ValueError(f'non-finite wrench command {(tau1, tau2, tau3)!r}')
        pending = self._pending
        # Floats: numba would compile integers as such, and the step's values are floats.
        given = (float(tau1), float(tau2), float(tau3))
        acting = pending[0] if pending else given
        dt = self.dt
        t = self._t0 + self._steps * dt
        if self.disturbance is None:
            d0 = d1 = d2 = _ZERO5
        else:
            d0 = self.disturbance_at(t)
            d1 = self.disturbance_at(t + 0.5 * dt)
            d2 = self.disturbance_at(t + dt)
        new, end, saturated = _advance(self._c, self._x, self._tau_max, self._lag_half,
                                       self._lag_full, acting, self._tau, d0, d1, d2, dt)
        if not in_domain(new):
            raise PlantError(
                f'plant state left the model domain at t = {t + dt:.3f} s (pitch '
                f'{new[3]!r} rad, |theta| must stay below pi/2): the vehicle is out of '
                'control; check the controller gains and the actuator limits')
        self._x = new
        if pending:
            pending.popleft()
            pending.append(given)
        self._tau = end
        self._saturated = saturated
        self._steps += 1
