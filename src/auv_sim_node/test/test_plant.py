"""Physics of the plant core, checked against analytic solutions and invariants."""

from dataclasses import replace
import math

from auv_sim_node.disturbance import CompositeDisturbance
from auv_sim_node.hydrodynamics import derive_vehicle_parameters
from auv_sim_node.plant import kinetic_energy, Plant, PlantError, potential_energy, rates
from auv_sim_node.vehicle import VehicleParameters
import numpy as np
import pytest

VEHICLE = derive_vehicle_parameters()
NEUTRAL = replace(VEHICLE, weight=VEHICLE.buoyancy)


def run(plant: Plant, seconds: float, tau=(0.0, 0.0, 0.0)) -> None:
    for _ in range(round(seconds / plant.dt)):
        plant.step(*tau)


def test_neutral_vehicle_at_rest_stays_at_rest() -> None:
    plant = Plant(NEUTRAL, eta0=(1.0, -2.0, 3.0, 0.0, 0.7))
    run(plant, 60.0)
    assert plant.eta == (1.0, -2.0, 3.0, 0.0, 0.7)
    assert plant.nu == (0.0, 0.0, 0.0, 0.0, 0.0)


def test_heavy_vehicle_sinks_at_analytic_terminal_heave_speed() -> None:
    # d_w w + d_ww w^2 = W - B at theta = 0 (the seed vehicle is 0.04 N heavy).
    p = VEHICLE
    net = p.weight - p.buoyancy
    w_terminal = (-p.d_w + math.sqrt(p.d_w**2 + 4.0 * p.d_ww * net)) / (2.0 * p.d_ww)
    plant = Plant(p)
    run(plant, 20.0)
    u, v, w, q, r = plant.nu
    assert w == pytest.approx(w_terminal, rel=1e-9)
    assert (u, v, q, r) == (0.0, 0.0, 0.0, 0.0)


def test_constant_thrust_follows_the_analytic_riccati_solution() -> None:
    # m11 u' = tau1 - d_u u - d_uu u |u| from rest: with the roots u1 > 0 > u2 of
    # d_uu u^2 + d_u u - tau1 = 0, (u - u1)/(u - u2) = (u1/u2) exp(-d_uu (u1 - u2) t / m11).
    p, tau1 = NEUTRAL, 6.0
    disc = math.sqrt(p.d_u**2 + 4.0 * p.d_uu * tau1)
    u1, u2 = (-p.d_u + disc) / (2.0 * p.d_uu), (-p.d_u - disc) / (2.0 * p.d_uu)
    k = p.d_uu * (u1 - u2) / p.m11
    plant = Plant(p)
    for t_check in (0.5, 1.0, 2.0, 5.0, 30.0):
        run(plant, t_check - plant.t, (tau1, 0.0, 0.0))
        ratio = (u1 / u2) * math.exp(-k * plant.t)
        assert plant.nu[0] == pytest.approx((u1 - ratio * u2) / (1.0 - ratio), rel=1e-9)
    assert plant.nu[0] == pytest.approx(u1, rel=1e-12)  # terminal speed, 1.44 m/s here
    assert plant.eta[1:] == (0.0, 0.0, 0.0, 0.0)  # straight and level along north


def _energy(p: VehicleParameters, plant: Plant) -> float:
    return kinetic_energy(p, plant.nu) + potential_energy(p, plant.eta)


def test_mechanical_energy_is_conserved_without_damping() -> None:
    # No damping, no input: Coriolis terms do no work and the hydrostatics derive from a
    # potential. A 1 N heavy vehicle makes the W - B terms matter. The drift is the RK4
    # error: it shrinks by more than 16x when dt halves (so it is not a model defect).
    undamped = replace(VEHICLE, weight=VEHICLE.buoyancy + 1.0,
                       **{name: 0.0 for name in VehicleParameters.names()
                          if name.startswith('d_')})
    drifts = []
    for dt in (0.01, 0.005):
        plant = Plant(undamped, dt=dt, eta0=(0.0, 0.0, 0.0, 0.3, 0.2),
                      nu0=(0.5, 0.1, -0.05, 0.2, -0.1))
        e0 = _energy(undamped, plant)
        worst = 0.0
        for _ in range(round(5.0 / dt)):
            plant.step(0.0, 0.0, 0.0)
            worst = max(worst, abs(_energy(undamped, plant) - e0))
        drifts.append(worst / e0)
    assert drifts[0] < 1e-7
    assert drifts[0] / drifts[1] > 16.0


