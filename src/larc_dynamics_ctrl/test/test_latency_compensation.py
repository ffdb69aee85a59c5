"""The latency predictor of ARC and RC, and the PID's latency rating, against the math."""

from dataclasses import replace
import math
from pathlib import Path
import random

from auv_sim_node.hydrodynamics import derive_vehicle_parameters
from auv_sim_node.plant import Plant
from larc_common.params import load_parameters
from larc_dynamics_ctrl.config import build_law, ControllerConfig, NODE_NAME, SCHEMA
from larc_dynamics_ctrl.latency import LatencyPredictor, LoopLatency
from larc_dynamics_ctrl.model import KnownModel
from larc_dynamics_ctrl.tuning import latency_gain_limit, pid_latency_rated, simc_pi
import pytest

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'larc_dynamics_ctrl.yaml'
DT = 0.01
LATE = LoopLatency(command_delay_steps=2, actuator_time_constant=0.05)
# A model of the predictor's form with every term active: (c_u, d_u, d_uu, c_q, ...).
MODEL = (7.2, 0.23, 3.2, 2.7, 0.57, 0.076, 2.7, 0.57, 0.031)
KNOWN = KnownModel(4.5, 0.05, 0.05, 39.24, 39.2, 0.39, 13.0, 1.5, 1.5)


def _euler_step(x: list[float], force: tuple[float, ...], d: tuple[float, ...]) -> list[float]:
    """One Euler step of eq. (9) with disturbance ``d``, sway and heave held (the truth)."""
    theta, u, v, w, q, r = x
    c_u, d_u, d_uu, c_q, d_q, d_qq, c_r, d_r, d_rr = MODEL
    s = math.sin(theta)
    du = (force[0] + c_u * (v * r - w * q) - (d_u + d_uu * abs(u)) * u
          - (KNOWN.weight - KNOWN.buoyancy) * s + d[0]) / KNOWN.m11
    dq = (force[1] + c_q * u * w - (d_q + d_qq * abs(q)) * q - KNOWN.restoring_moment * s
          + d[1]) / KNOWN.m55
    dr = (force[2] - c_r * u * v - (d_r + d_rr * abs(r)) * r + d[2]) / KNOWN.m66
    return [theta + DT * q, u + DT * du, v, w, q + DT * dq, r + DT * dr]


def test_the_prediction_is_exact_on_its_own_model_once_the_disturbance_is_estimated() -> None:
    # The truth is the predictor's own discretisation with a steady disturbance it does not
    # know: the first predictions miss by about N dt d / m, the estimate converges by
    # N / (N + 1) per step, and then the prediction of the state N steps ahead is exact.
    rng = random.Random(5)
    d = (1.5, 0.3, -0.25)
    predictor = LatencyPredictor(LATE, KNOWN, DT)
    f = math.exp(-DT / LATE.actuator_time_constant)
    g = LATE.actuator_time_constant / DT * (1.0 - f)
    x = [0.05, 1.3, 0.02, -0.03, 0.01, 0.12]
    truth, predicted, a = [x], [], (0.0, 0.0, 0.0)
    commands = [(0.0, 0.0, 0.0)] * LATE.command_delay_steps
    for _ in range(400):
        theta, u, v, w, q, r = x
        predicted.append(predictor.predict(theta, u, v, w, q, r, MODEL))
        command = (rng.uniform(2.0, 8.0), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3))
        predictor.push(*command)
        commands.append(command)
        acting = commands.pop(0)
        mean = tuple(c + g * (ai - c) for c, ai in zip(acting, a, strict=True))
        a = tuple(c + f * (ai - c) for c, ai in zip(acting, a, strict=True))
        assert predictor.acted == pytest.approx(mean, abs=1e-15)
        x = _euler_step(x, mean, d)
        truth.append(x)
    n = LATE.command_delay_steps

    def miss(k: int) -> float:
        theta, u, q, r = predicted[k]
        t_theta, t_u, _, _, t_q, t_r = truth[k + n]
        return max(abs(theta - t_theta), abs(u - t_u), abs(q - t_q), abs(r - t_r))
    assert miss(1) > 0.5 * n * DT * d[1] / KNOWN.m55
    assert max(miss(k) for k in range(300, 398)) < 1e-9
    assert predictor.disturbance == pytest.approx(d, abs=1e-9)


