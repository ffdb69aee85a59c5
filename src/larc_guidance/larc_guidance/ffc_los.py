"""
Feedforward-compensated line-of-sight guidance (FFC-LOS), seed Sec. 3.1, eqs. (5)-(8).

Position error against the path in, velocity setpoint ``(u_d, q_d, r_d)`` [m/s, rad/s] and
its derivative out. Path-frame error ``e = R_I^F (p - p_d) + eta_ILC`` [m] (eq. (5); the
feedforward is added once and used everywhere, the sign the learner's positive gain needs),
LOS angles ``psi_los = atan(-y'_e / Delta_y)``, ``theta_los = atan(z'_e / Delta_z)`` [rad]
(eq. (8), ``+`` for NED), eq. (7) completed with the path's turning rates, attitude errors
of the velocity direction (eq. (6)), and an exact command filter for the derivative.
Derivations and the seed's misprints: ``src/larc_guidance/doc/ffc_los.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

from larc_common import kernels
from larc_common.frames import Vector3, wrap_to_pi
from larc_common.kinematics import angular_velocity_in_frame, eta_rate, frame_from_ned_rows
from larc_common.lanes import SCALAR
from larc_common.records import slot_init
from larc_common.state import VehicleState
from larc_guidance.profile import FeedforwardProfile
from larc_guidance.trajectory import ReferenceSample


@dataclass(frozen=True)
class GuidanceGains:
    """
    Gains and limits of FFC-LOS (SI units, radians; the choices: ``doc/guidance.md``).

    Attributes
    ----------
    k_x, k_y, k_z
        Position error gains [1/s, rad/(s m), rad/(s m)]: the seed's
        ``K_p = diag(0.6, 0.6, 1.0)``.
    k_theta, k_psi
        Flight-path and course error gains [1/s] (the seed gives none).
    lookahead_y, lookahead_z
        LOS look-ahead distances ``Delta_y``, ``Delta_z`` [m].
    u_min, u_max
        Surge setpoint limits [m/s].
    q_max, r_max
        Pitch and yaw rate setpoint limits [rad/s].
    min_course_speed
        Below this speed [m/s] heading and pitch replace the velocity direction.
    filter_frequency
        Natural frequency of the command filter [rad/s].

    """

    k_x: float = 0.6
    k_y: float = 0.6
    k_z: float = 1.0
    k_theta: float = 5.0
    k_psi: float = 5.0
    lookahead_y: float = 2.0
    lookahead_z: float = 2.0
    u_min: float = 0.0
    u_max: float = 2.0
    q_max: float = 0.5
    r_max: float = 0.5
    min_course_speed: float = 0.2
    filter_frequency: float = 30.0

    def __post_init__(self) -> None:
        for name in ('k_x', 'k_y', 'k_z', 'k_theta', 'k_psi', 'u_min'):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) >= 0.0):
                raise ValueError(f'guidance gain {name} must be >= 0, got {getattr(self, name)!r}')
        for name in ('lookahead_y', 'lookahead_z', 'u_max', 'q_max', 'r_max',
                     'min_course_speed', 'filter_frequency'):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0.0):
                raise ValueError(f'guidance parameter {name} must be > 0, '
                                 f'got {getattr(self, name)!r}')
        if self.u_min >= self.u_max:
            raise ValueError(f'u_min ({self.u_min}) must be below u_max ({self.u_max})')


@slot_init
@dataclass(frozen=True, slots=True)
class GuidanceOutput:
    """
    One guidance step.

    Attributes
    ----------
    u_d, q_d, r_d
        Filtered velocity setpoint [m/s, rad/s, rad/s].
    du_d, dq_d, dr_d
        Its time derivative [m/s^2, rad/s^2, rad/s^2].
    path_error
        Raw Serret-Frenet error ``R_I^F (p - p_d)`` (along, cross, normal) [m].
    feedforward
        ``eta_ILC(t)`` applied [m].
    theta_e, psi_e
        Attitude errors: flight-path and course angles against the path angles [rad].
    theta_los, psi_los
        LOS angles of eq. (8) [rad].

    """

    t: float
    u_d: float
    q_d: float
    r_d: float
    du_d: float
    dq_d: float
    dr_d: float
    path_error: Vector3
    feedforward: Vector3
    theta_e: float
    psi_e: float
    theta_los: float
    psi_los: float


def serret_frenet_error(position: Vector3, reference: ReferenceSample,
                        xp: Any = SCALAR) -> Vector3:
    """
    Return ``R_I^F(theta_d, psi_d) (p - p_d)`` [m]: along-track, cross-track, normal.

    ``xp``: floats or arrays of lanes (:mod:`larc_common.lanes`).
    """
    return _rotate_offset(frame_from_ned_rows(reference.theta_d, reference.psi_d, xp),
                          position, reference.position)


@kernels.helper
def _rotate_offset(rows: tuple[Vector3, Vector3, Vector3], position: Vector3,
                   origin: Vector3) -> Vector3:
    return _rotate(rows, position[0] - origin[0], position[1] - origin[1],
                   position[2] - origin[2])


@kernels.helper
def _rotate(rows: tuple[Vector3, Vector3, Vector3], x: float, y: float, z: float) -> Vector3:
    r0, r1, r2 = rows
    return (r0[0] * x + r0[1] * y + r0[2] * z, r1[0] * x + r1[1] * y + r1[2] * z,
            r2[0] * x + r2[1] * y + r2[2] * z)


@kernels.helper
def path_frame_velocity(eta: tuple[float, ...], nu: tuple[float, ...],
                        rows: tuple[Vector3, Vector3, Vector3], xp: Any = SCALAR) -> Vector3:
    """Return the vehicle's velocity ``R_I^F p'`` in the path frame [m/s] (eq. (1))."""
    _, _, _, theta, psi = eta
    ct, st, cp, sp = xp.cos(theta), xp.sin(theta), xp.cos(psi), xp.sin(psi)
    x_dot, y_dot, z_dot, _, _ = eta_rate(ct, st, cp, sp, nu[0], nu[1], nu[2], nu[3], nu[4])
    return _rotate(rows, x_dot, y_dot, z_dot)


@kernels.helper
def _direction_errors(d: Vector3, eta: tuple[float, ...], theta_d: float, psi_d: float,
                      min_course_speed: float, xp: Any = SCALAR) -> tuple[float, float]:
    moving = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= min_course_speed * min_course_speed
    course = xp.atan2(-d[2], xp.hypot(d[0], d[1])), xp.atan2(d[1], d[0])
    if xp.all(moving):
        return course
    # Slow (lanes of it): the pitch and heading errors stand in, wrapped lane by lane in the
    # slow lanes only.
    still = xp.not_(moving)
    slow = (xp.wrap(eta[3] - theta_d, still), xp.wrap(eta[4] - psi_d, still))
    if not xp.any(moving):
        return slow
    return xp.where(moving, course[0], slow[0]), xp.where(moving, course[1], slow[1])


def attitude_errors(eta: tuple[float, ...], nu: tuple[float, ...], reference: ReferenceSample,
                    min_course_speed: float = 0.2, xp: Any = SCALAR) -> tuple[float, float]:
    """
    Return ``(theta_e, psi_e)`` [rad]: the velocity direction against the path angles.

    ``psi_e`` is the course minus ``psi_d`` and ``theta_e`` the flight-path angle minus
    ``theta_d`` (eq. (6), ``doc/ffc_los.md``), wrapped to (-pi, pi]; below
    ``min_course_speed`` [m/s] the pitch and heading errors stand in. ``xp``: floats or
    arrays of lanes (:mod:`larc_common.lanes`).
    """
    rows = frame_from_ned_rows(reference.theta_d, reference.psi_d, xp)
    return _direction_errors(path_frame_velocity(eta, nu, rows, xp), eta, reference.theta_d,
                             reference.psi_d, min_course_speed, xp)


Law = tuple[float, float, float, float, float, float, float, float, float, float, float,
            float]
"""FFC-LOS's gains as :func:`_ffc_los` takes them (:meth:`FfcLosGuidance._law_of`)."""


