"""Gaussian noise on the published odometry (the plant's true state is left untouched)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math
import random

from larc_common import kernels
from larc_common.lanes import LANES
from larc_common.state import Eta, Nu, VehicleState
import numpy as np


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
    """
    Adds independent zero-mean Gaussian noise to a state, reproducibly from ``seed``.

    The values are those of ``random.Random(seed).gauss``, ten per state in the order of
    ``eta`` then ``nu``, drawn in blocks (:class:`GaussianStream`): 0.3 us a state instead
    of 4.5 us.
    """

    def __init__(self, levels: NoiseLevels, seed: int = 0) -> None:
        self.levels = levels
        self._normals = GaussianStream(seed)

    def apply(self, state: VehicleState) -> VehicleState:
        """Return a noisy copy of ``state`` (same time stamp)."""
        levels = self.levels
        eta, nu = noisy(state.eta, state.nu, self._normals.take(10), levels.position,
                        levels.attitude, levels.linear_velocity, levels.angular_velocity)
        return VehicleState(t=state.t, eta=eta, nu=nu)

    def normals(self, states: int) -> np.ndarray:
        """
        Return the next ``states`` draws of :meth:`apply` as rows of ten, shape (states, 10).

        The same values, in the same order, as ``states`` calls of :meth:`apply` would use
        (:meth:`GaussianStream.take_array`), for a loop that applies them with
        :func:`noisy` itself.
        """
        return self._normals.take_array(10 * states).reshape(states, 10)


@kernels.helper
def noisy(eta: Eta, nu: Nu, n: Sequence[float], sp: float, sa: float, sv: float,
          sw: float) -> tuple[Eta, Nu]:
    """
    Return ``eta, nu`` with the ten normals ``n`` scaled by the standard deviations added.

    ``sp``, ``sa``, ``sv``, ``sw``: position [m], attitude [rad], linear [m/s] and angular
    [rad/s] velocity (:class:`NoiseLevels`).
    """
    x, y, z, th, ps = eta
    u, v, w, q, r = nu
    # gauss(0.0, s) returns 0.0 + z * s, whose + 0.0 matters for a zero: kept.
    return ((x + (0.0 + n[0] * sp), y + (0.0 + n[1] * sp), z + (0.0 + n[2] * sp),
             th + (0.0 + n[3] * sa), ps + (0.0 + n[4] * sa)),
            (u + (0.0 + n[5] * sv), v + (0.0 + n[6] * sv), w + (0.0 + n[7] * sv),
             q + (0.0 + n[8] * sw), r + (0.0 + n[9] * sw)))


class GaussianStream:
    """
    The standard normals ``random.Random(seed).gauss(0.0, 1.0)`` returns, computed in blocks.

    ``random.gauss`` costs about 0.45 us a value in Python. This draws the same Mersenne
    Twister words with NumPy's ``MT19937`` (started from the ``random.Random`` state),
    forms ``random()`` from them as CPython does (53 bits from two words) and applies
    CPython's ``gauss`` (Box-Muller, two values per pair of uniforms, the cosine one first)
    to a block at once, ``log`` by ``math``: the same floats (``test_sensor_noise.py``
    checks them against ``random.gauss``).
    """

    BLOCK = 8192
    """Values computed at a time (even: ``gauss`` makes them in pairs)."""

    def __init__(self, seed: int) -> None:
        version, words, _ = random.Random(seed).getstate()
        if version != 3 or len(words) != 625:
            raise RuntimeError(f'random.Random state version {version} with {len(words)} '
                               'words is not the Mersenne Twister this stream reproduces')
        self._bits = np.random.MT19937()
        self._bits.state = {'bit_generator': 'MT19937',
                            'state': {'key': np.array(words[:624], dtype=np.uint32),
                                      'pos': words[624]}}
        self._values: list[float] = []
        self._next = 0

    def take(self, count: int) -> list[float]:
        """Return the next ``count`` (>= 0) values of the stream."""
        if count < 0:
            raise ValueError(f'cannot take {count} values of a stream: count must be >= 0')
        start, end = self._next, self._next + count
        if end > len(self._values):
            self._values = self._values[start:] + self._block(max(count, self.BLOCK))
            start, end = 0, count
        self._next = end
        return self._values[start:end]

    def take_array(self, count: int) -> np.ndarray:
        """
        Return the next ``count`` (>= 0) values of the stream as an array.

        The values that calls of :meth:`take` summing to ``count`` would return: the
        stream is refilled with the same blocks.
        """
        if count < 0:
            raise ValueError(f'cannot take {count} values of a stream: count must be >= 0')
        pieces = [self._values[self._next:]]
        have = len(pieces[0])
        while have < count:
            pieces.append(self._block(self.BLOCK))
            have += len(pieces[-1])
        values = np.concatenate([np.array(piece, dtype=float) for piece in pieces])
        self._values, self._next = values[count:].tolist(), 0
        return values[:count]

    def _block(self, count: int) -> list[float]:
        pairs = (count + 1) // 2
        words = self._bits.random_raw(4 * pairs)
        # random(): (a * 2^26 + b) / 2^53 with a, b the top 27 and 26 bits of two words.
        uniforms = ((words[0::2] >> 5) * 67108864.0 + (words[1::2] >> 6)) \
            * (1.0 / 9007199254740992.0)
        x2pi = uniforms[0::2] * (2.0 * math.pi)
        g2rad = np.sqrt(-2.0 * LANES.log(1.0 - uniforms[1::2]))
        values = np.empty(2 * pairs)
        values[0::2] = np.cos(x2pi) * g2rad
        values[1::2] = np.sin(x2pi) * g2rad
        listed: list[float] = values.tolist()
        return listed
