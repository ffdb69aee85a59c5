"""
Tuning of the PID baseline by Skogestad's SIMC rules on the nominal model.

Each velocity channel of eq. (3), linearised at the helix cruise ``nu0``, is a first-order
lag ``m e_dot = -d_lin e + tau`` with ``d_lin = d + 2 d_2 |nu0|`` and ``tau1 = m / d_lin``;
SIMC (J. Process Control 13, 2003) gives the PI controller ``K_c = m / (tau_c + theta)``,
``T_i = min(tau1, 4 (tau_c + theta))`` and no derivative action. Decision: for a fair
comparison ``K_P`` equals the ARC/RC ``K_D`` (same stiffness, same share of the sampled-data
margin), which fixes ``tau_c + theta = m / K_D``; the anti-windup uses ``T_t = T_i``.
Resulting gains and the derivative trial: doc/controller.md, section 4.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from larc_common.frames import Vector3
from larc_dynamics_ctrl.model import KnownModel, ParameterSet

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
