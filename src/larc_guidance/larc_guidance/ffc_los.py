"""
Feedforward-compensated line-of-sight guidance (FFC-LOS), seed Sec. 3.1, eqs. (5)-(8).

The kinematic loop turns the vehicle's position error relative to the desired trajectory
into the velocity setpoint ``(u_d, q_d, r_d)`` of the dynamic controller, and its time
derivative.

Errors (eq. (5)). With ``R_I^F = (Rz(psi_d) Ry(theta_d))^T`` the rotation from NED into the
Serret-Frenet frame of the path (x along-track, y cross-track to starboard, z normal), the
raw tracking error is ``e_raw = R_I^F (p - p_d)`` and guidance works on the adjusted error::

    e = (x'_e, y'_e, z'_e) = e_raw + eta_ILC(t)

**Sign convention of the feedforward (one place, here).** As printed, eq. (5) subtracts
``eta_ILC`` from the error and eq. (8) adds it back inside the LOS angles, so the
feedforward cancels out of the LOS angles and enters the feedback terms with the sign that,
with eq. (4)'s positive learning gain, makes the next trial repeat the error more. This
implementation *adds* ``eta_ILC`` to the error, once, and uses the adjusted error everywhere
(LOS angles and feedback terms alike). With eq. (4)'s positive learning gain (the learner
applies ``eta_ILC,j+1 = Q (eta_ILC,j + L_s e_raw,j)``, see :mod:`ilc_learner.update`), a
vehicle that ran 0.1 m to starboard in
trial j is made to believe it is further to starboard in trial j + 1, steers more to port,
and the error shrinks (proved by the learner's convergence test and by
``test_ffc_los.py``).

LOS angles (eq. (8)), with look-ahead distances ``Delta_y``, ``Delta_z``::

    psi_los   = atan(-y'_e / Delta_y)
    theta_los = atan( z'_e / Delta_z)

The seed prints ``atan(-z'_e / Delta_z)``; in NED with nose-up-positive pitch, a vehicle
below the path (``z'_e > 0``) must pitch up, so the sign here is ``+`` (tested).

Velocity setpoint (eq. (7), completed). The seed's ``r_d = -k_y y'_e - k_psi psi_e`` and
``q_d = -k_z z'_e - k_theta theta_e`` lack the feedforward of the path's own turning rate,
which leaves a steady cross-track error on every turn of the spiral, and its
``u_d = U_d cos(psi_los) cos(theta_los)`` cannot remove an along-track error, which Table 3
reports small. From the error kinematics (eq. (6)) and ``V = |e|^2 / 2 + (psi~^2 +
theta~^2) / 2``::

    psi~   = wrap(psi_rel - psi_los),  theta~ = theta_rel - theta_los
    u_d = (U_d - k_x x'_e) / (cos(psi_los) cos(theta_los))        clamped to [u_min, u_max]
    q_d = theta_d' + theta_los' - k_theta theta~ + k_z z'_e          clamped to +-q_max
    r_d = cos(theta) (psi_d' + psi_los' - k_psi psi~ - k_y y'_e)    clamped to +-r_max

where ``psi_rel = psi_e`` and ``theta_rel = theta_e`` are the attitude errors defined below
(so sideslip and angle of attack are compensated), ``k_y y'_e`` and ``k_z z'_e`` are the
seed's cross-track terms (they cancel the cross terms of ``V'``; ``+k_z`` where the seed
prints ``-k_z``, for the same NED sign as ``theta_los``), and the LOS-angle rates
are computed from the error kinematics with the measured velocity, never by differentiating
a measured signal.

Attitude errors (eq. (6), the metrics and the logs): the direction of the vehicle's velocity
against the path angles, ``psi_e = wrap(chi - psi_d)`` and ``theta_e = gamma - theta_d`` in
``(-pi, pi]``, where the course ``chi = psi + beta`` and the flight-path angle
``gamma = theta - alpha`` include sideslip ``beta`` and angle of attack ``alpha``; exactly,
they are the azimuth and elevation of ``R_I^F p'`` in the path frame. This is the seed's
definition: eq. (6) has ``psi_e' = r / cos(theta) + beta' - psi_d'`` and
``y'_e' = U sin(psi_e) cos(theta_e) - ...``, which hold for the velocity direction, not for
the heading (a vehicle crabbing against a side current keeps its course on the path with its
nose off it). Below ``min_course_speed`` the velocity direction is undefined and heading and
pitch stand in for it.

Desired acceleration. The controller needs ``d/dt (u_d, q_d, r_d)``; the raw commands are
passed through a critically damped second-order command filter (natural frequency
``filter_frequency``), integrated exactly, whose state is the published setpoint and whose
derivative state is the published acceleration (command-filtered backstepping, Farrell et al.
2009): no numerical differentiation anywhere.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from larc_common.frames import Vector3, wrap_to_pi
from larc_common.kinematics import angular_velocity_in_frame, eta_rate, frame_from_ned_rows
from larc_common.state import VehicleState
from larc_guidance.profile import FeedforwardProfile
from larc_guidance.trajectory import ReferenceSample


@dataclass(frozen=True)
class GuidanceGains:
    """
    Gains and limits of FFC-LOS (SI units, radians).

    Attributes
    ----------
    k_x, k_y, k_z
        Position error gains [1/s, rad/(s m), rad/(s m)]: the seed's
        ``K_p = diag(0.6, 0.6, 1.0)``.
    k_theta, k_psi
        Flight-path and course error gains [1/s]. The seed gives none; 5.0 separates the
        time scales of the cascade: the LOS convergence ``U_d / Delta`` = 0.68 1/s, the
        attitude loop at 5 1/s, the command filter at 30 rad/s and the rate loop of the
        controller (``K_D / m55`` ~ 160 rad/s), each a factor 5-7 above the one before.
        The angle of attack and sideslip that the seed's heave and sway disturbances cause
        (0.9-2 rad/s) then fall inside the attitude loop's bandwidth. With 1.0 the attitude
        loop sits only 1.5x above the LOS loop and lets them through: on the seed scenario
        (ARC, 30 % model error) the total MAE of Table 3 is 4.43 with 1.0 and 0.96 with 5.0
        (``test/test_system.py`` keeps the ratio).
    lookahead_y, lookahead_z
        LOS look-ahead distances ``Delta_y``, ``Delta_z`` [m]: 2.0 m, five hull lengths,
        about 1.5 s of travel at the route speed.
    u_min, u_max
        Surge setpoint limits [m/s].
    q_max, r_max
        Pitch and yaw rate setpoint limits [rad/s].
    min_course_speed
        Below this speed [m/s] heading and pitch replace the velocity direction.
    filter_frequency
        Natural frequency of the command filter [rad/s]: 30 rad/s, six times the attitude
        gains (so its lag does not eat their phase margin) and five times below the rate loop.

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


