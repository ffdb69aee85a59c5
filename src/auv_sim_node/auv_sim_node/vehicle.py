"""
Coefficients of the 5-DOF model of the torpedo AUV (seed eq. (3)).

Units: masses [kg], inertias [kg m^2], linear damping [kg/s] (translation) and [N m s]
(rotation), quadratic damping [kg/m] and [N m s^2], forces [N], moments [N m].
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import math


@dataclass(frozen=True)
class VehicleParameters:
    """
    Rigid-body plus added inertia, damping, hydrostatics and actuator limits.

    The seed's values are derived in :mod:`auv_sim_node.hydrodynamics`.

    Attributes
    ----------
    m11, m22, m33
        Surge, sway and heave inertia including added mass [kg].
    m55, m66
        Pitch and yaw inertia including added inertia [kg m^2].
    d_u, d_v, d_w, d_q, d_r
        Linear damping, force = -d * velocity [kg/s; N m s for q, r].
    d_uu, d_vv, d_ww, d_qq, d_rr
        Quadratic damping, force = -d * |velocity| * velocity [kg/m; N m s^2 for q, r].
    weight, buoyancy
        W = m g and B = rho g V [N].
    restoring_moment
        z_G W - z_B B [N m]: positive when the centre of gravity lies below the centre of
        buoyancy (z is down), giving the pitch moment -(z_G W - z_B B) sin(theta).
    tau1_max, tau2_max, tau3_max
        Actuator limits |tau_i| <= tau_i,max: thrust [N], pitch and yaw moments [N m].

    """

    m11: float
    m22: float
    m33: float
    m55: float
    m66: float
    d_u: float
    d_v: float
    d_w: float
    d_q: float
    d_r: float
    d_uu: float
    d_vv: float
    d_ww: float
    d_qq: float
    d_rr: float
    weight: float
    buoyancy: float
    restoring_moment: float
    tau1_max: float
    tau2_max: float
    tau3_max: float

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, float) or not math.isfinite(value):
                raise ValueError(f'vehicle parameter {f.name} must be a finite float, '
                                 f'got {value!r}')
            if f.name.startswith(('m', 'tau')) and value <= 0.0:
                raise ValueError(f'vehicle parameter {f.name} must be positive, got {value!r}')
            if f.name.startswith('d_') and value < 0.0:
                raise ValueError(f'damping {f.name} must be non-negative (a negative value '
                                 f'feeds energy into the vehicle), got {value!r}')

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Field names, in declaration order."""
        return tuple(f.name for f in fields(cls))

    def tau_max(self) -> tuple[float, float, float]:
        """Return the three actuator limits (N, N m, N m)."""
        return (self.tau1_max, self.tau2_max, self.tau3_max)
