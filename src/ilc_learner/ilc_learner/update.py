"""
The ILC update of seed eq. (4): phase-lead learning and a zero-phase Q-filter.

Offline, between trials::

    eta_ILC,j+1(t) = Q[ eta_ILC,j(t) + L_s e_j(t + lead) ]

with ``e_j`` the raw Serret-Frenet error of trial j [m] (guidance adds ``eta_ILC`` to it, see
:mod:`larc_guidance.ffc_los`). Against the seed's print: a phase lead (guidance answers an
offset late), ``Q`` applied to the sum, ``L_s`` = 0.7 rather than 0.35, and a Q-filter of
unit DC gain by default. Reasoning and the gain and lead sweep: doc/learning_gains.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ilc_learner.trial import Trial
from larc_guidance.profile import FeedforwardProfile
import numpy as np
from scipy.signal import cont2discrete, filtfilt

Q_FILTERS = ('unity', 'seed')
SEED_DENOMINATOR = (0.8, 11.0)


@dataclass(frozen=True)
class QFilter:
    """
    The ILC robustness filter Q(s) of eq. (4), applied with zero phase (forward and backward).

    ``unity`` (default): ``Q(s) = 11 / (0.8 s + 11)``, the seed's pole with unit DC gain;
    ``seed``: ``1 / (0.8 s + 11)`` as printed, DC gain 1/11, which unlearns between
    iterations (doc/learning_gains.md, section 4).
    """

    kind: str = 'unity'

    def __post_init__(self) -> None:
        if self.kind not in Q_FILTERS:
            raise ValueError(f'unknown Q-filter {self.kind!r}; use one of {Q_FILTERS}')

    @property
    def numerator(self) -> tuple[float, ...]:
        """Numerator of Q(s) in descending powers of s."""
        return (SEED_DENOMINATOR[1],) if self.kind == 'unity' else (1.0,)

    def describe(self) -> dict[str, Any]:
        """Return the filter as recorded in a profile."""
        return {'kind': self.kind, 'numerator': list(self.numerator),
                'denominator': list(SEED_DENOMINATOR), 'zero_phase': 'filtfilt',
                'dc_gain': self.numerator[0] / SEED_DENOMINATOR[1]}

    def apply(self, signal: np.ndarray, dt: float) -> np.ndarray:
        """Filter ``signal`` (rows are samples at spacing ``dt`` [s]) forward and backward."""
        b, a, _ = cont2discrete((list(self.numerator), list(SEED_DENOMINATOR)), dt,
                                method='bilinear')
        filtered: np.ndarray = filtfilt(np.ravel(b), np.ravel(a), signal, axis=0)
        return filtered


def learning_grid(duration: float, dt: float) -> np.ndarray:
    """Return the profile's uniform time grid on ``[0, duration]`` [s]."""
    return np.linspace(0.0, duration, round(duration / dt) + 1)


DEFAULT_GAIN = 0.7
"""``L_s`` of eq. (4) [-]; the seed's 0.35 learns too little (doc/learning_gains.md)."""
DEFAULT_LEAD_S = 0.75
"""Phase lead of ``L(s) = L_s e^(s lead)`` [s], the best of the sweep in doc/learning_gains.md."""


def next_feedforward(trial: Trial, previous: FeedforwardProfile | None, *, duration: float,
                     gain: float, q_filter: QFilter, dt: float,
                     lead: float = DEFAULT_LEAD_S) -> tuple[np.ndarray, np.ndarray]:
    """
    Return ``(times, offsets)`` of ``eta_ILC,j+1`` of eq. (4) on the grid of ``dt`` [s].

    Parameters
    ----------
    trial
        Trial j, with its raw Serret-Frenet error ``e_j`` [m] on the trial timebase [s].
    previous
        ``eta_ILC,j``, the profile trial j flew with (zero outside its grid); None for none.
    duration
        Length of the route [s]: the grid covers ``[0, duration]``.
    gain
        ``L_s`` [-].
    q_filter
        The Q-filter, applied to ``eta_ILC,j + L_s e_j``.
    dt
        Grid spacing [s].
    lead
        Phase lead [s]: the error is read ``lead`` ahead, held at its last value past the
        trial's end.

    Returns
    -------
    times, offsets
        The grid [s] (N) and the offsets [m] (N x 3: along-track, cross-track, normal).

    """
    times = learning_grid(duration, dt)
    error = np.column_stack([np.interp(times + lead, trial.t, trial.path_error[:, k])
                             for k in range(3)])
    if previous is None:
        old = np.zeros_like(error)
    else:
        old = np.column_stack([np.interp(times, previous.times, previous.offsets[:, k],
                                         left=0.0, right=0.0) for k in range(3)])
    return times, q_filter.apply(old + gain * error, dt)