def test_seed_heave_hydrostatics_would_break_energy_conservation() -> None:
    # The same check on the seed's literal form: the net weight's power (W - B) z' differs
    # from what the printed body-frame terms deliver unless theta = 0.
    net, theta, u, w = 5.0, 0.3, 1.0, -0.1
    gravity_power = net * (-math.sin(theta) * u + math.cos(theta) * w)  # (W - B) z'
    implemented = u * (-net * math.sin(theta)) + w * (net * math.cos(theta))
    seed_printed = w * (-net * math.sin(theta))
    assert implemented == pytest.approx(gravity_power, rel=1e-15)
    assert abs(seed_printed - gravity_power) > 0.5


@pytest.mark.parametrize('restoring', [0.0, VEHICLE.restoring_moment])
def test_damping_only_removes_energy(restoring: float) -> None:
    # With neutral buoyancy and no restoring moment the potential is zero, so the kinetic
    # energy itself never grows; with the restoring moment, kinetic plus potential never
    # grows.
    p = replace(NEUTRAL, restoring_moment=restoring)
    plant = Plant(p, eta0=(0.0, 0.0, 0.0, 0.4, 0.0), nu0=(1.2, 0.3, -0.2, 0.5, -0.4))
    previous = _energy(p, plant)
    for _ in range(3000):
        plant.step(0.0, 0.0, 0.0)
        energy = _energy(p, plant)
        assert energy <= previous + 1e-12
        previous = energy
    assert previous < 1e-3 * _energy(p, Plant(p, eta0=(0.0, 0.0, 0.0, 0.4, 0.0),
                                              nu0=(1.2, 0.3, -0.2, 0.5, -0.4)))


def test_pitch_restoring_oscillates_and_decays_like_a_damped_oscillator() -> None:
    # Small pitch at rest: m55 theta'' + d_q theta' + K theta = 0, K = z_G W - z_B B. The
    # seed vehicle's plane damping is overdamped (zeta = 2.0); with d_q set for zeta = 0.1
    # the restoring moment must produce the analytic underdamped response.
    m55, big_k, zeta = VEHICLE.m55, VEHICLE.restoring_moment, 0.1
    omega = math.sqrt(big_k / m55)
    p = replace(NEUTRAL, d_q=2.0 * zeta * omega * m55, d_qq=0.0)
    theta0 = 1e-3
    plant = Plant(p, dt=0.001, eta0=(0.0, 0.0, 0.0, theta0, 0.0))
    omega_d = omega * math.sqrt(1.0 - zeta**2)
    thetas = []
    for _ in range(8000):
        plant.step(0.0, 0.0, 0.0)
        t = plant.t
        expected = theta0 * math.exp(-zeta * omega * t) * (
            math.cos(omega_d * t) + zeta / math.sqrt(1.0 - zeta**2) * math.sin(omega_d * t))
        assert plant.eta[3] == pytest.approx(expected, abs=1e-6 * theta0)
        thetas.append(plant.eta[3])
    # theta ~ cos(omega_d t - phi), tan(phi) = zeta / sqrt(1 - zeta^2): zeros at
    # omega_d t = pi/2 + phi + k pi, seven of them in 8 s.
    phi = math.atan(zeta / math.sqrt(1.0 - zeta**2))
    crossings = np.count_nonzero(np.diff(np.sign(thetas)))
    assert crossings == math.floor((plant.t * omega_d - phi) / math.pi + 0.5) == 7
    # and the envelope decays as exp(-zeta omega t): below 13 % of theta0 after 7.5 s.
    envelope = theta0 * math.exp(-zeta * omega * 7.5) / math.sqrt(1.0 - zeta**2)
    assert max(abs(x) for x in thetas[-500:]) <= envelope < 0.13 * theta0