def serret_frenet_error(position: Vector3, reference: ReferenceSample) -> Vector3:
    """Return ``R_I^F(theta_d, psi_d) (p - p_d)`` [m]: along-track, cross-track, normal."""
    return _rotate_offset(frame_from_ned_rows(reference.theta_d, reference.psi_d), position,
                          reference.position)


def _rotate_offset(rows: tuple[Vector3, Vector3, Vector3], position: Vector3,
                   origin: Vector3) -> Vector3:
    return _rotate(rows, position[0] - origin[0], position[1] - origin[1],
                   position[2] - origin[2])


def _rotate(rows: tuple[Vector3, Vector3, Vector3], x: float, y: float, z: float) -> Vector3:
    r0, r1, r2 = rows
    return (r0[0] * x + r0[1] * y + r0[2] * z, r1[0] * x + r1[1] * y + r1[2] * z,
            r2[0] * x + r2[1] * y + r2[2] * z)


def path_frame_velocity(eta: tuple[float, ...], nu: tuple[float, ...],
                        rows: tuple[Vector3, Vector3, Vector3]) -> Vector3:
    """Return the vehicle's velocity ``R_I^F p'`` in the path frame [m/s] (eq. (1))."""
    _, _, _, theta, psi = eta
    ct, st, cp, sp = math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    x_dot, y_dot, z_dot, _, _ = eta_rate(ct, st, cp, sp, nu[0], nu[1], nu[2], nu[3], nu[4])
    return _rotate(rows, x_dot, y_dot, z_dot)


def _direction_errors(d: Vector3, eta: tuple[float, ...], reference: ReferenceSample,
                      min_course_speed: float) -> tuple[float, float]:
    if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= min_course_speed * min_course_speed:
        return math.atan2(-d[2], math.hypot(d[0], d[1])), math.atan2(d[1], d[0])
    return wrap_to_pi(eta[3] - reference.theta_d), wrap_to_pi(eta[4] - reference.psi_d)


def attitude_errors(eta: tuple[float, ...], nu: tuple[float, ...], reference: ReferenceSample,
                    min_course_speed: float = 0.2) -> tuple[float, float]:
    """
    Return ``(theta_e, psi_e)`` [rad]: the velocity direction against the path angles.

    ``psi_e`` is the course minus ``psi_d`` and ``theta_e`` the flight-path angle minus
    ``theta_d`` (see the module docstring), wrapped to (-pi, pi]; below
    ``min_course_speed`` [m/s] the pitch and heading errors stand in.
    """
    rows = frame_from_ned_rows(reference.theta_d, reference.psi_d)
    return _direction_errors(path_frame_velocity(eta, nu, rows), eta, reference,
                             min_course_speed)


