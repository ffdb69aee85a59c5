"""Projection-based, rate-limited RLS on the simulator's plant (seed Sec. 3.2.1)."""

import math

from auv_sim_node.plant import Plant
from larc_dynamics_ctrl.identification import (
    _project,
    ChannelRls,
    ParameterEstimator,
    RlsSettings,
)
from larc_dynamics_ctrl.model import ParameterSet
import numpy as np
import pytest
from scipy.optimize import minimize


def excitation(t: float) -> tuple[float, float, float]:
    """
    Return sums of sinusoids in thrust and moments.

    Surge stays in 0.3-0.9 m/s, below the speed where the bare hull turns Munk-unstable
    (0.97 m/s), so no feedback is needed.
    """
    return (2.0 + 1.2 * math.sin(0.9 * t) + 0.6 * math.sin(2.3 * t + 1.0),
            0.25 * math.sin(1.1 * t) + 0.15 * math.sin(2.9 * t + 0.5),
            0.25 * math.sin(0.7 * t + 0.3) + 0.15 * math.sin(3.1 * t))


def identify(sim, parameters: ParameterSet, settings: RlsSettings, *, dt: float = 0.01,
             duration: float = 60.0):
    """Drive the plant open loop with :func:`excitation`; return (t, Theta_hat) per step."""
    plant = Plant(sim.TRUTH, dt=dt, nu0=(0.5, 0.0, 0.0, 0.0, 0.0))
    estimator = ParameterEstimator(sim.KNOWN, parameters, settings)
    estimator.update(0.0, plant.eta[3], *plant.nu, 0.0, 0.0, 0.0)
    history = [(0.0, estimator.theta)]
    for _ in range(round(duration / dt)):
        plant.step(*excitation(plant.t))
        estimator.update(dt, plant.eta[3], *plant.nu, *plant.applied.tau)
        history.append((plant.t, estimator.theta))
    return history, estimator


def relative_errors(sim, history, start: float) -> np.ndarray:
    truth = np.array(sim.TRUE_THETA)
    return np.array([np.abs(np.array(theta) - truth) / truth
                     for t, theta in history if t >= start])


def test_rls_recovers_the_true_coefficients_under_persistent_excitation(sim) -> None:
    # Seed settings (lambda 0.98, P(0) = 100 I, rate limit 10/s), nominal values 30 % off.
    # Noise-free data and an exact regressor leave one error source: the O(dt^2) trapezoid
    # rule inside the discretised filter of (9f). At dt = 0.01 s and 3 rad/s of excitation
    # that is (omega dt)^2 / 12 = 8e-5 per sample, amplified by the conditioning of a 0.5 s
    # memory (~100 for the weakly excited quadratic terms): every coefficient within 2 %,
    # and the error must fall fourfold when dt halves (lambda per step adjusted to keep the
    # 0.5 s memory). A biased estimator would not shrink like that.
    settings = RlsSettings()
    history, _ = identify(sim, sim.parameter_set(), settings)
    errors = relative_errors(sim, history, start=20.0)
    assert errors.max() < 0.02
    rms = np.sqrt((errors ** 2).mean(axis=0))
    assert np.median(rms) < 1e-3
    half, _ = identify(sim, sim.parameter_set(), RlsSettings(
        forgetting_factor=math.sqrt(settings.forgetting_factor)), dt=0.005)
    rms_half = np.sqrt((relative_errors(sim, half, start=20.0) ** 2).mean(axis=0))
    assert np.all(rms / rms_half > 3.0), rms / rms_half


def test_filtered_prediction_error_of_the_true_model_is_quadrature_error_only(sim) -> None:
    # Bounds pinned at the truth: Theta_hat = Theta, so epsilon is the residual of (9f).
    truth = sim.TRUE_THETA
    pinned = ParameterSet(truth, truth, truth)

    def worst_residual(dt: float) -> np.ndarray:
        plant = Plant(sim.TRUTH, dt=dt, nu0=(0.5, 0.0, 0.0, 0.0, 0.0))
        estimator = ParameterEstimator(sim.KNOWN, pinned, RlsSettings())
        estimator.update(0.0, plant.eta[3], *plant.nu, 0.0, 0.0, 0.0)
        worst = np.zeros(3)
        for _ in range(round(20.0 / dt)):
            plant.step(*excitation(plant.t))
            estimator.update(dt, plant.eta[3], *plant.nu, *plant.applied.tau)
            assert estimator.theta == truth
            worst = np.maximum(worst, np.abs(estimator.last_error))
        return worst

    coarse, fine = worst_residual(0.01), worst_residual(0.005)
    # The trapezoid rule errs by (dt^2 / 12) |F''| on a force F of about 1 N (0.1 N m)
    # varying at up to 3 rad/s: 1e-4 N (1e-5 N m) per step. Measured: 1.2e-4 N, 6.9e-5 and
    # 6.0e-5 N m, each falling 4.0x when dt halves.
    assert np.all(coarse < (5e-4, 2e-4, 2e-4)), coarse
    assert np.all(coarse / fine > 3.8), coarse / fine