def test_seed_vehicle_pitch_is_overdamped_and_returns_without_overshoot() -> None:
    p = replace(NEUTRAL, d_qq=0.0)
    zeta = p.d_q / (2.0 * math.sqrt(p.restoring_moment * p.m55))
    assert zeta > 1.0
    roots = np.roots([p.m55, p.d_q, p.restoring_moment])  # both real and negative
    s1, s2 = sorted(roots.real)
    theta0 = 1e-3
    plant = Plant(p, dt=0.001, eta0=(0.0, 0.0, 0.0, theta0, 0.0))
    for _ in range(5000):
        plant.step(0.0, 0.0, 0.0)
        t = plant.t
        expected = theta0 * (s2 * math.exp(s1 * t) - s1 * math.exp(s2 * t)) / (s2 - s1)
        assert plant.eta[3] == pytest.approx(expected, abs=1e-6 * theta0)
        assert plant.eta[3] > 0.0


def _final_state(dt: float, horizon: float = 4.0) -> np.ndarray:
    # Constant commands (a held command is exact on every grid), a first-order actuator lag
    # (integrated exactly) and the seed disturbance (evaluated at the stage times): the only
    # discretisation error left is the integrator's.
    plant = Plant(VEHICLE, dt=dt, actuator_time_constant=0.3,
                  disturbance=CompositeDisturbance(onset=0.0),
                  eta0=(0.0, 0.0, 1.0, 0.1, 0.2), nu0=(1.0, 0.1, -0.05, 0.05, 0.1))
    run(plant, horizon, (5.0, -0.2, 0.3))
    return np.array(plant.eta + plant.nu)


def test_rk4_error_falls_sixteenfold_when_dt_halves() -> None:
    reference = _final_state(0.02 / 64)
    errors = [float(np.max(np.abs(_final_state(dt) - reference)))
              for dt in (0.02, 0.01, 0.005)]
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    for ratio in ratios:
        assert 16.0 * 0.75 < ratio < 16.0 * 1.25, (errors, ratios)


def test_kinematics_match_an_independently_built_rotation() -> None:
    # eq. (1) with the seed's misprint corrected: position rates are Rz(psi) Ry(theta) nu_1.
    rng = np.random.default_rng(7)
    for _ in range(50):
        theta, psi = rng.uniform(-1.4, 1.4), rng.uniform(-math.pi, math.pi)
        nu = tuple(rng.normal(size=5))
        rz = np.array([[math.cos(psi), -math.sin(psi), 0.0],
                       [math.sin(psi), math.cos(psi), 0.0], [0.0, 0.0, 1.0]])
        ry = np.array([[math.cos(theta), 0.0, math.sin(theta)], [0.0, 1.0, 0.0],
                       [-math.sin(theta), 0.0, math.cos(theta)]])
        eta_dot, _ = rates(VEHICLE, (0.0, 0.0, 0.0, theta, psi), nu, (0.0, 0.0, 0.0),
                           (0.0,) * 5)
        np.testing.assert_allclose(eta_dot[:3], rz @ ry @ np.array(nu[:3]), atol=1e-14)
        assert eta_dot[3] == nu[3]
        assert eta_dot[4] == pytest.approx(nu[4] / math.cos(theta), rel=1e-15)


def test_commands_are_saturated_and_reported() -> None:
    p = VEHICLE
    plant = Plant(p)
    plant.step(2.0 * p.tau1_max, -3.0 * p.tau2_max, 0.5 * p.tau3_max)
    assert plant.applied.tau == (p.tau1_max, -p.tau2_max, 0.5 * p.tau3_max)
    assert plant.applied.saturated == (True, True, False)
    m11_u_dot = plant.nu[0] * p.m11 / plant.dt  # ~ tau1_max over one short step
    assert m11_u_dot == pytest.approx(p.tau1_max, rel=1e-3)


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_non_finite_command_is_refused_and_state_untouched(bad: float) -> None:
    plant = Plant(VEHICLE, nu0=(1.0, 0.0, 0.0, 0.0, 0.0))
    before = plant.state()
    with pytest.raises(ValueError, match='non-finite'):
        plant.step(1.0, bad, 0.0)
    assert plant.state() == before


