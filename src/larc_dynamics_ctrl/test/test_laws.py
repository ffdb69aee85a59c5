"""The ARC/RC law of eqs. (11)-(14) and the PID baseline, checked against their algebra."""

import itertools
import math

from larc_dynamics_ctrl.identification import RlsSettings
from larc_dynamics_ctrl.laws import (
    AdaptiveRobustLaw,
    PidLaw,
    PidSettings,
    RobustSettings,
    sampled_data_gain_limit,
)
from larc_dynamics_ctrl.model import model_acceleration, ParameterSet
import pytest

STATE = (0.1, 1.3, 0.05, -0.04, 0.07, 0.12)
"""theta [rad], u, v, w [m/s], q, r [rad/s]."""


def exact_rc(sim, robust: RobustSettings | None = None) -> AdaptiveRobustLaw:
    truth = sim.TRUE_THETA
    return AdaptiveRobustLaw(sim.KNOWN, ParameterSet(truth, truth, truth),
                             robust or RobustSettings(), RlsSettings(), adaptive=False)


def test_exact_model_leaves_the_error_dynamics_of_eq_18(sim) -> None:
    # With Theta_hat = Theta, M e_v_dot = -K_D e_v - h sat(e_v / delta): the sign convention
    # tau_a = M nu_d_dot - Phi Theta_hat - g0 of eq. (12) cancels the model exactly.
    law = exact_rc(sim)
    theta, u, v, w, q, r = STATE
    setpoint, setpoint_rate = (1.25, 0.1, 0.2), (0.05, -0.02, 0.03)
    tau = law.compute(0.01, *STATE, *setpoint, *setpoint_rate)
    nu_dot = model_acceleration(sim.KNOWN, sim.TRUE_THETA, theta, (u, v, w, q, r), tau)
    for i, (m, x, x_d, rate) in enumerate(zip(sim.KNOWN.inertia, (u, q, r), setpoint,
                                              setpoint_rate, strict=True)):
        e = x - x_d
        robust = RobustSettings()
        expected = -robust.k_d[i] * e - robust.h_max[i] * max(-1.0, min(1.0, e / 0.05))
        assert m * (nu_dot[i] - rate) == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_robust_term_is_continuous_and_bounded_by_h(sim) -> None:
    robust = RobustSettings(k_d=(0.0, 0.0, 0.0))
    law = exact_rc(sim, robust)
    _, u, _, _, q, r = STATE
    base = law.compute(0.0, *STATE, u, q, r, 0.0, 0.0, 0.0)  # e = 0: tau_a only
    values = []
    for k in range(-400, 401):
        e = k * 0.0005  # -0.2 .. 0.2 m/s, across the boundary layer at +-0.05
        tau = law.compute(0.0, *STATE, u - e, q, r, 0.0, 0.0, 0.0)
        values.append(tau[0] - base[0])
    h = robust.h_max[0]
    assert max(abs(x) for x in values) == pytest.approx(h)
    # Lipschitz with constant h / delta: no jump anywhere (no chattering).
    steps = [abs(b - a) for a, b in itertools.pairwise(values)]
    assert max(steps) <= h / 0.05 * 0.0005 * (1.0 + 1e-9)


def test_bound_estimate_follows_its_adaptation_law_and_projection(sim) -> None:
    robust = RobustSettings(h_initial=(0.5, 0.01, 0.01), h_max=(0.6, 0.05, 0.05))
    truth = sim.TRUE_THETA
    law = AdaptiveRobustLaw(sim.KNOWN, ParameterSet(truth, truth, truth), robust,
                            RlsSettings(), adaptive=True)
    _, u, _, _, q, r = STATE
    law.compute(0.0, *STATE, u, q, r, 0.0, 0.0, 0.0)
    law.applied(0.0, 0.0, 0.0, False, False, False)
    # e = 0.02 inside the layer in surge, 0.2 outside it in pitch, yaw saturated.
    law.compute(0.01, *STATE, u - 0.02, q - 0.2, r - 0.2, 0.0, 0.0, 0.0)
    law.applied(0.0, 0.0, 0.0, False, False, True)
    h1, h2, h3 = law.h_hat
    assert h1 == pytest.approx(0.5 + 0.5 * 0.01 * 0.02 * (0.02 / 0.05))
    assert h2 == pytest.approx(0.01 + 0.5 * 0.01 * 0.2)
    assert h3 == 0.01  # frozen while saturated
    for _ in range(10000):
        law.compute(0.01, *STATE, u - 1.0, q, r, 0.0, 0.0, 0.0)
        law.applied(0.0, 0.0, 0.0, False, False, False)
    assert law.h_hat[0] == 0.6


