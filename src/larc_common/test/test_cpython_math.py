"""CPython's hypot and remainder compiled for numba: this interpreter's bits, or a refusal."""

from fractions import Fraction
import math
import random
import subprocess
import sys

from larc_common import cpython_math, frames, kernels
import pytest


def test_the_compiled_hypot_and_remainder_give_this_pythons_bits() -> None:
    pytest.importorskip('numba')
    assert cpython_math.check(100_000) is None


def test_the_other_releases_hypot_is_told_apart() -> None:
    # 3.11 squares with Veltkamp splitting, 3.12 with fma: they part only where every
    # magnitude is subnormal, which check() samples. In a process of its own: numba keeps
    # the module's constants as they were at the first compilation.
    pytest.importorskip('numba')
    code = ('from larc_common import cpython_math as m; '
            'm._NEW_HYPOT = not m._NEW_HYPOT; print(m.check())')
    run = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True)
    assert run.stdout.startswith('compiled hypot of ') and 'this Python' in run.stdout


def test_the_python_fma_gives_a_products_exact_rounding_error() -> None:
    # fma(x, y, -fl(x y)) is the product's rounding error exactly (Dekker's two-product):
    # p + e equals x y as rationals. Two roundings (x * y - p) give 0 instead.
    rng = random.Random(2)
    for _ in range(2000):
        x, y = (rng.gauss(0.0, 1.0) * 10.0 ** rng.uniform(-20, 20) for _ in range(2))
        p = x * y
        e = cpython_math._fma(x, y, -p)
        assert Fraction(p) + Fraction(e) == Fraction(x) * Fraction(y)
        assert p + e == p
    x = 1.0 + 2.0 ** -30
    assert cpython_math._fma(x, x, -(x * x)) == 2.0 ** -60
    assert x * x - x * x == 0.0


def test_a_compiled_refusal_names_the_quaternion_without_values() -> None:
    numba = pytest.importorskip('numba')
    with kernels.using('compiled'):
        normalize = numba.njit(lambda q: frames.normalize_quaternion(q))
        assert normalize((0.0, 0.0, 0.0, 2.0)) == (0.0, 0.0, 0.0, 1.0)
        with pytest.raises(ValueError, match=r'cannot normalize quaternion: components must '
                                             'be finite .*compiled kernels name no values'):
            normalize((0.0, 0.0, 0.0, 0.0))
        with pytest.raises(ValueError, match='cannot normalize quaternion'):
            normalize((math.nan, 0.0, 0.0, 1.0))