def test_estimates_never_leave_tight_bounds_and_sit_on_them(sim) -> None:
    # Every box excludes the truth: [1.05, 1.1] x truth. The estimate must stay inside at
    # every step, and the data pull it onto the bound nearest the truth.
    truth = sim.TRUE_THETA
    low, high = tuple(1.05 * x for x in truth), tuple(1.1 * x for x in truth)
    history, _ = identify(sim, ParameterSet(high, low, high), RlsSettings(), duration=30.0)
    for _, theta in history:
        assert all(lo <= x <= hi for lo, x, hi in zip(low, theta, high, strict=True))
    final = history[-1][1]
    on_lower = [x == lo for x, lo in zip(final, low, strict=True)]
    assert sum(on_lower) >= 6, final


def test_rate_limit_holds_at_every_step_and_is_reached(sim) -> None:
    for rate in (10.0, 0.05):
        history, _ = identify(sim, sim.parameter_set(), RlsSettings(rate_limit=rate),
                              duration=20.0)
        steps = np.array([theta for _, theta in history])
        speed = np.abs(np.diff(steps, axis=0)) / 0.01
        assert speed.max() <= rate * (1.0 + 1e-9)
        # The seed's 10 per second binds in the first steps from the 30 % wrong start.
        assert speed.max() >= rate * (1.0 - 1e-9)


def test_trace_guard_bounds_the_covariance_without_excitation(sim) -> None:
    # At rest the regressor is zero: with lambda = 0.98, P would grow by 1/lambda per step,
    # a factor 10^8.8 in 10 s. The guard holds trace(P) at its bound instead.
    settings = RlsSettings(max_trace=250.0)
    estimator = ParameterEstimator(sim.KNOWN, sim.parameter_set(), settings)
    estimator.update(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    traces = []
    for _ in range(1000):
        estimator.update(0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        traces.append([channel.trace for channel in estimator.channels])
    traces = np.array(traces)
    assert traces.max() <= 250.0 * (1.0 + 1e-12)
    assert traces[-1] == pytest.approx([250.0, 250.0, 250.0])
    assert estimator.theta == sim.parameter_set().nominal


def _objective(x, theta, p_inv):
    d = np.asarray(x) - theta
    return float(d @ p_inv @ d)


def test_projection_is_the_constrained_least_squares_estimate() -> None:
    # One coordinate out of the box, strong correlations: the projection must be the
    # minimiser of (x - theta)^T P^-1 (x - theta) over the box (found here by L-BFGS-B),
    # which moves the correlated coordinates too; clipping alone does not.
    rng = np.random.default_rng(3)
    lower, upper = np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0])
    checked = 0
    while checked < 20:
        a = rng.normal(size=(3, 3))
        p = a @ a.T + 0.05 * np.eye(3)
        theta = np.array([rng.uniform(1.05, 1.5), rng.uniform(0.3, 0.7), rng.uniform(0.3, 0.7)])
        p6 = (p[0, 0], p[0, 1], p[0, 2], p[1, 1], p[1, 2], p[2, 2])
        projected = np.array(_project(tuple(theta), tuple(lower), tuple(upper), p6))
        p_inv = np.linalg.inv(p)
        best = minimize(_objective, np.clip(theta, lower, upper), args=(theta, p_inv),
                        bounds=list(zip(lower, upper, strict=True)), method='L-BFGS-B',
                        options={'ftol': 1e-15, 'gtol': 1e-12})
        if np.any(best.x[1:] <= 1e-6) or np.any(best.x[1:] >= 1.0 - 1e-6):
            continue  # the optimum has more than one active bound: not this case
        assert projected == pytest.approx(best.x, abs=1e-5)
        clipped = np.clip(theta, lower, upper)
        assert _objective(projected, theta, p_inv) < _objective(clipped, theta, p_inv)
        checked += 1


def test_projection_with_several_active_bounds_stays_feasible_and_beats_clipping() -> None:
    rng = np.random.default_rng(11)
    lower, upper = (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)
    for _ in range(200):
        a = rng.normal(size=(3, 3))
        p = a @ a.T + 0.05 * np.eye(3)
        theta = rng.uniform(-1.0, 2.0, size=3)
        p6 = (p[0, 0], p[0, 1], p[0, 2], p[1, 1], p[1, 2], p[2, 2])
        projected = np.array(_project(tuple(theta), lower, upper, p6))
        assert np.all(projected >= 0.0) and np.all(projected <= 1.0)
        p_inv = np.linalg.inv(p)
        assert _objective(projected, theta, p_inv) <= _objective(
            np.clip(theta, 0.0, 1.0), theta, p_inv) * (1.0 + 1e-9)


def test_non_finite_sample_resets_the_covariance_and_keeps_the_estimate() -> None:
    rls = ChannelRls((1.0, 2.0, 3.0), (0.0, 0.0, 0.0), (10.0, 10.0, 10.0), RlsSettings())
    for k in range(50):
        rls.update(math.sin(k), math.cos(k), 1.0, 4.0, 0.01)
    theta = rls.theta
    assert rls.trace < 300.0
    rls.update(1.0, 0.5, 0.2, math.nan, 0.01)
    assert rls.resets == 1
    assert rls.theta == theta
    assert rls.covariance == (100.0, 0.0, 0.0, 100.0, 0.0, 100.0)


def test_settings_refuse_lambda_outside_the_unit_interval() -> None:
    for bad in (0.0, -0.5, 1.01):
        with pytest.raises(ValueError, match=r'\(0, 1\]'):
            RlsSettings(forgetting_factor=bad)
    assert RlsSettings(forgetting_factor=1.0).forgetting_factor == 1.0
