"""
Derivation of the vehicle coefficients from the seed's Table 2.

The seed gives no hydrodynamic coefficients, only the hull: 396 x 300 x 122 mm, 4 kg, 39.2 N
buoyancy. This module turns those numbers and the stated assumptions of
:class:`HullDescription` into every coefficient of
:class:`~auv_sim_node.vehicle.VehicleParameters` by textbook formulas: an equivalent prolate
spheroid with Lamb's added-mass factors, axial and crossflow drag, stern-plane lift
(Helmbold) and hydrostatics. Formulas, values and what they mean for control:
doc/vehicle_parameters.md. Run ``python3 -m auv_sim_node.hydrodynamics`` to print them and
the YAML block kept in ``config/auv_sim.yaml``; a test keeps the two equal.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
import math

from auv_sim_node.vehicle import VehicleParameters


@dataclass(frozen=True)
class HullDescription:
    """
    Table 2 of the seed plus the assumptions of the derivation (SI units).

    Why each assumption has its value: doc/vehicle_parameters.md, "Assumptions beyond Table 2".

    Attributes
    ----------
    mass, length, width, height, buoyancy
        Seed Table 2: 4 kg, 0.396 m, 0.300 m, 0.122 m, 39.2 N.
    water_density, gravity
        1025 kg/m^3 (sea water: net-cages are at sea), 9.81 m/s^2.
    bg
        Centre of gravity below the centre of buoyancy [m]: 10 mm of ballast.
    drag_coefficient
        Axial drag coefficient on the frontal area pi b^2 [-]: 0.42, the REMUS 100 value.
    crossflow_drag_coefficient
        2-D crossflow drag coefficient of a circular section [-]: Hoerner's 1.2.
    surge_time_constant
        ``T_surge`` of the linear surge damping ``d_u = m11 / T_surge`` [s]: 20 s.
    plane_chord, plane_lever_arm
        Stern planes (cruciform, spanning what the width leaves beside the hull): 50 mm
        chord, 0.17 m from the centre of gravity.
    plane_max_lift_coefficient
        Stall lift coefficient of the planes [-]: 1.2.
    design_speed
        ``U_0`` [m/s]: the seed's helix, eq. (22), 9.7 m x 2 pi / 45 s = 1.354 m/s.
    top_speed
        The speed the maximum thrust sustains [m/s]: 2.0.

    """

    mass: float = 4.0
    length: float = 0.396
    width: float = 0.300
    height: float = 0.122
    buoyancy: float = 39.2
    water_density: float = 1025.0
    gravity: float = 9.81
    bg: float = 0.010
    drag_coefficient: float = 0.42
    crossflow_drag_coefficient: float = 1.2
    surge_time_constant: float = 20.0
    plane_chord: float = 0.05
    plane_lever_arm: float = 0.17
    plane_max_lift_coefficient: float = 1.2
    design_speed: float = 9.7 * 2.0 * math.pi / 45.0
    top_speed: float = 2.0


def lamb_k_factors(a: float, b: float) -> tuple[float, float, float]:
    """
    Lamb's added-mass factors ``(k1, k2, k')`` of a prolate spheroid, semi-axes a > b.

    With eccentricity ``e = sqrt(1 - (b/a)^2)`` (Fossen 2021, Sec. 8.4.2)::

        alpha0 = 2 (1 - e^2) / e^3 (1/2 ln((1 + e)/(1 - e)) - e)
        beta0  = 1 / e^2 - (1 - e^2) / (2 e^3) ln((1 + e)/(1 - e))
        k1 = alpha0 / (2 - alpha0),   k2 = beta0 / (2 - beta0)
        k' = e^4 (beta0 - alpha0) / ((2 - e^2) (2 e^2 - (2 - e^2)(beta0 - alpha0)))
    """
    if not a > b > 0.0:
        raise ValueError(f'a prolate spheroid needs a > b > 0, got a={a!r}, b={b!r}')
    e = math.sqrt(1.0 - (b / a) ** 2)
    log_term = math.log((1.0 + e) / (1.0 - e))
    alpha0 = 2.0 * (1.0 - e * e) / e**3 * (0.5 * log_term - e)
    beta0 = 1.0 / e**2 - (1.0 - e * e) / (2.0 * e**3) * log_term
    k1 = alpha0 / (2.0 - alpha0)
    k2 = beta0 / (2.0 - beta0)
    k_prime = e**4 * (beta0 - alpha0) / (
        (2.0 - e * e) * (2.0 * e * e - (2.0 - e * e) * (beta0 - alpha0)))
    return k1, k2, k_prime


def derivation_steps(hull: HullDescription) -> dict[str, float]:
    """Every intermediate quantity of the derivation, by name (SI units)."""
    rho, g = hull.water_density, hull.gravity
    steps: dict[str, float] = {}
    steps['volume'] = volume = hull.buoyancy / (rho * g)
    steps['a'] = a = hull.length / 2.0
    steps['b'] = b = math.sqrt(3.0 * volume / (4.0 * math.pi * a))
    k1, k2, k_prime = lamb_k_factors(a, b)
    steps.update(k1=k1, k2=k2, k_prime=k_prime)
    steps['fluid_mass'] = m_f = rho * volume
    steps['inertia_rigid'] = inertia = hull.mass * (a * a + b * b) / 5.0
    steps['inertia_fluid'] = inertia_f = m_f * (a * a + b * b) / 5.0
    steps['m11'] = m11 = hull.mass + k1 * m_f
    steps['m22'] = hull.mass + k2 * m_f
    steps['m33'] = hull.mass + k2 * m_f
    steps['m55'] = inertia + k_prime * inertia_f
    steps['m66'] = inertia + k_prime * inertia_f
    steps['frontal_area'] = frontal = math.pi * b * b
    steps['side_area'] = side = math.pi / 4.0 * hull.length * hull.height
    steps['plan_area'] = plan = math.pi / 4.0 * hull.length * hull.width
    half_rho_cdc = 0.5 * rho * hull.crossflow_drag_coefficient
    steps['d_uu'] = d_uu = 0.5 * rho * hull.drag_coefficient * frontal
    steps['d_vv'] = half_rho_cdc * side
    steps['d_ww'] = half_rho_cdc * plan
    steps['d_qq'] = half_rho_cdc * 4.0 / 15.0 * hull.width * a**4
    steps['d_rr'] = half_rho_cdc * 4.0 / 15.0 * hull.height * a**4
    steps['plane_span'] = span = (hull.width - 2.0 * b) / 2.0
    steps['plane_area'] = area = 2.0 * span * hull.plane_chord
    steps['plane_aspect_ratio'] = aspect = (2.0 * span) ** 2 / area
    steps['lift_slope'] = lift_slope = math.pi * aspect / (
        1.0 + math.sqrt(1.0 + (aspect / 2.0) ** 2))
    steps['d_u'] = d_u = m11 / hull.surge_time_constant
    steps['d_v'] = d_v = 0.5 * rho * hull.design_speed * area * lift_slope
    steps['d_w'] = d_v
    steps['d_q'] = d_v * hull.plane_lever_arm**2
    steps['d_r'] = d_v * hull.plane_lever_arm**2
    steps['weight'] = weight = hull.mass * g
    steps['buoyancy'] = hull.buoyancy
    steps['restoring_moment'] = weight * hull.bg
    steps['tau1_max'] = d_u * hull.top_speed + d_uu * hull.top_speed**2
    moment = (0.5 * rho * hull.design_speed**2 * area * hull.plane_max_lift_coefficient
              * hull.plane_lever_arm)
    steps['tau2_max'] = moment
    steps['tau3_max'] = moment
    return steps


def derive_vehicle_parameters(hull: HullDescription | None = None) -> VehicleParameters:
    """Return the coefficient set for ``hull`` (the seed's vehicle by default)."""
    steps = derivation_steps(hull or HullDescription())
    return VehicleParameters(**{name: steps[name] for name in VehicleParameters.names()})


def rounded(value: float, digits: int = 5) -> float:
    """``value`` rounded to ``digits`` significant digits, as written to the YAML file."""
    if value == 0.0:
        return 0.0
    return round(value, digits - 1 - math.floor(math.log10(abs(value))))


def main() -> None:
    """Print the derivation and the ``vehicle:`` YAML block."""
    hull = HullDescription()
    print('# Hull description (seed Table 2 and assumptions):')
    for name, value in asdict(hull).items():
        print(f'#   {name:28s} {value:.6g}')
    print('# Derivation:')
    for name, value in derivation_steps(hull).items():
        print(f'#   {name:28s} {value:.6g}')
    print('vehicle:')
    for name, value in asdict(derive_vehicle_parameters(hull)).items():
        print(f'  {name}: {rounded(value)!r}')


if __name__ == '__main__':
    main()
