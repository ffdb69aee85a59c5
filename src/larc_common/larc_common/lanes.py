"""
One source for a float and for a NumPy array of lanes, with the same bits in every lane.

A core function written against a namespace ``xp`` (the array-API idiom, as in SciPy)
computes on plain floats with :data:`SCALAR` (``math``, the 10 ms loop's fast path) or on
many samples at once with :data:`LANES`: every sample of a route, every row of a trial
(``src/larc_common/doc/lanes.md``). A branch is written as a selection (``xp.where``, which
computes both sides) or, where one side is rare, as the common case followed by
``if xp.any(rare): value = xp.where(rare, ..., value)``, which costs the scalar path one
test.

Bit for bit: ``+ - * /`` are IEEE operations in both. NumPy's float64 ``sin``, ``cos`` and
``sqrt`` return ``math``'s values on the machines this project runs on (a test checks it:
``test_lanes.py``); its ``arctan2``, ``hypot``, ``arctan`` and ``log`` do not (a few in
10^4 to 10^2 of arguments differ in the last bit), so :data:`LANES` computes those with
``math``, lane by lane, which costs about 0.1 us a lane; with the compiled kernels
(:mod:`larc_common.kernels`) those lanes run compiled, as do the lanes of
:func:`wrap_to_pi`, checked against ``math`` (:func:`larc_common.cpython_math.check`).
"""

from __future__ import annotations

from collections.abc import Callable
import math
import operator
from types import ModuleType, SimpleNamespace
from typing import Any

from larc_common import cpython_math, kernels
import numpy as np

__all__ = ['LANES', 'SCALAR', 'wrap_to_pi']

_TWO_PI = 2.0 * math.pi


@kernels.helper
def wrap_to_pi(angle: float) -> float:
    """Return ``angle`` [rad] wrapped exactly to ``(-pi, pi]``; NaN if it is not finite."""
    if not math.isfinite(angle):
        return math.nan
    wrapped = cpython_math.remainder(angle, _TWO_PI)
    if wrapped <= -math.pi:
        return math.pi
    return wrapped + 0.0


@kernels.helper
def _wrap(angle: float, where: Any = True) -> float:
    return wrap_to_pi(angle)


@kernels.helper
def _select(condition: Any, if_true: Any, if_false: Any) -> Any:
    return if_true if condition else if_false


@kernels.helper
def _clip(x: float, low: float, high: float) -> float:
    if low > x:
        return low
    return high if high < x else x


@kernels.helper
def _first(mask: Any, *values: float) -> tuple[float, ...]:
    return values


@kernels.helper
def _each(function: Callable[..., float], *values: float, where: Any = True) -> float:
    return function(*values)


SCALAR = ModuleType('larc_common.lanes.SCALAR')
"""
Plain floats: ``math``; ``where(c, a, b)`` is ``a if c else b``; ``all`` and ``any`` are
``bool`` (one lane), ``not_`` is ``not``; ``first(mask, *values)`` returns the values (of
the one lane); ``round`` rounds half to even to an int, ``float`` converts an int;
``each(f, *values)`` is ``f(*values)`` (a ``where`` mask is ignored: the one lane is
computed); ``wrap(angle, where)`` is :func:`wrap_to_pi` (``where`` ignored alike).

A module object, not a namespace: numba resolves ``xp.sin`` on a module given as a default
argument, so a compiled kernel can call the functions that take ``xp``
(:mod:`larc_common.kernels`). Its ``hypot`` is :func:`larc_common.cpython_math.hypot`:
``math.hypot`` in Python, CPython's algorithm compiled.
"""
for _name, _value in {
        'sin': math.sin, 'cos': math.cos, 'sqrt': math.sqrt, 'atan': math.atan,
        'atan2': math.atan2, 'hypot': cpython_math.hypot, 'log': math.log, 'where': _select,
        'clip': _clip, 'all': bool, 'any': bool, 'first': _first, 'each': _each,
        'not_': operator.not_, 'round': round, 'float': float, 'wrap': _wrap}.items():
    setattr(SCALAR, _name, _value)
del _name, _value


