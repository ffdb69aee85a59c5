"""
CPython's ``math.hypot`` and ``math.remainder`` for the compiled kernels, bit for bit.

numba's ``hypot`` is the C library's, not CPython's correctly rounded ``vector_norm`` (a few
in 10^3 arguments differ in the last bit), and numba has no ``remainder``. The functions a
kernel calls through ``xp`` (:data:`larc_common.lanes.SCALAR`) therefore reach these: in
Python :func:`hypot` and :func:`remainder` call ``math``'s; compiled, numba runs the
algorithms of CPython's ``Modules/mathmodule.c`` written below (:func:`register`), for the
running interpreter: 3.10 and 3.11 square with Veltkamp splitting, 3.12 and later with a
fused multiply-add. :func:`check` compares the compiled functions with ``math``'s before the
compiled backend runs (``kernels.use``), so an interpreter whose ``math`` differs refuses the
compiled kernels instead of changing a bit. Measurements: ``src/larc_common/doc/kernels.md``.
"""

from __future__ import annotations

from fractions import Fraction
import math
import sys
from typing import Any

_T27 = 134217729.0  # 2^27 + 1, Veltkamp's splitting constant
_DBL_MIN = 2.2250738585072014e-308  # 2^-1022
_NEW_HYPOT = sys.version_info >= (3, 12)  # fused multiply-add, DBL_MIN rescaling


def hypot(*coordinates: float) -> float:
    """Return the Euclidean norm by ``math.hypot``; compiled, CPython's algorithm (2-4)."""
    return math.hypot(*coordinates)


def remainder(x: float, y: float) -> float:
    """Return the IEEE remainder by ``math.remainder``; compiled, CPython's ``m_remainder``."""
    return math.remainder(x, y)


def _fma(x: float, y: float, z: float) -> float:
    """``x * y + z`` rounded once (exact rationals); compiled, LLVM's ``llvm.fma``."""
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        return x * y + z
    exact = Fraction(x) * Fraction(y) + Fraction(z)
    return float(exact) if exact else x * y + z


def _prepare(vec: tuple[float, ...]) -> tuple[float, bool]:
    # math_hypot_impl: the largest magnitude (x > max keeps the first of equals) and NaNs.
    largest = 0.0
    found_nan = False
    for x in vec:
        found_nan |= x != x
        if x > largest:
            largest = x
    return largest, found_nan


def _split(x: float) -> tuple[float, float]:
    # Veltkamp: x = hi + lo exactly, each half of the significand, so hi * hi is exact.
    t = x * _T27
    hi = t - (t - x)
    return hi, x - hi


def _add(total: float, x: float) -> tuple[float, float]:
    # Fast two-sum (|total| >= |x| here): the rounded sum and its exact rounding error.
    rounded = total + x
    return rounded, (total - rounded) + x


def _norm_veltkamp(vec: tuple[float, ...], largest: float) -> float:
    # vector_norm of CPython 3.10 and 3.11: lossless scaling, Veltkamp-split squares summed
    # with their rounding errors, a square root and one differential correction.
    csum = 1.0
    frac1 = 0.0
    frac2 = 0.0
    frac3 = 0.0
    max_e = math.frexp(largest)[1]
    scale = math.ldexp(1.0, -max_e)
    for v in vec:
        hi, lo = _split(v * scale)
        csum, error = _add(csum, hi * hi)
        frac1 += error
        csum, error = _add(csum, 2.0 * hi * lo)
        frac2 += error
        frac3 += lo * lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2 + frac3))
    hi, lo = _split(h)
    csum, error = _add(csum, -hi * hi)
    frac1 += error
    csum, error = _add(csum, -2.0 * hi * lo)
    frac2 += error
    csum, error = _add(csum, -lo * lo)
    frac3 += error
    x = csum - 1.0 + (frac1 + frac2 + frac3)
    return (h + x / (2.0 * h)) / scale


def _norm_fma(vec: tuple[float, ...], largest: float, divisor: float) -> float:
    # vector_norm of CPython 3.12: squares as exact double-length products (fma), sums as
    # exact double-length sums, a square root and one differential correction.
    csum = 1.0
    frac1 = 0.0
    frac2 = 0.0
    max_e = math.frexp(largest)[1]
    scale = math.ldexp(1.0, -max_e)
    for v in vec:
        x = (v / divisor) * scale
        square = x * x
        csum, error = _add(csum, square)
        frac2 += error
        frac1 += _fma(x, x, -square)
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    square = -h * h
    csum, error = _add(csum, square)
    frac2 += error
    frac1 += _fma(-h, h, -square)
    x = csum - 1.0 + (frac1 + frac2)
    h += x / (2.0 * h)
    return h / scale