@kernels.entry
def _ffc_los(law: Law, eta: tuple[float, ...], nu: tuple[float, ...], position: Vector3,
             theta_d: float, psi_d: float, theta_d_rate: float, psi_d_rate: float,
             speed: float, eta_ilc: Vector3, eta_ilc_rate: Vector3
             ) -> tuple[float, float, float, Vector3, float, float, float, float]:
    """
    Return FFC-LOS's unfiltered ``(u_d, q_d, r_d)`` and errors for one step (a kernel).

    ``eta``, ``nu``: the odometry; ``position`` to ``speed``: the reference; ``eta_ilc`` and
    its rate: the feedforward. Returns the command, the raw path error, ``theta_e``,
    ``psi_e``, ``theta_los`` and ``psi_los``.
    """
    (min_course_speed, dy, dz, k_x, k_y, k_z, k_theta, k_psi, u_lo, u_hi, q_hi,
     r_hi) = law
    x, y, z, theta, _ = eta
    rows = frame_from_ned_rows(theta_d, psi_d)
    raw = _rotate_offset(rows, (x, y, z), position)
    ex, ey, ez = raw[0] + eta_ilc[0], raw[1] + eta_ilc[1], raw[2] + eta_ilc[2]

    d = path_frame_velocity(eta, nu, rows)
    theta_rel, psi_rel = _direction_errors(d, eta, theta_d, psi_d, min_course_speed)

    # Error kinematics (eq. (6)) with the path frame's angular velocity omega_F in its
    # own axes: e' = R_I^F p' - (U_d, 0, 0) - omega_F x e.
    wx, wy, wz = angular_velocity_in_frame(theta_d, theta_d_rate, psi_d_rate)
    # The adjusted error also moves with the feedforward (an offline-filtered signal).
    ey_dot = d[1] - (wz * ex - wx * ez) + eta_ilc_rate[1]
    ez_dot = d[2] - (wx * ey - wy * ex) + eta_ilc_rate[2]

    psi_los = math.atan(-ey / dy)
    theta_los = math.atan(ez / dz)
    psi_los_rate = -dy * ey_dot / (dy * dy + ey * ey)
    theta_los_rate = dz * ez_dot / (dz * dz + ez * ez)
    psi_tilde = wrap_to_pi(psi_rel - psi_los)
    theta_tilde = theta_rel - theta_los

    u_cmd = (speed - k_x * ex) / (math.cos(psi_los) * math.cos(theta_los))
    q_cmd = theta_d_rate + theta_los_rate - k_theta * theta_tilde + k_z * ez
    r_cmd = math.cos(theta) * (psi_d_rate + psi_los_rate - k_psi * psi_tilde - k_y * ey)
    # min(max(c, lo), hi) per channel, written out: the same values without the six
    # builtin calls.
    u_d = u_lo if u_lo > u_cmd else u_cmd
    q_d = -q_hi if -q_hi > q_cmd else q_cmd
    r_d = -r_hi if -r_hi > r_cmd else r_cmd
    if u_hi < u_d:
        u_d = u_hi
    if q_hi < q_d:
        q_d = q_hi
    if r_hi < r_d:
        r_d = r_hi
    return u_d, q_d, r_d, raw, theta_rel, psi_rel, theta_los, psi_los


