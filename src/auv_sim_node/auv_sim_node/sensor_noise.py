"""Gaussian noise on the published odometry (the plant's true state is left untouched)."""

from __future__ import annotations

from dataclasses import dataclass
import random

from larc_common.state import VehicleState


@dataclass(frozen=True)
class NoiseLevels:
    """
    Standard deviations of the odometry noise.

    Attributes
    ----------
    position
        On x, y, z [m].
    attitude
        On theta, psi [rad].
    linear_velocity
        On u, v, w [m/s].
    angular_velocity
        On q, r [rad/s].

    """

    position: float = 0.0
    attitude: float = 0.0
    linear_velocity: float = 0.0
    angular_velocity: float = 0.0

    def __post_init__(self) -> None:
        for name in ('position', 'attitude', 'linear_velocity', 'angular_velocity'):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f'noise standard deviation {name} must be >= 0, '
                                 f'got {getattr(self, name)!r}')

    def pose_variance(self) -> tuple[float, ...]:
        """Diagonal of the 6x6 pose covariance (x, y, z, rot x, rot y, rot z)."""
        p, a = self.position**2, self.attitude**2
        return (p, p, p, 0.0, a, a)

    def twist_variance(self) -> tuple[float, ...]:
        """Diagonal of the 6x6 twist covariance (u, v, w, p, q, r)."""
        v, w = self.linear_velocity**2, self.angular_velocity**2
        return (v, v, v, 0.0, w, w)


class OdometryNoise:
    """Adds independent zero-mean Gaussian noise to a state, reproducibly from ``seed``."""

    def __init__(self, levels: NoiseLevels, seed: int = 0) -> None:
        self.levels = levels
        self._rng = random.Random(seed)

    def apply(self, state: VehicleState) -> VehicleState:
        """Return a noisy copy of ``state`` (same time stamp)."""
        g = self._rng.gauss
        sp, sa = self.levels.position, self.levels.attitude
        sv, sw = self.levels.linear_velocity, self.levels.angular_velocity
        x, y, z, th, ps = state.eta
        u, v, w, q, r = state.nu
        return VehicleState(
            t=state.t,
            eta=(x + g(0.0, sp), y + g(0.0, sp), z + g(0.0, sp), th + g(0.0, sa),
                 ps + g(0.0, sa)),
            nu=(u + g(0.0, sv), v + g(0.0, sv), w + g(0.0, sv), q + g(0.0, sw),
                r + g(0.0, sw)))