def _magnitudes2(c: tuple[float, ...]) -> tuple[float, float]:
    return abs(c[0]), abs(c[1])


def _magnitudes3(c: tuple[float, ...]) -> tuple[float, float, float]:
    return abs(c[0]), abs(c[1]), abs(c[2])


def _magnitudes4(c: tuple[float, ...]) -> tuple[float, float, float, float]:
    return abs(c[0]), abs(c[1]), abs(c[2]), abs(c[3])


def _vector_norm(vec: tuple[float, ...]) -> float:
    largest, found_nan = _prepare(vec)
    if largest == math.inf:
        return largest
    if found_nan:
        return math.nan
    if largest == 0.0 or len(vec) <= 1:
        return largest
    if math.frexp(largest)[1] >= -1023:
        return _norm_fma(vec, largest, 1.0) if _NEW_HYPOT else _norm_veltkamp(vec, largest)
    # The largest magnitude is subnormal: 3.12 rescales by DBL_MIN, 3.10-3.11 divide by it.
    if _NEW_HYPOT:
        return _DBL_MIN * _norm_fma(vec, largest / _DBL_MIN, _DBL_MIN)
    csum = 1.0
    frac1 = 0.0
    for v in vec:
        x = v / largest
        csum, error = _add(csum, x * x)
        frac1 += error
    return largest * math.sqrt(csum - 1.0 + frac1)


def _remainder(x: float, y: float) -> float:
    # m_remainder: exact, from fmod and a comparison with the half-way point.
    if math.isfinite(x) and math.isfinite(y):
        if y == 0.0:
            return math.nan
        absx = abs(x)
        absy = abs(y)
        m = _fmod(absx, absy)
        c = absy - m
        if m < c:
            r = m
        elif m > c:
            r = -c
        else:  # a tie: the even multiple
            r = m - 2.0 * _fmod(0.5 * (absx - m), absy)
        return math.copysign(1.0, x) * r
    if x != x:
        return x
    if y != y:
        return y
    if math.isinf(x):
        return math.nan
    return x


def _fmod(x: float, y: float) -> float:
    """``math.fmod``; compiled to ``numpy.fmod`` (the C library's exact ``fmod``)."""
    return math.fmod(x, y)


_registered = False


def register() -> None:
    """Teach numba :func:`hypot` and :func:`remainder` as CPython computes them (once)."""
    global _registered
    if _registered:
        return
    from llvmlite import ir  # type: ignore[import-untyped]
    from numba import types
    from numba.extending import intrinsic, overload, register_jitable
    import numpy as np

    @intrinsic
    def llvm_fma(typingctx: Any, x: Any, y: Any, z: Any) -> Any:
        signature = types.float64(types.float64, types.float64, types.float64)

        def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
            double = ir.DoubleType()
            function = builder.module.declare_intrinsic(
                'llvm.fma', [double], ir.FunctionType(double, [double, double, double]))
            return builder.call(function, args)
        return signature, codegen

    @overload(_fma)
    def _fma_compiled(x, y, z):  # type: ignore[no-untyped-def]
        def impl(x, y, z):  # type: ignore[no-untyped-def]
            return llvm_fma(x, y, z)  # type: ignore[call-arg]
        return impl

    @overload(_fmod)
    def _fmod_compiled(x, y):  # type: ignore[no-untyped-def]
        def impl(x, y):  # type: ignore[no-untyped-def]
            return np.fmod(x, y)
        return impl

    for function in (_prepare, _split, _add, _norm_veltkamp, _norm_fma, _vector_norm,
                     _remainder, _magnitudes2, _magnitudes3, _magnitudes4):
        register_jitable(function)

    # numba compares the typing function's signature with the implementation's, annotations
    # included: neither is annotated.
    @overload(hypot)
    def _hypot_compiled(*coordinates):  # type: ignore[no-untyped-def]
        magnitudes = {2: _magnitudes2, 3: _magnitudes3, 4: _magnitudes4}.get(len(coordinates))
        if magnitudes is None:
            return None

        def impl(*coordinates):  # type: ignore[no-untyped-def]
            return _vector_norm(magnitudes(coordinates))
        return impl

    @overload(remainder)
    def _remainder_compiled(x, y):  # type: ignore[no-untyped-def]
        def impl(x, y):  # type: ignore[no-untyped-def]
            return _remainder(x, y)
        return impl

    _registered = True