def test_actuator_lag_is_first_order_and_exact() -> None:
    time_constant, command = 0.25, (4.0, 0.5, -0.5)
    plant = Plant(NEUTRAL, actuator_time_constant=time_constant)
    for _ in range(100):
        plant.step(*command)
        factor = 1.0 - math.exp(-plant.t / time_constant)
        for applied, c in zip(plant.applied.tau, command, strict=True):
            assert applied == pytest.approx(c * factor, rel=1e-12)


def test_time_is_step_count_times_dt_without_drift() -> None:
    plant = Plant(NEUTRAL, t0=5.0)
    run(plant, 600.0)
    assert plant.t == 5.0 + 60000 * 0.01


def _perturbed_flight(speed: float, seconds: float) -> Plant:
    # Straight and level at ``speed`` with the thrust that holds it, plus a small heave and
    # yaw-rate perturbation, no feedback.
    p = NEUTRAL
    thrust = p.d_u * speed + p.d_uu * speed * speed
    plant = Plant(p, nu0=(speed, 0.0, 0.01, 0.0, 0.01))
    run(plant, seconds, (thrust, 0.0, 0.0))
    return plant


def _linearised_eigenvalues(speed: float) -> tuple[np.ndarray, np.ndarray]:
    # About straight and level flight at ``speed``: (w, q, theta) and (v, r) decouple.
    p = NEUTRAL
    pitch = np.array([
        [-p.d_w / p.m33, p.m11 * speed / p.m33, 0.0],
        [(p.m33 - p.m11) * speed / p.m55, -p.d_q / p.m55, -p.restoring_moment / p.m55],
        [0.0, 1.0, 0.0]])
    yaw = np.array([[-p.d_v / p.m22, -p.m11 * speed / p.m22],
                    [-(p.m22 - p.m11) * speed / p.m66, -p.d_r / p.m66]])
    return np.linalg.eigvals(pitch), np.linalg.eigvals(yaw)


def test_munk_moment_destabilises_the_bare_hull_as_the_linearisation_predicts() -> None:
    # The seed model has the Munk moments (m33 - m11) u w and -(m22 - m11) u v but no fin
    # moment against them: slow flight is stable, flight at the route speed is not (the
    # hull departs into a tight turn), and the closed loop has to stabilise it.
    for eigenvalues in _linearised_eigenvalues(0.5):
        assert max(eigenvalues.real) < 0.0
    for eigenvalues in _linearised_eigenvalues(1.354):
        assert max(eigenvalues.real) > 0.0
    slow = _perturbed_flight(0.5, 30.0)
    assert max(abs(x) for x in slow.nu[1:]) < 1e-4
    fast = _perturbed_flight(1.354, 30.0)
    assert abs(fast.nu[4]) > 0.5  # yaw rate grew from 0.01 rad/s: a departure


def test_pitch_beyond_pi_over_2_stops_the_simulation_with_a_clear_error() -> None:
    # A pitch moment beyond the restoring moment's maximum pitches the vehicle up to the
    # kinematic singularity of the 5-DOF model.
    plant = Plant(NEUTRAL)
    with pytest.raises(PlantError, match='pi/2'):
        run(plant, 60.0, (0.0, 4.0 * NEUTRAL.restoring_moment, 0.0))
    assert abs(plant.eta[3]) < 0.5 * math.pi


def test_reset_refuses_a_pitch_outside_assumption_1() -> None:
    with pytest.raises(ValueError, match='pi/2'):
        Plant(VEHICLE, eta0=(0.0, 0.0, 0.0, 1.6, 0.0))