class _CommandFilter:
    """Critically damped second-order filter ``x'' = w^2 (c - x) - 2 w x'``, exact steps."""

    def __init__(self, frequency: float) -> None:
        self.frequency = frequency
        self.value = math.nan
        self.rate = 0.0

    def update(self, command: float, dt: float) -> tuple[float, float]:
        if self.value != self.value or dt < 0.0:
            # First step, or time went back (a new trial): start at the command, at rest.
            self.value, self.rate = command, 0.0
            return self.value, self.rate
        if dt == 0.0:  # the same stamp again: the filter has not moved
            return self.value, self.rate
        w = self.frequency
        decay = math.exp(-w * dt)
        offset = self.value - command
        # e^{A dt} for A = [[0, 1], [-w^2, -2 w]] is e^{-w dt} [[1 + w dt, dt],
        # [-w^2 dt, 1 - w dt]]; the constant command shifts the equilibrium to (c, 0).
        value = decay * ((1.0 + w * dt) * offset + dt * self.rate)
        rate = decay * (-w * w * dt * offset + (1.0 - w * dt) * self.rate)
        self.value, self.rate = command + value, rate
        return self.value, self.rate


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
        g = self.gains
        x, y, z, theta, _ = state.eta
        if self.profile is None:
            eta_ilc = eta_ilc_rate = (0.0, 0.0, 0.0)
        else:
            # The feedforward lives on the trial timebase, which the reference carries.
            eta_ilc = self.profile.offset_at(reference.t)
            eta_ilc_rate = self.profile.rate_at(reference.t)
        rows = frame_from_ned_rows(reference.theta_d, reference.psi_d)
        raw = _rotate_offset(rows, (x, y, z), reference.position)
        ex, ey, ez = raw[0] + eta_ilc[0], raw[1] + eta_ilc[1], raw[2] + eta_ilc[2]

        d = path_frame_velocity(state.eta, state.nu, rows)
        theta_rel, psi_rel = _direction_errors(d, state.eta, reference, g.min_course_speed)

        # Error kinematics (eq. (6)) with the path frame's angular velocity omega_F in its
        # own axes: e' = R_I^F p' - (U_d, 0, 0) - omega_F x e.
        wx, wy, wz = angular_velocity_in_frame(reference.theta_d, reference.theta_d_rate,
                                               reference.psi_d_rate)
        # The adjusted error also moves with the feedforward (an offline-filtered signal).
        ey_dot = d[1] - (wz * ex - wx * ez) + eta_ilc_rate[1]
        ez_dot = d[2] - (wx * ey - wy * ex) + eta_ilc_rate[2]

        dy, dz = g.lookahead_y, g.lookahead_z
        psi_los = math.atan(-ey / dy)
        theta_los = math.atan(ez / dz)
        psi_los_rate = -dy * ey_dot / (dy * dy + ey * ey)
        theta_los_rate = dz * ez_dot / (dz * dz + ez * ez)
        psi_tilde = wrap_to_pi(psi_rel - psi_los)
        theta_tilde = theta_rel - theta_los

        u_cmd = (reference.speed - g.k_x * ex) / (math.cos(psi_los) * math.cos(theta_los))
        q_cmd = reference.theta_d_rate + theta_los_rate - g.k_theta * theta_tilde + g.k_z * ez
        r_cmd = math.cos(theta) * (reference.psi_d_rate + psi_los_rate - g.k_psi * psi_tilde
                                   - g.k_y * ey)
        command = (min(max(u_cmd, g.u_min), g.u_max), min(max(q_cmd, -g.q_max), g.q_max),
                   min(max(r_cmd, -g.r_max), g.r_max))
        output = GuidanceOutput(
            t=state.t, u_d=command[0], q_d=command[1], r_d=command[2], du_d=0.0, dq_d=0.0,
            dr_d=0.0, path_error=raw, feedforward=eta_ilc, theta_e=theta_rel, psi_e=psi_rel,
            theta_los=theta_los, psi_los=psi_los)
        return command, output

    def step(self, state: VehicleState, reference: ReferenceSample) -> GuidanceOutput:
        """
        Return the filtered setpoint, its derivative and the errors at ``state.t``.

        ``state.t`` is the odometry stamp (ROS time), which the output carries; the
        feedforward and the command filter run on the trial time ``reference.t``.
        """
        command, raw = self.raw_command(state, reference)
        dt = reference.t - self._last_t if self._last_t == self._last_t else 0.0
        self._last_t = reference.t
        (u_d, du_d), (q_d, dq_d), (r_d, dr_d) = (
            f.update(c, dt) for f, c in zip(self._filters, command, strict=True))
        return GuidanceOutput(
            t=state.t, u_d=u_d, q_d=q_d, r_d=r_d, du_d=du_d, dq_d=dq_d, dr_d=dr_d,
            path_error=raw.path_error, feedforward=raw.feedforward, theta_e=raw.theta_e,
            psi_e=raw.psi_e, theta_los=raw.theta_los, psi_los=raw.psi_los)
