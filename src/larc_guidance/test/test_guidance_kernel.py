"""FFC-LOS's step compiled by numba: the interpreted guidance's bits."""

import math
import random
import struct

from larc_common import kernels
from larc_common.lanes import SCALAR
from larc_guidance import ffc_los
from larc_guidance.ffc_los import FfcLosGuidance, GuidanceGains
import pytest


def _bits(values) -> tuple[str, ...]:
    flat = []
    for value in values:
        flat.extend(value if isinstance(value, tuple) else (value,))
    return tuple(struct.pack('<d', v).hex() for v in flat)


def _cases() -> list[tuple]:
    """Random steps; a fifth of them slow (below min_course_speed) or at rest."""
    rng = random.Random(12)
    law = FfcLosGuidance._law_of(GuidanceGains())
    cases = []
    for k in range(20000):
        slow = k % 5 == 0
        scale = 0.0 if k % 50 == 0 else (0.05 if slow else 1.2)
        eta = (rng.gauss(0.0, 3.0), rng.gauss(0.0, 3.0), rng.gauss(5.0, 3.0),
               rng.uniform(-0.6, 0.6), rng.uniform(-4.0, 4.0))
        nu = (scale * rng.uniform(0.2, 1.0), scale * rng.gauss(0.0, 0.2),
              scale * rng.gauss(0.0, 0.2), rng.gauss(0.0, 0.1), rng.gauss(0.0, 0.2))
        position = (rng.gauss(0.0, 3.0), rng.gauss(0.0, 3.0), rng.gauss(5.0, 3.0))
        reference = (rng.uniform(-0.5, 0.5), rng.uniform(-math.pi, math.pi),
                     rng.gauss(0.0, 0.05), rng.gauss(0.0, 0.2), rng.uniform(0.5, 1.5))
        feedforward = tuple(rng.gauss(0.0, 0.1) for _ in range(3))
        rate = tuple(rng.gauss(0.0, 0.02) for _ in range(3))
        cases.append((law, eta, nu, position, *reference, feedforward, rate))
    return cases


def test_compiled_and_interpreted_guidance_give_the_same_bits() -> None:
    pytest.importorskip('numba')
    cases = _cases()
    interpreted = [_bits(ffc_los._ffc_los(*case)) for case in cases]
    with kernels.using('compiled'):
        kernel = ffc_los._ffc_los
        assert kernel is not kernels.python_function(kernel)
        compiled = [_bits(kernel(*case)) for case in cases]
    assert compiled == interpreted
    # The slow branch (pitch and heading errors wrapped) ran, and the course angle's.
    slow = [case for case in cases if math.hypot(*case[2][:3]) < 0.2]
    assert 3000 < len(slow) < len(cases) - 10000


def test_the_float_namespace_wraps_as_wrap_to_pi() -> None:
    for angle in (7.0, -7.0, math.pi, -math.pi, 3 * math.pi, -0.0, math.inf):
        want = ffc_los.wrap_to_pi(angle)
        got = SCALAR.wrap(angle, True)
        assert struct.pack('<d', got) == struct.pack('<d', want)


def test_changing_the_gains_changes_the_law_the_kernel_takes() -> None:
    guidance = FfcLosGuidance(GuidanceGains(), 'x')
    guidance.gains = GuidanceGains(k_x=0.5)
    assert guidance._law == FfcLosGuidance._law_of(GuidanceGains(k_x=0.5))
    assert guidance._law[3] == 0.5
