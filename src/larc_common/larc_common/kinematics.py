"""
Zero-roll ZYX kinematics, ``R(theta, psi) = Rz(psi) Ry(theta)``: seed eqs. (1) and (5).

``R`` maps a frame's vectors into NED, where the frame is the body (FSD) of the vehicle or
the Serret-Frenet frame of the path, with pitch ``theta`` and yaw ``psi`` [rad]. Plain floats
for the 10 ms hot path; where a caller needs the sines and cosines anyway, it passes them.
"""

from __future__ import annotations

from math import cos, sin
from typing import Any

from larc_common import kernels
from larc_common.frames import Vector3
from larc_common.lanes import SCALAR
from larc_common.state import Eta

# Each expression keeps its operation order: the graph and the embedded runner, and the
# tests, compare these results bit for bit.


@kernels.helper
def eta_rate(cos_theta: float, sin_theta: float, cos_psi: float, sin_psi: float, u: float,
             v: float, w: float, q: float, r: float) -> Eta:
    """
    Return ``eta' = J(eta) nu`` of eq. (1): NED velocity [m/s], pitch and yaw rates [rad/s].

    ``(x', y', z') = R(theta, psi) (u, v, w)``, ``theta' = q``, ``psi' = r / cos(theta)``,
    for the body velocity ``nu = (u, v, w, q, r)`` [m/s, rad/s].
    """
    return (cos_psi * cos_theta * u - sin_psi * v + cos_psi * sin_theta * w,
            sin_psi * cos_theta * u + cos_psi * v + sin_psi * sin_theta * w,
            -sin_theta * u + cos_theta * w,
            q,
            r / cos_theta)


@kernels.helper
def frame_from_ned_rows(theta: float, psi: float, xp: Any = SCALAR
                        ) -> tuple[Vector3, Vector3, Vector3]:
    """
    Return the rows of ``R(theta, psi)^T`` (``R_I^F`` of eq. (5)), which maps NED into the frame.

    Row 0 is the frame's x axis in NED (the path tangent), row 1 its y axis (horizontal, to
    starboard), row 2 its z axis (down for a level frame). ``xp``: floats or arrays of lanes
    (:mod:`larc_common.lanes`).
    """
    ct, st = xp.cos(theta), xp.sin(theta)
    cp, sp = xp.cos(psi), xp.sin(psi)
    return ((cp * ct, sp * ct, -st), (-sp, cp, 0.0), (cp * st, sp * st, ct))


@kernels.helper
def angular_velocity_in_frame(theta: float, theta_rate: float, psi_rate: float) -> Vector3:
    """
    Return the frame's angular velocity in its own axes [rad/s] for Euler rates [rad/s].

    ``(-sin(theta) psi', theta', cos(theta) psi')``; eq. (1) inverts its last two components,
    ``theta' = q``, ``psi' = r / cos(theta)``.
    """
    return (-sin(theta) * psi_rate, theta_rate, cos(theta) * psi_rate)


def angular_rates_in_ned(psi: float, theta_rate: float, psi_rate: float, theta_accel: float,
                         psi_accel: float, xp: Any = SCALAR) -> tuple[Vector3, Vector3]:
    """
    Return the frame's angular velocity [rad/s] and its derivative [rad/s^2], both in NED.

    ``omega = (-sin(psi) theta', cos(psi) theta', psi')`` and ``omega'``, from the Euler
    rates [rad/s] and accelerations [rad/s^2]; :func:`euler_rates_from_ned` inverts it.
    ``xp``: floats or arrays of lanes (:mod:`larc_common.lanes`).
    """
    sp, cp = xp.sin(psi), xp.cos(psi)
    return ((-sp * theta_rate, cp * theta_rate, psi_rate),
            (-cp * psi_rate * theta_rate - sp * theta_accel,
             -sp * psi_rate * theta_rate + cp * theta_accel, psi_accel))


def euler_rates_from_ned(psi: float, omega: Vector3, omega_rate: Vector3,
                         xp: Any = SCALAR) -> tuple[float, float, float, float]:
    """
    Return ``(theta', psi', theta'', psi'')`` of the NED angular velocity and its derivative.

    The inverse of :func:`angular_rates_in_ned` [rad/s, rad/s^2]: ``theta' = -sin(psi)
    omega_x + cos(psi) omega_y``, ``psi' = omega_z``, and the same rows on ``omega'``
    (the ``psi' theta'`` terms of ``omega'`` cancel there). ``xp``: floats or arrays of
    lanes (:mod:`larc_common.lanes`).
    """
    sp, cp = xp.sin(psi), xp.cos(psi)
    return (-sp * omega[0] + cp * omega[1], omega[2],
            -sp * omega_rate[0] + cp * omega_rate[1], omega_rate[2])
