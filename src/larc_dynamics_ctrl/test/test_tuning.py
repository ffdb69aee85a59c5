"""The loops' stability limits at a latency, against the math and the plant core."""

from dataclasses import replace
import math

from auv_sim_node.hydrodynamics import derive_vehicle_parameters
from auv_sim_node.plant import Plant
from larc_dynamics_ctrl.tuning import latency_gain_limit
import pytest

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
