"""The Monte Carlo draws: reproducible per trial, inside their ranges, and the cage's speed."""

import math

from larc_bringup.draws import (
    BaseScenario,
    check_envelope,
    DAMPING,
    draw_trial,
    DrawRanges,
    turn_rate,
)
from larc_guidance.trajectory import NetCageSpiral
import numpy as np
import pytest

BASE = BaseScenario(
    nominal={name: 1.0 + i for i, name in enumerate(DAMPING)},
    amplitudes={'surge': (1.5, 0.5), 'sway': (2.0, 0.8), 'heave': (2.5, 1.0),
                'pitch': (0.5, 0.2), 'yaw': (0.4, 0.3)},
    initial_eta=(0.0, 0.0, 0.15, 0.0, 0.0), spiral_duration=150.0, helix_duration=450.0)
DRAWS = [draw_trial(7, i, BASE) for i in range(2000)]


def test_a_trial_is_the_same_whatever_else_is_drawn() -> None:
    assert draw_trial(7, 12, BASE) == DRAWS[12]  # and not a function of how many trials
    assert draw_trial(8, 12, BASE) != DRAWS[12]
    assert DRAWS[12] != DRAWS[13]


def test_coefficients_scatter_uniformly_within_30_percent_of_the_nominal() -> None:
    ratios = np.array([[d.vehicle[n] / BASE.nominal[n] for n in DAMPING] for d in DRAWS])
    assert ratios.min() >= 0.7 and ratios.max() <= 1.3
    # Uniform on [0.7, 1.3]: mean 1, standard deviation 0.6 / sqrt(12); 4 standard errors.
    sigma = 0.6 / math.sqrt(12.0)
    assert np.all(np.abs(ratios.mean(axis=0) - 1.0) < 4.0 * sigma / math.sqrt(len(DRAWS)))
    assert np.allclose(ratios.std(axis=0), sigma, rtol=0.05)


def test_disturbance_amplitudes_scale_by_half_to_one_and_a_half_and_phases_cover_the_circle(
        ) -> None:
    scale = np.array([d.amplitudes['heave'][0] / 2.5 for d in DRAWS])
    phases = np.array([d.phases['yaw'][1] for d in DRAWS])
    assert scale.min() >= 0.5 and scale.max() <= 1.5
    assert phases.min() >= 0.0 and phases.max() < 2.0 * math.pi
    # Uniform phases: the mean resultant length is about 1 / sqrt(N), not near 1.
    assert abs(np.mean(np.exp(1j * phases))) < 4.0 / math.sqrt(len(DRAWS))


def test_the_initial_offset_is_uniform_in_the_lower_half_ball() -> None:
    offsets = np.array([d.initial_offset for d in DRAWS])
    radius = np.linalg.norm(offsets, axis=1)
    assert radius.max() <= 0.5 and np.all(offsets[:, 2] >= 0.0)
    # Uniform in a ball: P(r < R / 2) = 1 / 8; binomial standard error over 2000 draws.
    inner = np.mean(radius < 0.25)
    assert abs(inner - 0.125) < 4.0 * math.sqrt(0.125 * 0.875 / len(DRAWS))
    eta = np.array([d.initial_eta for d in DRAWS])
    assert np.allclose(eta[:, :3] - offsets, (0.0, 0.0, 0.15), atol=1e-15)


def test_latency_and_noise_stay_in_their_ranges() -> None:
    delays = [d.command_delay_steps for d in DRAWS]
    assert set(delays) == {0, 1, 2}
    assert all(0.0 <= d.actuator_time_constant <= 0.1 for d in DRAWS)
    ranges = DrawRanges()
    for name in ('position_std', 'attitude_std', 'linear_velocity_std',
                 'angular_velocity_std'):
        low, high = getattr(ranges, name)
        assert all(low <= d.noise[name] <= high for d in DRAWS)


@pytest.mark.parametrize('index', [0, 1, 2, 3])
def test_the_drawn_turn_rates_fly_the_route_at_the_drawn_speeds(index: int) -> None:
    # The spiral's speed peaks at its end; the helix's is constant: both equal the draw.
    cage = DRAWS[index].cage
    route = NetCageSpiral(cage_radius=cage['cage_radius'], spiral_duration=150.0,
                          spiral_turn_rate=cage['spiral_turn_rate'], helix_duration=450.0,
                          helix_turn_rate=cage['helix_turn_rate'], start_depth=0.15,
                          depth_span=cage['depth_span'])
    speeds = [route.sample(t).speed for t in np.linspace(0.0, 150.0, 301)]
    assert max(speeds) == pytest.approx(cage['spiral_speed'], rel=1e-9)
    assert route.sample(150.0).speed == pytest.approx(cage['spiral_speed'], rel=1e-9)
    for t in (200.0, 400.0, 599.0):
        assert route.sample(t).speed == pytest.approx(cage['helix_speed'], rel=1e-9)
    assert 5.0 <= cage['cage_radius'] <= 15.0 and 8.0 <= cage['depth_span'] <= 25.0


def test_a_speed_the_route_cannot_turn_at_is_refused() -> None:
    assert turn_rate(1.0, 10.0, 0.6) == pytest.approx(0.08)  # 3-4-5: 0.8 m/s of turning
    with pytest.raises(ValueError, match=r'cannot fly at 0\.5 m/s'):
        turn_rate(0.5, 10.0, 0.6)


def test_the_fastest_draw_stays_inside_the_surge_thrust() -> None:
    nominal = {'d_u': 0.22567, 'd_uu': 3.1786}
    surge = {'surge': (1.5, 0.5)}
    # 1.3 (0.22567 * 1.4 + 3.1786 * 1.96) + 1.5 * 2.0 = 11.51 N, of the seed's 13.166 N.
    assert check_envelope(DrawRanges(), nominal, surge, 13.166) == pytest.approx(
        1.3 * (0.22567 * 1.4 + 3.1786 * 1.96) + 3.0)
    with pytest.raises(ValueError, match='lower route_speed'):
        check_envelope(DrawRanges(route_speed=(0.8, 1.6)), nominal, surge, 13.166)


def test_each_flight_of_a_trial_gets_its_own_noise_and_the_rest_of_the_draw() -> None:
    draw = DRAWS[3]
    arc, larc_k1 = draw.sim_overrides(0), draw.sim_overrides(3)
    assert larc_k1['sensor_noise.seed'] == arc['sensor_noise.seed'] + 3
    assert {k: v for k, v in arc.items() if k != 'sensor_noise.seed'} == \
        {k: v for k, v in larc_k1.items() if k != 'sensor_noise.seed'}