def test_the_actuator_model_is_the_simulators() -> None:
    # The lag's output at each step's end equals the plant core's; its step mean is the
    # integral of the exact exponential response.
    vehicle = derive_vehicle_parameters()
    plant = Plant(vehicle, dt=DT, command_delay_steps=2, actuator_time_constant=0.05)
    predictor = LatencyPredictor(LATE, KNOWN, DT)
    rng = random.Random(2)
    a0 = (0.0, 0.0, 0.0)
    pending = [(0.0, 0.0, 0.0)] * 2
    for _ in range(50):
        command = (rng.uniform(-5.0, 5.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0))
        predictor.predict(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, MODEL)
        predictor.push(*command)
        plant.step(*command)
        assert predictor._a == pytest.approx(plant.applied.tau, abs=1e-14)
        pending.append(command)
        c = pending.pop(0)
        steps = 2000
        integral = [sum(ci + (ai - ci) * math.exp(-(j + 0.5) * DT / steps / 0.05)
                        for j in range(steps)) / steps for ci, ai in zip(c, a0, strict=True)]
        assert predictor.acted == pytest.approx(integral, abs=1e-7)
        a0 = plant.applied.tau


def _yaw_loop(gain: float, *, predicted: bool, plant_core: bool) -> float:
    """
    Return |r| after 15 s of ``tau3 = (d_r - K) r``, 2 steps late through a 0.05 s lag.

    The truth is the simulator's plant core (RK4), or with ``plant_core`` False the
    predictor's own discretisation (Euler, exact lag), the model of ``latency_gain_limit``.
    """
    vehicle = replace(derive_vehicle_parameters(), d_rr=0.0, tau3_max=1e6)
    vehicle = replace(vehicle, weight=vehicle.buoyancy)
    known = KnownModel(vehicle.m11, vehicle.m55, vehicle.m66, vehicle.weight, vehicle.buoyancy,
                       vehicle.restoring_moment, 1e6, 1e6, 1e6)
    model = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, vehicle.d_r, 0.0)
    plant = Plant(vehicle, dt=DT, command_delay_steps=2, actuator_time_constant=0.05,
                  nu0=(0.0, 0.0, 0.0, 0.0, 1e-3))
    predictor = LatencyPredictor(LATE, known, DT)
    r = 1e-3
    for _ in range(1500):
        if plant_core:
            r = plant.nu[4]
        measured = r
        if predicted:
            r = predictor.predict(0.0, 0.0, 0.0, 0.0, 0.0, measured, model)[3]
        command = (vehicle.d_r - gain) * r
        predictor.push(0.0, 0.0, command)
        plant.step(0.0, 0.0, command)
        # The truth of the predictor's form: the step mean the actuator model computed.
        r = measured + DT * (predictor.acted[2] - vehicle.d_r * measured) / vehicle.m66
    return abs(plant.nu[4] if plant_core else r)


def test_the_prediction_gives_the_loop_back_its_stability_limit_without_the_delay() -> None:
    # With the state N steps ahead predicted exactly, the delay leaves the characteristic
    # equation: on the predictor's own discretisation the loop turns unstable at the limit
    # of the same loop without the delay (lag kept), to 1 %. On the simulator's RK4 plant
    # core the prediction is not exact (the disturbance estimate takes the difference) but
    # the loop keeps that limit's region, where the unpredicted loop is long unstable.
    vehicle = derive_vehicle_parameters()
    undelayed = latency_gain_limit(vehicle.m66, vehicle.d_r, dt=DT, delay_steps=0,
                                   actuator_time_constant=0.05, compensated_damping=vehicle.d_r)
    delayed = latency_gain_limit(vehicle.m66, vehicle.d_r, dt=DT, delay_steps=2,
                                 actuator_time_constant=0.05, compensated_damping=vehicle.d_r)
    assert delayed < 0.3 * undelayed
    kick = 1e-3  # [rad/s] the initial yaw rate
    assert _yaw_loop(0.99 * undelayed, predicted=True, plant_core=False) < 0.1 * kick
    assert _yaw_loop(1.01 * undelayed, predicted=True, plant_core=False) > 2.0 * kick
    assert _yaw_loop(0.9 * undelayed, predicted=True, plant_core=True) < 1e-5
    assert _yaw_loop(1.5 * undelayed, predicted=True, plant_core=True) > 1e-2
    assert _yaw_loop(0.9 * undelayed, predicted=False, plant_core=True) > 1e-2