class _CommandFilter:
    """Critically damped second-order filter ``x'' = w^2 (c - x) - 2 w x'``, exact steps."""

    def __init__(self, frequency: float) -> None:
        self.frequency = frequency
        self.value = math.nan
        self.rate = 0.0

    def update(self, command: float, dt: float) -> tuple[float, float]:
        self.value, self.rate = filter_step(self.value, self.rate, command, dt, self.frequency)
        return self.value, self.rate


@kernels.helper
def filter_step(value: float, rate: float, command: float, dt: float,
                frequency: float) -> tuple[float, float]:
    """
    Return the command filter's ``(value, rate)`` after ``dt`` [s] holding ``command``.

    A NaN ``value`` (the first step) or a negative ``dt`` (time went back: a new trial)
    starts the filter at the command, at rest; ``dt = 0`` (the same stamp again) leaves it.
    """
    if value != value or dt < 0.0:
        return command, 0.0
    if dt == 0.0:
        return value, rate
    w = frequency
    decay = math.exp(-w * dt)
    offset = value - command
    # e^{A dt} for A = [[0, 1], [-w^2, -2 w]] is e^{-w dt} [[1 + w dt, dt],
    # [-w^2 dt, 1 - w dt]]; the constant command shifts the equilibrium to (c, 0).
    new_value = decay * ((1.0 + w * dt) * offset + dt * rate)
    new_rate = decay * (-w * w * dt * offset + (1.0 - w * dt) * rate)
    return command + new_value, new_rate