def test_rc_keeps_its_nominal_model_and_bound(sim) -> None:
    law = exact_rc(sim)
    theta, u, v, w, q, r = STATE
    for k in range(100):
        law.compute(0.01, theta, u + 0.01 * k, v, w, q, r, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        law.applied(5.0, 0.1, -0.1, False, False, False)
    assert law.estimates() == sim.TRUE_THETA + RobustSettings().h_max
    assert law.estimator is None


def test_sampled_data_gain_limit_separates_stable_from_unstable_loops() -> None:
    m, dt = 0.05, 0.01
    limit = sampled_data_gain_limit(m, dt)

    def grows(gain: float) -> bool:
        x = 1.0
        for _ in range(200):
            x += dt / m * (-gain * x)  # m x_dot = tau, tau held over the step
        return abs(x) > 1.0
    assert limit == pytest.approx(10.0)
    assert not grows(0.99 * limit) and grows(1.01 * limit)


def test_pid_integrates_the_error_and_does_not_wind_up_when_saturated() -> None:
    settings = PidSettings(kp=(2.5, 8.0, 7.5), ki=(5.0, 300.0, 300.0),
                           tracking_time_constant=(0.5, 0.025, 0.025))
    law = PidLaw(settings)
    limit = 13.0
    # A constant 1 m/s surge error that the actuator cannot remove, for 20 s.
    outputs = []
    for _ in range(2000):
        v_u, _, _ = law.compute(0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0,
                                0.0, 0.0, 0.0)
        applied = max(-limit, min(limit, v_u))
        law.applied(applied, 0.0, 0.0, applied != v_u, False, False)
        outputs.append(v_u)
    # Without anti-windup I would reach K_I e t = 100 N. Back-calculation holds the
    # unsaturated output where K_I e = (v - limit) / T_t: v = limit + K_I e T_t = 15.5 N.
    assert outputs[-1] == pytest.approx(limit + 5.0 * 1.0 * 0.5, rel=1e-3)
    assert law.integral[0] < 15.0
    # When the error reverses the output leaves the limit at once.
    v_u, _, _ = law.compute(0.01, 0.0, 1.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0,
                            0.0, 0.0, 0.0)
    assert v_u < limit


def test_pid_integral_removes_a_constant_load_and_derivative_acts_on_the_measurement() -> None:
    law = PidLaw(PidSettings(kp=(2.0, 2.0, 2.0), ki=(1.0, 1.0, 1.0), kd=(0.5, 0.5, 0.5)))
    tau = law.compute(0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert tau == (0.0, 0.0, 0.0)
    # A setpoint step gives no derivative kick: only K_P e.
    tau = law.compute(0.01, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert tau[0] == pytest.approx(2.0 * 0.5)
    law.applied(*tau, False, False, False)
    assert law.integral[0] == pytest.approx(0.01 * 1.0 * 0.5)
    # A measured acceleration of +1 m/s^2 (u rising 0.01 per step) is opposed by -K_D' u_dot
    # once the derivative filter has settled.
    u = 1.0
    for _ in range(300):
        u += 0.01
        tau = law.compute(0.01, 0.0, u, 0.0, 0.0, 0.0, 0.0, u, 0.0, 0.0, 0.0, 0.0, 0.0)
        law.applied(*tau, False, False, False)
    assert tau[0] - law.integral[0] == pytest.approx(-0.5 * 1.0, rel=1e-6)


def test_settings_refuse_negative_gains() -> None:
    with pytest.raises(ValueError, match='k_d must be three non-negative'):
        RobustSettings(k_d=(2.5, -8.0, 7.5))
    with pytest.raises(ValueError, match=r'h_initial .* must not exceed h_max'):
        RobustSettings(h_initial=(3.0, 0.0, 0.0), h_max=(2.0, 0.05, 0.05))
    with pytest.raises(ValueError, match='ki must be three non-negative'):
        PidSettings(ki=(1.0, math.nan, 1.0))
    with pytest.raises(ValueError, match='tracking_time_constant'):
        PidSettings(tracking_time_constant=(0.5, 0.0, 0.5))
