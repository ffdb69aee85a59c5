"""
The composite current and wave disturbance of seed eq. (23).

Each of the five channels (X, Y, Z [N], M, N [N m] in the body frame) is a sum of sinusoids
``A sin(omega t + phi)`` in the trial time ``t``; a cosine term is a sine with
``phi = pi/2``. The disturbance is zero before the onset time (the seed injects it from
t = 100 s) and everywhere when disabled.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

from larc_common import kernels
from larc_common.state import Wrench5

CHANNELS = ('surge', 'sway', 'heave', 'pitch', 'yaw')
"""Channel names in the order of the 5-DOF vectors."""


@dataclass(frozen=True)
class Sinusoid:
    """``amplitude * sin(frequency * t + phase)``: [N] or [N m], [rad/s], [rad]."""

    amplitude: float
    frequency: float
    phase: float


_HALF_PI = 0.5 * math.pi

SEED_COMPONENTS: dict[str, tuple[Sinusoid, ...]] = {
    'surge': (Sinusoid(1.5, 0.8, math.pi / 6.0), Sinusoid(0.5, 1.5, _HALF_PI)),
    'sway': (Sinusoid(2.0, 0.6, math.pi / 6.0), Sinusoid(0.8, 1.2, _HALF_PI)),
    'heave': (Sinusoid(2.5, 0.9, 0.0), Sinusoid(1.0, 2.0, _HALF_PI)),
    'pitch': (Sinusoid(0.5, 0.7, math.pi / 4.0), Sinusoid(0.2, 1.8, _HALF_PI)),
    'yaw': (Sinusoid(0.4, 0.5, _HALF_PI), Sinusoid(0.3, 1.6, _HALF_PI)),
}
"""Seed eq. (23), cosines written as sines with a quarter-period phase."""


class CompositeDisturbance:
    """
    Sum-of-sinusoids disturbance per channel, switched on at ``onset`` seconds.

    Parameters
    ----------
    components
        Sinusoids per channel name (see :data:`CHANNELS`); missing channels are zero.
    onset
        Trial time from which the disturbance acts [s].
    enabled
        False makes every value zero.

    """

    def __init__(self, components: dict[str, tuple[Sinusoid, ...]] | None = None, *,
                 onset: float = 100.0, enabled: bool = True) -> None:
        components = SEED_COMPONENTS if components is None else components
        unknown = set(components) - set(CHANNELS)
        if unknown:
            raise ValueError(f'unknown disturbance channel(s) {sorted(unknown)}; '
                             f'channels are {CHANNELS}')
        if not math.isfinite(onset):
            raise ValueError(f'disturbance onset must be finite, got {onset!r}')
        self.components = {name: tuple(components.get(name, ())) for name in CHANNELS}
        self.onset = onset
        self.enabled = enabled
        # Flattened channels, amplitudes, frequencies and phases for the per-step kernel.
        terms = [(index, s.amplitude, s.frequency, s.phase)
                 for index, name in enumerate(CHANNELS) for s in self.components[name]]
        self._channels = tuple(term[0] for term in terms)
        self._amplitudes = tuple(float(term[1]) for term in terms)
        self._frequencies = tuple(float(term[2]) for term in terms)
        self._phases = tuple(float(term[3]) for term in terms)

    def value(self, t: float) -> Wrench5:
        """Disturbance ``(tau_du, tau_dv, tau_dw, tau_dq, tau_dr)`` at time ``t`` [s]."""
        return disturbance_value(self.active, self.onset, self._channels, self._amplitudes,
                                 self._frequencies, self._phases, t)

    @property
    def active(self) -> bool:
        """Return whether the disturbance is enabled and has any terms."""
        return self.enabled and bool(self._channels)

    def terms(self) -> tuple[tuple[int, ...], tuple[float, ...], tuple[float, ...],
                             tuple[float, ...]]:
        """
        Return the terms as :func:`disturbance_value` takes them, in term order.

        Channels (indices of :data:`CHANNELS`), amplitudes [N, N m], frequencies [rad/s]
        and phases [rad].
        """
        return self._channels, self._amplitudes, self._frequencies, self._phases


@kernels.helper
def disturbance_value(active: bool, onset: float, channels: Sequence[int],
                      amplitudes: Sequence[float], frequencies: Sequence[float],
                      phases: Sequence[float], t: float) -> Wrench5:
    """Return :meth:`CompositeDisturbance.value` at ``t`` [s] from its terms (a helper)."""
    if not active or t < onset:
        return (0.0, 0.0, 0.0, 0.0, 0.0)
    return _sum_of_sines(channels, amplitudes, frequencies, phases, t)


@kernels.entry
def _sum_of_sines(channels: Sequence[int], amplitudes: Sequence[float],
                  frequencies: Sequence[float], phases: Sequence[float],
                  t: float) -> Wrench5:
    """Return each channel's sum of ``amplitude sin(frequency t + phase)``, in term order."""
    o0 = o1 = o2 = o3 = o4 = 0.0
    for k in range(len(channels)):
        term = amplitudes[k] * math.sin(frequencies[k] * t + phases[k])
        index = channels[k]
        if index == 0:
            o0 += term
        elif index == 1:
            o1 += term
        elif index == 2:
            o2 += term
        elif index == 3:
            o3 += term
        else:
            o4 += term
    return (o0, o1, o2, o3, o4)
