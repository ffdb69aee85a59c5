"""
The ILC update of seed eq. (4) with a zero-phase Q-filter.

Offline, between trials::

    eta_ILC,j+1(t) = Q[ eta_ILC,j(t) + L_s e_j(t + lead) ]

with ``e_j`` the raw Serret-Frenet error of trial j (guidance adds ``eta_ILC`` to the error,
see :mod:`larc_guidance.ffc_los`). The learning function is ``L(s) = L_s e^(s lead)``, a
phase-lead learning law (Bristow et al. 2006, Sec. "Design"): the guidance loop answers a
feedforward offset with a delay (the LOS look-ahead of ``Delta / U_d`` = 1.5 s for the seed's
route, shortened by the cross-track terms and by the feedforward's own slope in the LOS
rates), and without the lead the learned correction arrives late and amplifies the 0.5-2
rad/s components of the error instead of cancelling them.

Gain and lead (defaults ``L_s`` = 0.7, lead 0.75 s). At low frequency the loop answers an
offset one to one (``e_raw -> -eta``), so one iteration leaves ``1 - L_s`` of a slow
repeatable error; the seed's ``L_s`` = 0.35 would remove 35 % of it. The disturbance-driven
error of the seed scenario sits at 0.5-2 rad/s, where the closed loop passes the feedforward
with about half that gain, and there ``L_s`` = 0.35 removes only 20 %. Measured on the seed's
scenario (ARC, 30 % model error, one iteration; reduction of total MAE / MSE against
iteration 0, negative = worse): with ``L_s`` = 0.7, lead 0 s 15.1 % / 26.4 %; 0.25 s
27.7 % / 46.5 %; 0.5 s 36.8 % / 58.9 %; 0.6 s 38.5 % / 61.1 %; 0.75 s 38.8 % / 61.3 %;
0.9 s 36.4 % / 58.0 %; 1.0 s 33.5 % / 54.1 %; 1.5 s 12.6 % / 21.0 %. At lead 0.75 s,
``L_s`` = 0.35 gives 19.9 % / 35.1 % and ``L_s`` = 1.0 53.0 % / 76.6 %. Over four iterations
both 0.7 and 1.0 converge monotonically (total MAE 0.961, 0.588, 0.383, 0.261, 0.186 with
0.7); 0.7 keeps a margin below the deadbeat 1.0 for the model error of a real vehicle and
for the non-repeatable part of its error, which each iteration feeds forward with weight
``L_s`` (``./scripts/campaign.sh --iterations 4 --model-error 0.3 --gain 0.7``). The seed prints
``Q eta_j + L_s e_j``, filtering only the old feedforward; filtering the sum is the standard
robust form (Bristow et al. 2006) and keeps the trial's non-repeatable noise out of the next
feedforward, which is what the Q-filter is for.

Q-filter. The learner works on a whole recorded trial, so it filters with zero phase
(``scipy.signal.filtfilt``, forward and backward), which squares the filter's magnitude. Two
filters are offered:

* ``unity`` (the default): ``Q(s) = 1 / (tau s + 1)`` with ``tau = 0.8 / 11`` s, the seed's
  pole with unit DC gain, so a repeatable error is learned fully over the iterations;
* ``seed``: ``Q(s) = 1 / (0.8 s + 11)`` as printed, DC gain 1/11 (1/121 after the
  forward-backward pass): the learned term decays between iterations and little is learned,
  which is why it is not the default.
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
    """The ILC robustness filter Q(s), applied with zero phase."""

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
DEFAULT_LEAD_S = 0.75


def next_feedforward(trial: Trial, previous: FeedforwardProfile | None, *, duration: float,
                     gain: float, q_filter: QFilter, dt: float,
                     lead: float = DEFAULT_LEAD_S) -> tuple[np.ndarray, np.ndarray]:
    """
    Return ``(times, offsets)`` of ``eta_ILC,j+1`` on the grid of ``dt`` [s] over the route.

    The error is read ``lead`` seconds ahead (held at its last value past the trial's end).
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
