"""
Tracking metrics of a trial, as in the seed's Table 3.

Per channel: the inertial position errors ``x, y, z`` (``p - p_d`` in NED) [m] and the
attitude errors ``psi, theta`` against the path angles [degrees], each as mean absolute error
(MAE) and mean squared error (MSE) over a time window (default 100-600 s, from the
disturbance onset on). "Total" is the plain sum of the five channel values, which is how the
seed's Table 3 totals add up (LARC: 0.0277 + 0.0595 + 0.1198 + 0.9404 + 0.5935 = 1.7408).
"""

from __future__ import annotations

import math
from typing import Any

from ilc_learner.trial import BagError, Trial
import numpy as np

CHANNELS = ('x', 'y', 'z', 'psi', 'theta')
DEFAULT_WINDOW = (100.0, 600.0)


def channel_errors(trial: Trial) -> dict[str, np.ndarray]:
    """Return the five error signals: x, y, z [m] and psi, theta [deg]."""
    e = trial.inertial_error
    return {'x': e[:, 0], 'y': e[:, 1], 'z': e[:, 2],
            'psi': np.degrees(trial.attitude_error[:, 1]),
            'theta': np.degrees(trial.attitude_error[:, 0])}


def trial_metrics(trial: Trial, window: tuple[float, float] = DEFAULT_WINDOW
                  ) -> dict[str, Any]:
    """
    Return ``{'window_s': [t0, t1], 'mae': {...}, 'mse': {...}}`` with a ``total`` each.

    Parameters
    ----------
    trial
        The recorded trial.
    window
        ``(t0, t1)`` of trial time [s], both ends included.

    Returns
    -------
    dict
        MAE [m, deg] and MSE [m^2, deg^2] per channel of :data:`CHANNELS`, and their sums.

    Raises
    ------
    BagError
        If the trial holds no samples inside the window.

    """
    t0, t1 = window
    inside = (trial.t >= t0) & (trial.t <= t1)
    if not np.any(inside):
        raise BagError(f'{trial.source} has no samples in the metrics window {t0}-{t1} s '
                       f'(it covers {trial.t[0]:.2f}-{trial.t[-1]:.2f} s)')
    mae: dict[str, float] = {}
    mse: dict[str, float] = {}
    for name, signal in channel_errors(trial).items():
        values = signal[inside]
        mae[name] = float(np.mean(np.abs(values)))
        mse[name] = float(np.mean(values * values))
    mae['total'] = math.fsum(mae[c] for c in CHANNELS)
    mse['total'] = math.fsum(mse[c] for c in CHANNELS)
    return {'window_s': [t0, t1], 'mae': mae, 'mse': mse}