def _commands(steps: int) -> list[tuple[float, float, float]]:
    # Varying commands, some beyond the limits, so that saturation shifts with the delay too.
    rng = np.random.default_rng(3)
    limits = np.array(VEHICLE.tau_max())
    return [tuple(float(x) for x in rng.uniform(-1.5, 1.5, 3) * limits) for _ in range(steps)]


@pytest.mark.parametrize(('delay', 'time_constant'), [(1, 0.0), (2, 0.0), (2, 0.05), (7, 0.3)])
def test_command_delay_shifts_the_command_sequence_by_whole_steps(
        delay: int, time_constant: float) -> None:
    # With a delay of N steps the plant flies, step for step and bit for bit, the zero-delay
    # plant fed N zero commands and then the same sequence.
    commands = _commands(400)
    kwargs = {'dt': 0.01, 'actuator_time_constant': time_constant,
              'disturbance': CompositeDisturbance(onset=0.0),
              'eta0': (0.0, 0.0, 1.0, 0.1, 0.2), 'nu0': (1.0, 0.1, -0.05, 0.05, 0.1)}
    delayed = Plant(VEHICLE, command_delay_steps=delay, **kwargs)
    shifted = Plant(VEHICLE, **kwargs)
    saturated = 0
    acting_sequence = [(0.0, 0.0, 0.0)] * delay + commands[:len(commands) - delay]
    for given, acting in zip(commands, acting_sequence, strict=True):
        delayed.step(*given)
        shifted.step(*acting)
        assert delayed.state() == shifted.state()
        assert delayed.applied == shifted.applied
        saturated += any(delayed.applied.saturated)
    assert saturated > 0
    undelayed = Plant(VEHICLE, **kwargs)
    for given in commands:
        undelayed.step(*given)
    assert undelayed.state() != delayed.state()


def test_a_delayed_command_acts_exactly_n_steps_later_and_reset_clears_the_queue() -> None:
    plant = Plant(NEUTRAL, command_delay_steps=3)
    for _ in range(2):
        plant.step(4.0, 0.0, 0.0)
        plant.step(0.0, 0.0, 0.0)
        plant.step(0.0, 0.0, 0.0)
        assert plant.nu == (0.0, 0.0, 0.0, 0.0, 0.0)  # nothing has acted yet
        assert plant.applied.tau == (0.0, 0.0, 0.0)
        plant.step(0.0, 0.0, 0.0)
        assert plant.applied.tau == (4.0, 0.0, 0.0)
        assert plant.nu[0] > 0.0
        plant.reset((0.0, 0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0, 0.0))


def test_a_refused_command_leaves_the_delay_queue_untouched() -> None:
    plant = Plant(NEUTRAL, command_delay_steps=1)
    plant.step(4.0, 0.0, 0.0)
    with pytest.raises(ValueError, match='non-finite'):
        plant.step(math.nan, 0.0, 0.0)
    plant.step(0.0, 0.0, 0.0)
    assert plant.applied.tau == (4.0, 0.0, 0.0)


@pytest.mark.parametrize('bad', [-1, 1.5, True])
def test_a_command_delay_that_is_not_a_whole_number_of_steps_is_refused(bad: object) -> None:
    with pytest.raises(ValueError, match='whole number of steps'):
        Plant(VEHICLE, command_delay_steps=bad)  # type: ignore[arg-type]


def test_delayed_and_lagged_step_response_is_the_lag_started_n_steps_late() -> None:
    # A step command given at t = 0 through N = 2 steps and a 0.05 s lag:
    # tau(t) = c (1 - exp(-(t - N dt) / T)) for t >= N dt, zero before.
    delay, time_constant, command = 2, 0.05, (4.0, 0.5, -0.5)
    plant = Plant(NEUTRAL, command_delay_steps=delay, actuator_time_constant=time_constant)
    for _ in range(60):
        plant.step(*command)
        late = max(0.0, plant.t - delay * plant.dt)
        factor = 1.0 - math.exp(-late / time_constant)
        for applied, c in zip(plant.applied.tau, command, strict=True):
            assert applied == pytest.approx(c * factor, rel=1e-12, abs=1e-15)
