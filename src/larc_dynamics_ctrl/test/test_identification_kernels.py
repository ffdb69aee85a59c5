"""The estimator's update compiled by numba: the interpreted estimator's bits at each step."""

import math

from auv_sim_node.plant import Plant
from larc_common import kernels
from larc_dynamics_ctrl import identification
from larc_dynamics_ctrl.identification import ParameterEstimator, RlsSettings
from larc_dynamics_ctrl.model import ParameterSet
import pytest


@pytest.fixture
def restore_backend():
    """Put the interpreted kernels back after the test."""
    yield
    kernels.use('interpreted')


def _identify(sim, backend: str) -> list[tuple[str, ...]]:
    """
    Identify under excitation with tight bounds and a slow rate limit; every step's bits.

    The box [1.05, 1.1] x truth excludes the truth, so the projection works at most steps;
    a NaN sample at step 1400 breaks every channel down (its covariance restarts from P(0)
    at each step from then on, as the NaN stays in the filters).
    """
    kernels.use(backend)
    truth = sim.TRUE_THETA
    low, high = tuple(1.05 * x for x in truth), tuple(1.1 * x for x in truth)
    settings = RlsSettings(rate_limit=0.5, max_trace=150.0)
    plant = Plant(sim.TRUTH, dt=0.01, nu0=(0.5, 0.0, 0.0, 0.0, 0.0))
    estimator = ParameterEstimator(sim.KNOWN, ParameterSet(high, low, high), settings)
    estimator.update(0.0, plant.eta[3], *plant.nu, 0.0, 0.0, 0.0)
    log = []
    for k in range(1500):
        t = plant.t
        plant.step(2.0 + 1.2 * math.sin(0.9 * t), 0.25 * math.sin(1.1 * t),
                   0.25 * math.sin(0.7 * t + 0.3))
        nu = plant.nu if k != 1400 else (math.nan,) * 5
        estimator.update(0.01, plant.eta[3], *nu, *plant.applied.tau)
        values = (*estimator.theta, *estimator.last_error,
                  *(p for channel in estimator.channels for p in channel.covariance))
        log.append(tuple(float(x).hex() for x in values)
                   + tuple(str(channel.resets) for channel in estimator.channels))
    return log


def test_compiled_and_interpreted_estimators_give_the_same_bits(sim, restore_backend) -> None:
    pytest.importorskip('numba')
    interpreted = _identify(sim, 'interpreted')
    compiled = _identify(sim, 'compiled')
    assert identification._estimate is not kernels.python_function(identification._estimate)
    assert interpreted[-1][-3:] == ('100', '100', '100')  # the breakdowns
    assert interpreted[1398][-3:] == ('0', '0', '0')
    assert compiled == interpreted
