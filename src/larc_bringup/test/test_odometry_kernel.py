"""The odometry's quaternion round trip compiled: the graph's attitude, bit for bit."""

import math
import random

from larc_bringup import lockstep_runner
from larc_common import conversions as cv
from larc_common import cpython_math, frames, kernels
from larc_common.lanes import SCALAR
from larc_common.state import VehicleState
import pytest


@pytest.fixture
def restore_backend():
    """Put the interpreted kernels back after the test."""
    yield
    kernels.use('interpreted')


def _angles() -> list[tuple[float, float]]:
    rng = random.Random(8)
    angles = [(rng.uniform(-1.5, 1.5), rng.uniform(-4.0, 4.0)) for _ in range(20000)]
    # Near gimbal lock, at the wrap of yaw, signed zeros, turns beyond pi.
    angles += [(s * (0.5 * math.pi - 10.0 ** -k), rng.uniform(-math.pi, math.pi))
               for k in range(1, 17) for s in (1.0, -1.0)]
    angles += [(0.0, math.pi), (0.0, -math.pi), (-0.0, -0.0), (0.3, 7.0 * math.pi),
               (0.2, -1e6), (1e-300, 5e-324)]
    return angles


def test_the_compiled_round_trip_gives_the_interpreted_bits(restore_backend) -> None:
    pytest.importorskip('numba')
    angles = _angles()
    interpreted = [tuple(v.hex() for v in lockstep_runner._received_attitude(*a))
                   for a in angles]
    kernels.use('compiled')
    kernel = lockstep_runner._received_attitude
    assert kernel is not kernels.python_function(kernel)
    # SCALAR's hypot is math.hypot in Python and CPython's algorithm compiled.
    assert SCALAR.hypot is cpython_math.hypot
    compiled = [tuple(v.hex() for v in kernel(*a)) for a in angles]
    assert compiled == interpreted


def test_the_round_trip_is_what_a_node_reads_from_the_odometry_message() -> None:
    # The embedded runner's shortcut against the conversion the guidance node applies.
    rng = random.Random(9)
    for _ in range(2000):
        state = VehicleState(rng.uniform(0.0, 600.0),
                             (rng.gauss(0.0, 5.0), rng.gauss(0.0, 5.0), rng.gauss(5.0, 5.0),
                              rng.uniform(-1.5, 1.5), rng.uniform(-4.0, 4.0)),
                             tuple(rng.gauss(0.0, 1.0) for _ in range(5)))
        x, y, z, theta, psi = state.eta
        u, v, w, q, r = state.nu
        sec, nanosec = divmod(lockstep_runner.stamp_ns(state.t), 10**9)
        from_message = cv.state_from_pose_twist(
            cv.seconds_from_sec_nanosec(sec, nanosec), 'odom_ned', 'base_link_fsd',
            (x, y, z), frames.euler_zyx_to_quaternion(0.0, theta, psi), (u, v, w),
            (0.0, q, r))
        assert lockstep_runner.received_odometry(state) == from_message


def test_compiled_kernels_are_refused_where_they_would_change_a_bit(monkeypatch) -> None:
    pytest.importorskip('numba')
    monkeypatch.setattr(kernels, '_prepared', False)  # as in a new process
    monkeypatch.setattr(cpython_math, 'check', lambda: 'compiled hypot of 2 gives 1.0 ...')
    with pytest.raises(kernels.KernelError, match=r'would not give the bits of this Python '
                                                  r'\(compiled hypot of 2 .*interpreted'):
        kernels.use('compiled')
    assert kernels.backend() == 'interpreted'
    kernel = lockstep_runner._received_attitude
    assert kernel is kernels.python_function(kernel)
