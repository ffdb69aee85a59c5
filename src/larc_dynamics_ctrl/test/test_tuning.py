"""The latency rating of the gains: stability limits against the math and the plant core."""

from dataclasses import replace
import math
from pathlib import Path

from auv_sim_node.hydrodynamics import derive_vehicle_parameters, rounded
from auv_sim_node.plant import Plant
from larc_common.params import load_parameters
from larc_dynamics_ctrl.config import ControllerConfig, NODE_NAME, SCHEMA
from larc_dynamics_ctrl.tuning import latency_gain_limit, latency_rated
import pytest

CONFIG = Path(__file__).resolve().parents[3] / 'config'
DT = 0.01
M = 0.050744  # pitch and yaw inertia [kg m^2]


@pytest.mark.parametrize(('steps', 'limit_times_dt_over_m'), [
    (0, 2.0),                       # pole 1 - K dt / m leaves the unit circle at -1
    (1, 1.0),                       # z^2 - z + K dt / m: Jury |a0| < 1
    (2, (math.sqrt(5.0) - 1.0) / 2.0),  # z^3 - z^2 + a: Jury 1 - a^2 > a
])
def test_an_undamped_channels_limit_is_the_analytic_one(steps: int,
                                                        limit_times_dt_over_m: float) -> None:
    limit = latency_gain_limit(M, 0.0, dt=DT, delay_steps=steps, actuator_time_constant=0.0)
    assert limit == pytest.approx(limit_times_dt_over_m * M / DT, rel=1e-8)


def test_damping_the_law_cancels_leaves_the_sampled_data_limit_and_other_damping_adds() -> None:
    # Without delay: pole 1 - (K + d - d_hat) dt / m, so K < 2 m / dt - d + d_hat.
    d = 0.574
    assert latency_gain_limit(M, d, dt=DT, delay_steps=0, actuator_time_constant=0.0,
                              compensated_damping=d) == pytest.approx(2.0 * M / DT, rel=1e-8)
    assert latency_gain_limit(M, d, dt=DT, delay_steps=0, actuator_time_constant=0.0) == \
        pytest.approx(2.0 * M / DT - d, rel=1e-8)


def test_every_step_of_delay_lowers_the_limit_and_integral_action_lowers_it_further() -> None:
    limits = [latency_gain_limit(M, 0.574, dt=DT, delay_steps=n, actuator_time_constant=0.05,
                                 compensated_damping=0.574) for n in range(5)]
    assert limits == sorted(limits, reverse=True) and len(set(limits)) == 5
    pi = latency_gain_limit(M, 0.574, dt=DT, delay_steps=2, actuator_time_constant=0.05,
                            integral_time=lambda k: min(M / 0.574, 4.0 * M / k))
    assert pi < latency_gain_limit(M, 0.574, dt=DT, delay_steps=2, actuator_time_constant=0.05)


@pytest.mark.parametrize('factor', [0.9, 1.1])
def test_the_limit_is_where_the_simulated_yaw_loop_turns_unstable(factor: float) -> None:
    # The simulator's yaw channel at rest (linear damping only), the command 2 steps late
    # through a 0.05 s lag, under tau3 = (d_r - K) r: a yaw-rate kick decays below the
    # limit and grows above it, as the linear model says.
    vehicle = replace(derive_vehicle_parameters(), d_rr=0.0, tau3_max=1e6)
    limit = latency_gain_limit(vehicle.m66, vehicle.d_r, dt=DT, delay_steps=2,
                               actuator_time_constant=0.05, compensated_damping=vehicle.d_r)
    plant = Plant(replace(vehicle, weight=vehicle.buoyancy), dt=DT, command_delay_steps=2,
                  actuator_time_constant=0.05, nu0=(0.0, 0.0, 0.0, 0.0, 1e-3))
    gain = factor * limit
    for _ in range(1500):
        plant.step(0.0, 0.0, (vehicle.d_r - gain) * plant.nu[4])
    tail = abs(plant.nu[4])
    assert (tail < 1e-5) if factor < 1.0 else (tail > 1e-2)


def _controller(path: Path) -> ControllerConfig:
    return ControllerConfig.from_values(load_parameters(SCHEMA, path, NODE_NAME))


def test_the_latency_rated_file_is_the_rating_of_the_shipped_gains() -> None:
    shipped = _controller(CONFIG / 'larc_dynamics_ctrl.yaml')
    rated = _controller(CONFIG / 'latency_rated' / 'larc_dynamics_ctrl.yaml')
    r = shipped.robust
    tuning = latency_rated(shipped.known, shipped.parameters, k_d=r.k_d, h_max=r.h_max,
                           h_initial=r.h_initial, delta=r.delta, dt=shipped.control_period,
                           delay_steps=2, actuator_time_constant=0.05, gain_margin=1.5)

    def four(values: tuple[float, ...]) -> tuple[float, ...]:
        return tuple(rounded(x, 4) for x in values)
    assert rated.robust.k_d == four(tuning.k_d)
    assert rated.robust.h_max == four(tuning.h_max)
    assert rated.robust.h_initial == four(tuning.h_initial)
    assert rated.pid.kp == four(tuning.pid.kp)
    assert rated.pid.ki == four(tuning.pid.ki)
    assert rated.pid.tracking_time_constant == four(tuning.pid.integral_time)
    # Everything else is the shipped file's, and each loop keeps the margin of 1.5.
    assert replace(rated, robust=shipped.robust, pid=shipped.pid) == shipped
    for i in range(3):
        slope = rated.robust.k_d[i] + rated.robust.h_max[i] / rated.robust.delta
        assert slope <= tuning.robust_limit[i] / 1.5 * (1.0 + 1e-3)
        assert rated.pid.kp[i] <= tuning.pid_limit[i] / 1.5 * (1.0 + 1e-3)
    # The seed's surge loop nearly keeps its gains; pitch and yaw, with 1/89 of the surge
    # inertia, pay the latency.
    assert tuning.scale[0] > 0.9 and max(tuning.scale[1:]) < 0.35
    for name in ('auv_sim.yaml', 'larc_guidance.yaml'):
        assert (CONFIG / 'latency_rated' / name).read_text() == (CONFIG / name).read_text()
