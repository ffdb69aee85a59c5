"""
Plain data types that cross node boundaries inside the cores.

Units and frames: positions in metres in the NED world frame (x north, y east, z down),
attitude as pitch ``theta`` and yaw ``psi`` in radians (ZYX Euler angles with zero roll),
velocities in the body frame FSD (x forward, y starboard, z down) in m/s and rad/s.
"""

from __future__ import annotations

from dataclasses import dataclass

from larc_common.records import slot_init

Eta = tuple[float, float, float, float, float]
"""Pose ``(x, y, z, theta, psi)``: NED position [m], pitch and yaw [rad]."""

Nu = tuple[float, float, float, float, float]
"""Body velocity ``(u, v, w, q, r)``: FSD linear [m/s] and pitch, yaw rates [rad/s]."""

Wrench5 = tuple[float, float, float, float, float]
"""Generalised force in the 5 DOF ``(X, Y, Z, M, N)``: FSD forces [N], moments [N m]."""


@slot_init
@dataclass(frozen=True, slots=True)
class VehicleState:
    """Pose and velocity of the vehicle at time ``t`` [s]."""

    t: float
    eta: Eta
    nu: Nu


@slot_init
@dataclass(frozen=True, slots=True)
class WrenchCommand:
    """
    The three actuated inputs of the vehicle.

    Attributes
    ----------
    tau1
        Propeller thrust along body x [N].
    tau2
        Stern-plane pitch moment about body y [N m] (positive raises the nose).
    tau3
        Stern-plane yaw moment about body z [N m] (positive turns to starboard).

    """

    tau1: float
    tau2: float
    tau3: float