def check(samples: int = 20000) -> str | None:
    """
    Compare the compiled math with ``math``'s; None if it gives the same values.

    The compiled :func:`hypot` and :func:`remainder`, and numba's ``atan``, ``atan2``,
    ``log`` and ``exp`` (which the kernels and the compiled lanes of :mod:`larc_common.lanes`
    call).
    ``samples`` draws per arity, of mixed magnitudes, signed zeros, subnormals, inf and NaN,
    and ties of ``remainder``; returns the first difference, in one line, otherwise.
    """
    import random
    import struct

    import numba
    import numpy as np

    register()

    @numba.njit
    def compiled(values: Any, arity: int) -> Any:
        out = np.empty(values.shape[0])
        for i in range(values.shape[0]):
            a, b, c, d = values[i, 0], values[i, 1], values[i, 2], values[i, 3]
            if arity == 2:
                out[i] = hypot(a, b)
            elif arity == 3:
                out[i] = hypot(a, b, c)
            elif arity == 4:
                out[i] = hypot(a, b, c, d)
            elif arity == 0:
                out[i] = remainder(a, b)
            elif arity == -1:
                out[i] = math.atan(a)
            elif arity == -2:
                out[i] = math.atan2(a, b)
            elif arity == -3:
                out[i] = math.log(abs(a)) if abs(a) > 0.0 else math.nan
            else:
                out[i] = math.exp(a) if a < 709.0 else math.nan
        return out

    rng = random.Random(20261217)
    specials = (0.0, -0.0, math.inf, -math.inf, math.nan, 5e-324, _DBL_MIN, 1.0,
                1.7976931348623157e308, 2.0 ** -1024, math.pi)

    def draw() -> float:
        kind = rng.random()
        if kind < 0.1:
            return rng.choice(specials) * rng.choice((-1.0, 1.0))
        exponent = rng.uniform(-300.0, 300.0) if kind < 0.5 else rng.uniform(-3.0, 3.0)
        return rng.gauss(0.0, 1.0) * math.pow(10.0, exponent)

    def subnormal() -> float:
        bits = rng.getrandbits(52) | (rng.getrandbits(1) << 63)
        return float(struct.unpack('<d', struct.pack('<Q', bits))[0])

    rows = [[draw() for _ in range(4)] for _ in range(samples)]
    # Every magnitude subnormal: the branch where CPython 3.11 and 3.12 differ.
    rows += [[subnormal() for _ in range(4)] for _ in range(samples // 4)]
    # remainder(x, 2 pi) near and at its ties, as wrap_to_pi takes it.
    two_pi = 2.0 * math.pi
    rows += [[(k + 0.5) * two_pi * rng.choice((-1.0, 1.0)), two_pi, 0.0, 0.0]
             for k in range(200)]
    rows += [[rng.uniform(-50.0, 50.0), two_pi, 0.0, 0.0] for _ in range(samples)]
    values = np.array(rows)
    for arity, reference in ((2, lambda r: math.hypot(r[0], r[1])),
                             (3, lambda r: math.hypot(r[0], r[1], r[2])),
                             (4, lambda r: math.hypot(*r)),
                             (0, _remainder_or_nan),
                             (-1, lambda r: math.atan(r[0])),
                             (-2, lambda r: math.atan2(r[0], r[1])),
                             (-3, lambda r: math.log(abs(r[0])) if abs(r[0]) > 0.0
                              else math.nan),
                             # Below exp's overflow, where math raises.
                             (-4, lambda r: math.exp(r[0]) if r[0] < 709.0 else math.nan)):
        got = compiled(values, arity).tolist()
        for row, value in zip(rows, got, strict=True):
            want = reference(row)
            if not (value == want or (value != value and want != want)) or \
                    math.copysign(1.0, value) != math.copysign(1.0, want):
                name, count = _CHECKED[arity]
                arguments = [abs(row[0])] if arity == -3 else row[:count]
                return (f'compiled {name} gives {value!r} for {arguments!r}, '
                        f'this Python {want!r}')
    return None


_CHECKED = {2: ('hypot of 2', 2), 3: ('hypot of 3', 3), 4: ('hypot of 4', 4),
            0: ('remainder', 2), -1: ('atan', 1), -2: ('atan2', 2), -3: ('log', 1),
            -4: ('exp', 1)}
"""What check() compares, by its code: the name and the arguments a row gives it."""


def _remainder_or_nan(row: list[float]) -> float:
    try:
        return math.remainder(row[0], row[1])
    except ValueError:  # math_2 raises where m_remainder returns NaN (inf, or y = 0)
        return math.nan
