"""One source on floats and on arrays of lanes: every lane bit for bit the float's result."""

from __future__ import annotations

import math
import struct

from larc_common import frames
from larc_common.kinematics import angular_rates_in_ned, euler_rates_from_ned
from larc_common.lanes import LANES, SCALAR
from larc_common.stamps import seconds_from_sec_nanosec, stamp_sec_nanosec
import numpy as np
import pytest

RNG = np.random.default_rng(20261216)


def bits(value: float) -> int:
    """Return the IEEE-754 bit pattern of ``value`` (tells -0.0 from 0.0)."""
    return int(struct.unpack('<q', struct.pack('<d', value))[0])


def assert_lanes_equal(lanes: tuple[np.ndarray, ...], scalars: list[tuple[float, ...]]) -> None:
    """Assert each lane of ``lanes`` has the bits of the scalar result of that lane."""
    for index, expected in enumerate(scalars):
        got = tuple(float(np.broadcast_to(part, (len(scalars),))[index]) for part in lanes)
        assert [bits(x) for x in got] == [bits(x) for x in expected], (index, got, expected)


def wide_angles(count: int) -> np.ndarray:
    """Angles over several turns, with the exact values where the branches switch."""
    special = [0.0, -0.0, math.pi, -math.pi, 0.5 * math.pi, -0.5 * math.pi, 2.0 * math.pi]
    return np.concatenate([special, RNG.uniform(-4.0 * math.pi, 4.0 * math.pi, count)])


def test_numpys_sin_cos_and_sqrt_are_maths_here() -> None:
    """The premise of LANES: if this fails, the machine's NumPy rounds differently."""
    x = np.concatenate([wide_angles(200_000), RNG.normal(size=1000) * 1e6])
    for name in ('sin', 'cos'):
        lanes = getattr(LANES, name)(x)
        scalar = [getattr(math, name)(v) for v in x.tolist()]
        assert lanes.tolist() == scalar, name
    y = np.abs(x)
    assert np.sqrt(y).tolist() == [math.sqrt(v) for v in y.tolist()]


def test_lanewise_functions_are_maths_lane_by_lane_even_where_numpy_differs() -> None:
    a, b = RNG.normal(size=(2, 50_000)) * np.exp(RNG.uniform(-5.0, 5.0, (2, 50_000)))
    expected = [math.atan2(y, x) for y, x in zip(a.tolist(), b.tolist(), strict=True)]
    assert LANES.atan2(a, b).tolist() == expected  # NumPy's arctan2 differs on some, here
    c, d = RNG.normal(size=(2, 1000))
    assert LANES.hypot(a[:1000], b[:1000], c, d).tolist() == [
        math.hypot(*v) for v in zip(a[:1000].tolist(), b[:1000].tolist(), c.tolist(),
                                    d.tolist(), strict=True)]
    assert LANES.hypot(np.array([3.0]), 4.0).tolist() == [5.0]  # broadcast


def test_selections_and_tests_agree_on_both_namespaces() -> None:
    assert SCALAR.where(True, 1.0, 2.0) == 1.0 and SCALAR.where(False, 1.0, 2.0) == 2.0
    assert SCALAR.clip(2.0, -1.0, 1.0) == 1.0 and SCALAR.clip(-3.0, -1.0, 1.0) == -1.0
    assert bits(SCALAR.clip(-0.0, -1.0, 1.0)) == bits(-0.0)
    x = np.array([2.0, -3.0, -0.0, 0.5])
    assert [bits(v) for v in LANES.clip(x, -1.0, 1.0).tolist()] == [
        bits(SCALAR.clip(v, -1.0, 1.0)) for v in x.tolist()]
    assert LANES.first(x < 0.0, x, 10.0 * x) == (-3.0, -30.0)
    assert SCALAR.first(True, 1.5, 2.5) == (1.5, 2.5)
    assert LANES.all(x < 3.0) and not LANES.all(x < 1.0) and LANES.any(x > 1.0)
    big = np.array([0.5, 1.5, 2.5, 1e15 + 0.5, 599.99 * 1e9])
    assert LANES.round(big).tolist() == [round(v) for v in big.tolist()]  # half to even


def test_quaternions_of_lanes_are_the_quaternions_of_each_angle() -> None:
    count = 20_000
    roll = np.concatenate([np.zeros(7), RNG.uniform(-math.pi, math.pi, count)])
    pitch = np.concatenate([[0.0, -0.0, 0.5 * math.pi, -0.5 * math.pi, math.pi, 0.0, 0.0],
                            RNG.uniform(-0.5 * math.pi, 0.5 * math.pi, count)])
    yaw = wide_angles(count)
    q = frames.euler_zyx_to_quaternion(roll, pitch, yaw, LANES)  # type: ignore[arg-type]
    expected = [frames.euler_zyx_to_quaternion(*a) for a in
                zip(roll.tolist(), pitch.tolist(), yaw.tolist(), strict=True)]
    assert_lanes_equal(q, expected)
    # Back to Euler angles, in gimbal lock as well (pitch +-pi/2 exactly, and quaternions
    # that put cos(pitch) below the lock threshold).
    locked = [(0.5 * math.sqrt(2.0), 0.0, 0.5 * math.sqrt(2.0), 0.0),
              (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)), (0.3, -0.6, 0.3, 0.6),
              (0.0, 0.0, 0.0, -1.0), (0.0, 0.0, -1.0, 0.0), (-0.0, 0.0, 0.0, 2.0)]
    columns = [np.concatenate([c, [v[k] for v in locked]]) for k, c in enumerate(q)]
    euler = frames.quaternion_to_euler_zyx(tuple(columns), LANES)  # type: ignore[arg-type]
    rows = list(zip(*(c.tolist() for c in columns), strict=True))
    assert_lanes_equal(euler, [frames.quaternion_to_euler_zyx(row) for row in rows])
    normalized = frames.normalize_quaternion(tuple(columns), LANES)  # type: ignore[arg-type]
    assert_lanes_equal(normalized, [frames.normalize_quaternion(row) for row in rows])