class FfcLosGuidance:
    """
    FFC-LOS guidance with an optional ILC feedforward profile.

    Parameters
    ----------
    gains
        Gains and limits.
    trajectory_id
        Identity of the trajectory being flown; a profile made for another one is refused.
    profile
        Feedforward ``eta_ILC(t)``; None for none (ARC, LARC at iteration 0).

    """

    def __init__(self, gains: GuidanceGains, trajectory_id: str,
                 profile: FeedforwardProfile | None = None, *,
                 profile_source: str = 'the profile') -> None:
        if profile is not None:
            profile.require_trajectory(trajectory_id, source=profile_source)
        self.gains = gains
        self.trajectory_id = trajectory_id
        self.profile = profile
        self._filters = tuple(_CommandFilter(gains.filter_frequency) for _ in range(3))
        self._last_t = math.nan

    @property
    def gains(self) -> GuidanceGains:
        """Return the gains and limits in force."""
        return self._gains

    @gains.setter
    def gains(self, gains: GuidanceGains) -> None:
        self._gains = gains
        self._law = self._law_of(gains)

    @staticmethod
    def _law_of(g: GuidanceGains) -> Law:
        return (float(g.min_course_speed), float(g.lookahead_y), float(g.lookahead_z),
                float(g.k_x), float(g.k_y), float(g.k_z), float(g.k_theta), float(g.k_psi),
                float(g.u_min), float(g.u_max), float(g.q_max), float(g.r_max))

    def kernel_terms(self) -> tuple[Law, float]:
        """Return the gains as :func:`_ffc_los` takes them and the command filter's frequency."""
        return self._law, float(self._gains.filter_frequency)

    @property
    def fresh(self) -> bool:
        """Return whether no step has been taken since construction or :meth:`reset`."""
        return self._last_t != self._last_t and all(
            f.value != f.value and f.rate == 0.0 for f in self._filters)

    def reset(self) -> None:
        """Forget the command filter state (a new trial)."""
        for f in self._filters:
            f.value, f.rate = math.nan, 0.0
        self._last_t = math.nan

    def raw_command(self, state: VehicleState, reference: ReferenceSample
                    ) -> tuple[tuple[float, float, float], GuidanceOutput]:
        """
        Return the unfiltered ``(u_d, q_d, r_d)`` and the step's errors (no filter update).

        The output's setpoint fields hold the raw command and zero rates.
        """
        if self.profile is None:
            eta_ilc = eta_ilc_rate = (0.0, 0.0, 0.0)
        else:
            # The feedforward lives on the trial timebase, which the reference carries.
            eta_ilc = self.profile.offset_at(reference.t)
            eta_ilc_rate = self.profile.rate_at(reference.t)
        u_d, q_d, r_d, raw, theta_rel, psi_rel, theta_los, psi_los = _ffc_los(
            self._law, state.eta, state.nu, reference.position, reference.theta_d,
            reference.psi_d, reference.theta_d_rate, reference.psi_d_rate, reference.speed,
            eta_ilc, eta_ilc_rate)
        output = GuidanceOutput(
            t=state.t, u_d=u_d, q_d=q_d, r_d=r_d, du_d=0.0, dq_d=0.0, dr_d=0.0,
            path_error=raw, feedforward=eta_ilc, theta_e=theta_rel, psi_e=psi_rel,
            theta_los=theta_los, psi_los=psi_los)
        return (u_d, q_d, r_d), output

    def step(self, state: VehicleState, reference: ReferenceSample) -> GuidanceOutput:
        """
        Return the filtered setpoint, its derivative and the errors at ``state.t``.

        ``state.t`` is the odometry stamp (ROS time), which the output carries; the
        feedforward and the command filter run on the trial time ``reference.t``.
        """
        command, raw = self.raw_command(state, reference)
        dt = reference.t - self._last_t if self._last_t == self._last_t else 0.0
        self._last_t = reference.t
        u_filter, q_filter, r_filter = self._filters
        u_cmd, q_cmd, r_cmd = command
        u_d, du_d = u_filter.update(u_cmd, dt)
        q_d, dq_d = q_filter.update(q_cmd, dt)
        r_d, dr_d = r_filter.update(r_cmd, dt)
        return GuidanceOutput(
            t=state.t, u_d=u_d, q_d=q_d, r_d=r_d, du_d=du_d, dq_d=dq_d, dr_d=dr_d,
            path_error=raw.path_error, feedforward=raw.feedforward, theta_e=raw.theta_e,
            psi_e=raw.psi_e, theta_los=raw.theta_los, psi_los=raw.psi_los)
