"""Odometry noise statistics and reproducibility."""

import math
import random

from auv_sim_node.sensor_noise import GaussianStream, NoiseLevels, noisy, OdometryNoise
from larc_common.state import VehicleState
import numpy as np
import pytest

STATE = VehicleState(t=3.0, eta=(1.0, 2.0, 3.0, 0.1, 0.2), nu=(1.0, 0.1, 0.0, 0.01, 0.02))
LEVELS = NoiseLevels(position=0.5, attitude=0.01, linear_velocity=0.05, angular_velocity=0.002)


def test_noise_has_zero_mean_and_the_configured_spread() -> None:
    noise, n = OdometryNoise(LEVELS, seed=3), 20000
    samples = np.array([noise.apply(STATE).eta + noise.apply(STATE).nu for _ in range(n)])
    truth = np.array(STATE.eta + STATE.nu)
    sigma = np.array([0.5] * 3 + [0.01] * 2 + [0.05] * 3 + [0.002] * 2)
    errors = samples - truth
    # Mean within 4 standard errors, standard deviation within 4 of its standard errors.
    assert np.all(np.abs(errors.mean(axis=0)) < 4.0 * sigma / math.sqrt(n))
    assert np.all(np.abs(errors.std(axis=0) / sigma - 1.0) < 4.0 / math.sqrt(2.0 * n))


def test_same_seed_same_noise_and_stamp_kept() -> None:
    a, b = OdometryNoise(LEVELS, seed=11), OdometryNoise(LEVELS, seed=11)
    first = a.apply(STATE)
    assert first == b.apply(STATE)
    assert first.t == STATE.t and first != STATE


def test_covariance_diagonals_and_validation() -> None:
    assert LEVELS.pose_variance() == pytest.approx((0.25, 0.25, 0.25, 0.0, 1e-4, 1e-4))
    with pytest.raises(ValueError, match='position'):
        NoiseLevels(position=-1.0)


def gauss_noise(levels: NoiseLevels, seed: int, state: VehicleState) -> VehicleState:
    """Return what ``apply`` gave when it called ``random.Random(seed).gauss`` ten times."""
    g = random.Random(seed).gauss
    x, y, z, th, ps = state.eta
    u, v, w, q, r = state.nu
    sp, sa = levels.position, levels.attitude
    sv, sw = levels.linear_velocity, levels.angular_velocity
    return VehicleState(
        t=state.t,
        eta=(x + g(0.0, sp), y + g(0.0, sp), z + g(0.0, sp), th + g(0.0, sa), ps + g(0.0, sa)),
        nu=(u + g(0.0, sv), v + g(0.0, sv), w + g(0.0, sv), q + g(0.0, sw), r + g(0.0, sw)))


@pytest.mark.parametrize('seed', [0, 1, 7, 2**31 + 5, 2**40 + 3])
def test_the_stream_is_random_gauss_bit_for_bit_across_blocks(seed: int) -> None:
    stream, reference = GaussianStream(seed), random.Random(seed)
    # Takes of odd and even sizes, across several block boundaries.
    taken: list[float] = []
    for size in [10, 3, 1, GaussianStream.BLOCK - 5, 10, GaussianStream.BLOCK * 2 + 1] * 2:
        taken.extend(stream.take(size))
    expected = [reference.gauss(0.0, 1.0) for _ in range(len(taken))]
    assert [v.hex() for v in taken] == [v.hex() for v in expected]


def test_noisy_odometry_is_what_random_gauss_gave_it_signed_zeros_included() -> None:
    zero = VehicleState(t=1.0, eta=(-0.0,) * 5, nu=(-0.0,) * 5)
    for levels in (LEVELS, NoiseLevels(position=0.0, attitude=0.02)):
        for state in (STATE, zero):
            got = OdometryNoise(levels, seed=5).apply(state)
            expected = gauss_noise(levels, 5, state)
            wanted = expected.eta + expected.nu
            assert [v.hex() for v in got.eta + got.nu] == [v.hex() for v in wanted]


def test_a_negative_take_is_refused() -> None:
    with pytest.raises(ValueError, match='count must be >= 0'):
        GaussianStream(1).take(-1)


def test_values_taken_as_arrays_are_the_streams_between_takes() -> None:
    stream, reference = GaussianStream(11), random.Random(11)
    taken: list[float] = []
    for size in (3, GaussianStream.BLOCK * 3 + 7, 10, 0, GaussianStream.BLOCK - 2, 1):
        taken.extend(stream.take(size))
        taken.extend(stream.take_array(size).tolist())
    expected = [reference.gauss(0.0, 1.0) for _ in range(len(taken))]
    assert [v.hex() for v in taken] == [v.hex() for v in expected]
    with pytest.raises(ValueError, match='count must be >= 0'):
        stream.take_array(-1)


def test_the_normals_of_a_flight_are_those_apply_would_use() -> None:
    applied, drawn = OdometryNoise(LEVELS, seed=3), OdometryNoise(LEVELS, seed=3)
    normals = drawn.normals(4)
    assert normals.shape == (4, 10)
    for row in normals:
        got = applied.apply(STATE)
        eta, nu = noisy(STATE.eta, STATE.nu, row, LEVELS.position, LEVELS.attitude,
                        LEVELS.linear_velocity, LEVELS.angular_velocity)
        assert [v.hex() for v in got.eta + got.nu] == [v.hex() for v in eta + nu]
    # Both streams go on alike.
    assert applied.apply(STATE) == drawn.apply(STATE)