def _lanewise(function: Callable[..., float]) -> Callable[..., np.ndarray]:
    """Return ``function`` of ``math`` applied lane by lane, as a float64 array."""
    def apply(*arrays: Any) -> np.ndarray:
        columns = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in arrays))
        shape = columns[0].shape
        code = _COMPILED_LANES.get((function, len(columns)))
        if code is not None and kernels.backend() == 'compiled' and not (
                function is math.log and not np.all(columns[0] > 0.0)):
            # The same function compiled (cpython_math.check compares them with math's);
            # a log outside its domain goes to math, which raises.
            flat = [np.ascontiguousarray(c.ravel()) for c in columns]
            flat += [flat[0]] * (4 - len(flat))
            return _math_lanes(code, flat[0], flat[1], flat[2], flat[3]).reshape(shape)
        lists = [c.ravel().tolist() for c in columns]
        values = [function(*args) for args in zip(*lists, strict=True)]
        return np.array(values, dtype=float).reshape(shape)
    apply.__name__ = function.__name__
    apply.__doc__ = f'``math.{function.__name__}`` lane by lane (NumPy differs in last bits).'
    return apply


_COMPILED_LANES = {(math.atan, 1): 1, (math.atan2, 2): 2, (math.hypot, 2): 3,
                   (math.hypot, 3): 4, (math.hypot, 4): 5, (math.log, 1): 6,
                   (wrap_to_pi, 1): 7}
"""The functions :func:`_math_lanes` computes, by function and arity: its ``code``."""


@kernels.entry
def _math_lanes(code: int, a: np.ndarray, b: np.ndarray, c: np.ndarray,
                d: np.ndarray) -> np.ndarray:
    """Return the function of ``code`` (:data:`_COMPILED_LANES`) of the lanes (a kernel)."""
    out = np.empty(a.shape[0])
    for i in range(a.shape[0]):
        if code == 1:
            out[i] = math.atan(a[i])
        elif code == 2:
            out[i] = math.atan2(a[i], b[i])
        elif code == 3:
            out[i] = cpython_math.hypot(a[i], b[i])
        elif code == 4:
            out[i] = cpython_math.hypot(a[i], b[i], c[i])
        elif code == 5:
            out[i] = cpython_math.hypot(a[i], b[i], c[i], d[i])
        elif code == 6:
            out[i] = math.log(a[i])
        else:
            out[i] = wrap_to_pi(a[i])
    return out


def _each_lane(function: Callable[..., float], *values: Any, where: Any = True) -> np.ndarray:
    if where is True:
        return _lanewise(function)(*values)
    columns = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in values), where)
    chosen = columns[-1]
    out = np.full(chosen.shape, math.nan)
    out[chosen] = _lanewise(function)(*(c[chosen] for c in columns[:-1]))
    return out


def _all_lanes(condition: Any) -> bool:
    return bool(np.all(condition))


def _any_lane(condition: Any) -> bool:
    return bool(np.any(condition))


def _first_lane(mask: Any, *values: Any) -> tuple[float, ...]:
    arrays = np.broadcast_arrays(mask, *values)
    index = np.unravel_index(int(np.argmax(arrays[0])), arrays[0].shape)
    return tuple(float(a[index]) for a in arrays[1:])


def _round_lanes(values: Any) -> np.ndarray:
    rounded: np.ndarray = np.rint(values).astype(np.int64)
    return rounded


def _float_lanes(values: Any) -> np.ndarray:
    return np.asarray(values, dtype=float)


def _wrap_lanes(angle: Any, where: Any = True) -> np.ndarray:
    return _each_lane(wrap_to_pi, angle, where=where)


LANES = SimpleNamespace(
    sin=np.sin, cos=np.cos, sqrt=np.sqrt, atan=_lanewise(math.atan),
    atan2=_lanewise(math.atan2), hypot=_lanewise(math.hypot), log=_lanewise(math.log),
    where=np.where, clip=np.clip,
    all=_all_lanes, any=_any_lane, first=_first_lane, each=_each_lane, not_=np.logical_not,
    round=_round_lanes, float=_float_lanes, wrap=_wrap_lanes)
"""
NumPy arrays of lanes, each lane bit for bit what :data:`SCALAR` gives on it;
``first(mask, *values)`` returns the values of the first lane where ``mask`` holds, as
floats (for an error message); ``round`` rounds half to even to int64 (exact below
2^53), ``float`` converts int64 to float64; ``each(f, *values, where=mask)`` applies the
float function ``f`` lane by lane (for a rare branch not worth writing on arrays), only in
the lanes of ``mask`` if given (NaN in the others).
"""
