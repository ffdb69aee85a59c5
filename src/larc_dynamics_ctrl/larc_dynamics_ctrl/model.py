"""
Parameter-affine model of the actuated channels (surge, pitch, yaw): seed eq. (9).

Per channel ``m_ii nu_dot_i = Phi_i Theta_i + g0_i + tau_i + tau_d,i`` (eq. (3) with the
simulator's corrected hydrostatics), ``Phi_i = (coupling, -velocity, -|velocity| velocity)``
and ``Theta_i = (c_i, d_i, d_ii)``: nine estimated coefficients (:data:`PARAMETER_NAMES`,
:data:`PARAMETER_UNITS`). Known (:class:`KnownModel`): ``M = diag(m11, m55, m66)``, the
hydrostatics ``g0 = -g(eta2)`` [N, N m] and the actuator limits. The choices:
``src/larc_dynamics_ctrl/doc/controller.md``, section 1.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import math

from larc_common.frames import Vector3

CHANNELS = ('surge', 'pitch', 'yaw')
"""The actuated channels, in the order of every 3-vector of this package."""

PER_CHANNEL = 3
"""Estimated coefficients per channel."""

PARAMETER_NAMES = ('c_u', 'd_u', 'd_uu', 'c_q', 'd_q', 'd_qq', 'c_r', 'd_r', 'd_rr')
"""The estimated coefficients Theta, three per channel, in the order of the regressor."""

PARAMETER_UNITS = ('kg', 'kg/s', 'kg/m', 'kg', 'N m s', 'N m s^2', 'kg', 'N m s', 'N m s^2')
"""Units of :data:`PARAMETER_NAMES`."""


@dataclass(frozen=True)
class KnownModel:
    """
    The part of the model the controller takes as known (SI units).

    Attributes
    ----------
    m11, m55, m66
        Inertia including added mass of surge [kg], pitch and yaw [kg m^2]: the diagonal
        ``M`` of eq. (9).
    weight, buoyancy
        W and B [N].
    restoring_moment
        ``z_G W - z_B B`` [N m], > 0 when the centre of gravity lies below the centre of
        buoyancy.
    tau1_max, tau2_max, tau3_max
        Actuator limits of Assumption 2: thrust [N], pitch and yaw moments [N m].

    """

    m11: float
    m55: float
    m66: float
    weight: float
    buoyancy: float
    restoring_moment: float
    tau1_max: float
    tau2_max: float
    tau3_max: float

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, float) and math.isfinite(value)):
                raise ValueError(f'{f.name} must be a finite float, got {value!r}')
            if f.name not in ('restoring_moment',) and value <= 0.0:
                raise ValueError(f'{f.name} must be positive, got {value!r}')

    @property
    def inertia(self) -> Vector3:
        """``diag(M)`` = (m11 [kg], m55 [kg m^2], m66 [kg m^2])."""
        return (self.m11, self.m55, self.m66)

    @property
    def tau_max(self) -> Vector3:
        """Actuator limits (N, N m, N m)."""
        return (self.tau1_max, self.tau2_max, self.tau3_max)

    def hydrostatics(self, theta: float) -> Vector3:
        """Return ``g0(eta2)`` of eq. (9) at pitch ``theta`` [rad]: (N, N m, N m)."""
        s = math.sin(theta)
        return (-(self.weight - self.buoyancy) * s, -self.restoring_moment * s, 0.0)


@dataclass(frozen=True)
class ParameterSet:
    """
    Nominal values and physical bounds of the coefficients of :data:`PARAMETER_NAMES`.

    Attributes
    ----------
    nominal, minimum, maximum
        Nine values each, in the order and units of :data:`PARAMETER_NAMES`; every nominal
        value lies within its bounds.

    """

    nominal: tuple[float, ...]
    minimum: tuple[float, ...]
    maximum: tuple[float, ...]

    def __post_init__(self) -> None:
        n = len(PARAMETER_NAMES)
        if not len(self.nominal) == len(self.minimum) == len(self.maximum) == n:
            raise ValueError(f'a parameter set needs {n} nominal values, minima and maxima')
        for name, nom, low, high in zip(PARAMETER_NAMES, self.nominal, self.minimum,
                                        self.maximum, strict=True):
            if not all(math.isfinite(x) for x in (nom, low, high)):
                raise ValueError(f'{name}: bounds and nominal value must be finite')
            if not low <= nom <= high:
                raise ValueError(f'{name}: nominal value {nom!r} must lie within its bounds '
                                 f'[{low!r}, {high!r}]')

    def channel(self, index: int) -> tuple[Vector3, Vector3, Vector3]:
        """Return (nominal, minimum, maximum) of channel ``index`` (0 surge, 1 pitch, 2 yaw)."""
        start = PER_CHANNEL * index

        def three(values: tuple[float, ...]) -> Vector3:
            a, b, c = values[start:start + PER_CHANNEL]
            return (a, b, c)
        return three(self.nominal), three(self.minimum), three(self.maximum)


def regressor(nu: tuple[float, float, float, float, float]) -> tuple[float, ...]:
    """
    Return the nine entries of ``Phi(nu, eta2)`` of eq. (9), channel by channel.

    Parameters
    ----------
    nu
        Body velocity ``(u, v, w, q, r)`` [m/s, rad/s].

    Returns
    -------
    tuple of float
        ``(v r - w q, -u, -|u| u, u w, -q, -|q| q, -u v, -r, -|r| r)``; the dot product of
        each consecutive triple with the matching triple of Theta is a force [N] or moment
        [N m]. The hydrostatics are not in Phi: they are known (``g0``).

    """
    u, v, w, q, r = nu
    return (v * r - w * q, -u, -abs(u) * u, u * w, -q, -abs(q) * q, -u * v, -r, -abs(r) * r)


def model_acceleration(known: KnownModel, theta: tuple[float, ...], pitch: float,
                       nu: tuple[float, float, float, float, float],
                       tau: Vector3) -> Vector3:
    """
    Return ``M^-1 (Phi Theta + g0 + tau)``: (u_dot [m/s^2], q_dot, r_dot [rad/s^2]).

    The model's prediction of eq. (9) without disturbance, for the coefficients ``theta``
    (:data:`PARAMETER_NAMES`), pitch [rad], body velocity and input (N, N m).
    """
    phi = regressor(nu)
    g0 = known.hydrostatics(pitch)
    out = []
    for i, m in enumerate(known.inertia):
        row = range(PER_CHANNEL * i, PER_CHANNEL * (i + 1))
        force = sum(phi[j] * theta[j] for j in row)
        out.append((force + g0[i] + tau[i]) / m)
    return (out[0], out[1], out[2])