@pytest.mark.parametrize('bad', [(0.0, 0.0, 0.0, 0.0), (math.nan, 0.0, 0.0, 1.0),
                                 (0.0, math.inf, 0.0, 1.0)])
def test_a_refused_lane_gives_the_error_of_that_quaternion(
        bad: tuple[float, float, float, float]) -> None:
    with pytest.raises(ValueError) as scalar:
        frames.normalize_quaternion(bad)
    lanes = tuple(np.array([0.0, 1.0, v, 2.0]) if k == 3 else np.array([1.0, 0.0, v, 0.0])
                  for k, v in enumerate(bad))
    with pytest.raises(ValueError) as array:
        frames.normalize_quaternion(lanes, LANES)  # type: ignore[arg-type]
    assert str(array.value) == str(scalar.value)


def test_euler_rates_and_stamps_of_lanes_are_each_lanes() -> None:
    psi = wide_angles(2000)
    rates = RNG.normal(size=(4, psi.size))
    omega, omega_rate = angular_rates_in_ned(psi, *rates, LANES)  # type: ignore[arg-type]
    rows = list(zip(psi.tolist(), *(r.tolist() for r in rates), strict=True))
    scalar = [angular_rates_in_ned(*row) for row in rows]
    assert_lanes_equal((*omega, *omega_rate), [(*a, *b) for a, b in scalar])
    back = euler_rates_from_ned(psi, omega, omega_rate, LANES)  # type: ignore[arg-type]
    assert_lanes_equal(back, [euler_rates_from_ned(p, a, b)
                              for p, (a, b) in zip(psi.tolist(), scalar, strict=True)])
    t = np.concatenate([[0.0, 0.01, 599.99, 600.0, 1e-9, 0.5e-9, 1.5e-9],
                        RNG.uniform(0.0, 600.0, 5000)])
    sec, nanosec = stamp_sec_nanosec(t, LANES)  # type: ignore[arg-type]
    assert list(zip(sec.tolist(), nanosec.tolist(), strict=True)) == [
        stamp_sec_nanosec(v) for v in t.tolist()]
    seconds = seconds_from_sec_nanosec(sec, nanosec, LANES)  # type: ignore[arg-type]
    assert seconds.tolist() == [seconds_from_sec_nanosec(*stamp_sec_nanosec(v))
                                for v in t.tolist()]


def test_each_applies_the_float_function_in_the_chosen_lanes_only() -> None:
    calls: list[float] = []

    def wrapped(x: float) -> float:
        calls.append(x)
        return frames.wrap_to_pi(x)

    x = np.array([7.0, -7.0, 0.5, 4.0])
    chosen = np.array([True, False, False, True])
    got = LANES.each(wrapped, x, where=chosen)
    assert calls == [7.0, 4.0]
    assert got[chosen].tolist() == [frames.wrap_to_pi(7.0), frames.wrap_to_pi(4.0)]
    assert np.isnan(got[~chosen]).all()
    assert LANES.each(frames.wrap_to_pi, x).tolist() == [frames.wrap_to_pi(v)
                                                         for v in x.tolist()]
    assert SCALAR.each(frames.wrap_to_pi, 7.0, where=False) == frames.wrap_to_pi(7.0)
    assert SCALAR.not_(True) is False and LANES.not_(chosen).tolist() == [False, True, True,
                                                                          False]


@pytest.mark.parametrize('backend', [
    'interpreted', pytest.param('compiled', marks=pytest.mark.slow)])
def test_each_lanewise_function_gives_maths_bits_on_either_backend(backend: str) -> None:
    pytest.importorskip('numba')
    from larc_common import kernels
    from larc_common.lanes import wrap_to_pi
    kernels.use(backend)
    specials = np.array([0.0, -0.0, math.inf, -math.inf, math.nan, 5e-324, 1e308, -1e308,
                         math.pi, -math.pi])
    a, b, c, d = (np.concatenate([specials, RNG.normal(size=20_000)
                                  * np.exp(RNG.uniform(-30.0, 30.0, 20_000))])
                  for _ in range(4))
    positive = np.abs(a) + 1e-300
    cases = [(LANES.atan, math.atan, (a,)), (LANES.atan2, math.atan2, (a, b)),
             (LANES.hypot, math.hypot, (a, b)), (LANES.hypot, math.hypot, (a, b, c)),
             (LANES.hypot, math.hypot, (a, b, c, d)), (LANES.log, math.log, (positive,)),
             (LANES.wrap, wrap_to_pi, (np.clip(a, -1e300, 1e300) * 1e3,))]
    for lanes, scalar, arguments in cases:
        got = lanes(*arguments).tolist()
        want = [scalar(*v) for v in zip(*(x.tolist() for x in arguments), strict=True)]
        assert [bits(x) for x in got] == [bits(x) for x in want], (scalar.__name__,
                                                                   len(arguments))
    # Shapes are kept, and a log outside its domain raises as math's does.
    assert LANES.atan2(a[:6].reshape(2, 3), 1.0).shape == (2, 3)
    with pytest.raises(ValueError, match='math domain error'):
        LANES.log(np.array([1.0, 0.0]))