def test_arc_and_rc_fly_a_latency_they_predict_as_well_as_none(sim) -> None:
    # The seed's gains, 30 % model error, the seed's disturbance: 2 steps late through a
    # 0.05 s lag, predicted, within 10 % of the prompt loop's error; not predicted, a limit
    # cycle on the pitch and yaw moment limits.
    for kind in ('arc', 'rc'):
        prompt = sim.fly(sim.make_controller(kind), 60.0, disturbance=True)
        predicted = sim.fly(sim.make_controller(kind, latency=LATE), 60.0, disturbance=True,
                            latency=LATE)
        unknown = sim.fly(sim.make_controller(kind), 60.0, disturbance=True, latency=LATE)
        for channel in range(3):
            assert predicted.rms()[channel] <= 1.1 * prompt.rms()[channel], (kind, channel)
        on_limit = sum(o.saturated[1] or o.saturated[2] for o in unknown.outputs)
        assert on_limit > 0.3 * len(unknown.outputs), kind
        assert not any(o.saturated[1] or o.saturated[2] for o in predicted.outputs[500:])


def _config(**latency: float) -> ControllerConfig:
    values = load_parameters(SCHEMA, CONFIG, NODE_NAME)
    return ControllerConfig.from_values({**values, **{f'latency.{k}': v
                                                      for k, v in latency.items()}})


def test_without_a_latency_the_laws_are_the_seeds() -> None:
    config = _config()
    assert not config.latency.present and config.pid == config.pid_configured
    assert build_law(config).predictor is None  # type: ignore[attr-defined]
    assert config.latency_summary().startswith('no loop latency configured')


def test_with_a_latency_arc_and_rc_predict_it_and_pid_is_rated_for_it() -> None:
    config = _config(command_delay_steps=2, actuator_time_constant=0.05)
    for kind in ('arc', 'rc'):
        law = build_law(replace(config, controller_type=kind))
        assert law.predictor.latency == LATE  # type: ignore[attr-defined]
    pid, configured = config.pid, config.pid_configured
    rating = pid_latency_rated(config.known, config.parameters, configured.kp, dt=DT,
                               delay_steps=2, actuator_time_constant=0.05, gain_margin=1.5)
    # Surge keeps ample margin and its gains; pitch and yaw are lowered to limit / 1.5, with
    # SIMC's integral gain for the new K_P.
    assert rating.lowered == (False, True, True)
    assert (pid.kp[0], pid.ki[0]) == (configured.kp[0], configured.ki[0])
    simc = simc_pi(config.known, config.parameters, pid.kp)
    for i in (1, 2):
        assert pid.kp[i] == pytest.approx(rating.limit[i] / 1.5, rel=1e-12)
        assert pid.ki[i] == pytest.approx(simc.ki[i], rel=1e-12)
        assert pid.tracking_time_constant[i] == pytest.approx(simc.integral_time[i])
    assert rating.limit[1] < configured.kp[1]  # the seed's PID is unstable at the latency
    assert config.latency_summary() == ('loop latency 2 steps of 0.01 s through a 0.05 s '
                                        'actuator lag: predicted (the state the command meets, '
                                        'by the model)')
    assert replace(config, controller_type='pid').latency_summary().endswith(
        'PID gains rated for it, K_P = (2.5, 1.459, 1.459)')
