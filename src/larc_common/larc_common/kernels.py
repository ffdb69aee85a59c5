"""
The cores' per-step functions, interpreted by Python or compiled by numba: the same bits.

A kernel is a plain function over floats, bools and tuples of them, written in the subset
of Python that numba compiles (no objects, no exceptions; the caller checks and raises). Its
module calls it by its global name, so one source serves both ways of running it:

- :func:`entry` marks a function its module calls from Python once a step (the plant's RK4
  step, the estimator's update); :func:`use` rebinds that module global to numba's compiled
  function, or back to the Python one;
- :func:`helper` marks a function kernels call (``eta_rate``, the box projection); it stays
  the Python function for Python callers, and numba compiles it into the kernels that call
  it (``numba.extending.register_jitable``).

The interpreted backend is the default: a node at 100 Hz does not need compiled cores and
does not pay numba's import (0.3 s, 65 MB) and first compilation. Campaigns ask for
``compiled`` (``larc_montecarlo --kernels``), and so can the benchmarks. Compiled kernels
give the interpreted ones' results bit for bit: numba keeps IEEE arithmetic unless asked for
fast math, its ``sin``, ``cos``, ``atan2``, ``exp`` and ``sqrt`` are the C library's, as
CPython's are, and ``hypot`` and ``remainder`` come from :mod:`larc_common.cpython_math`,
checked against this interpreter's before the compiled backend runs. The tests compare
whole flights. Measurements: ``src/larc_common/doc/kernels.md``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
import contextlib
import math
import sys
from typing import Any, TypeVar

from larc_common.errors import UserError

F = TypeVar('F', bound=Callable[..., Any])

BACKENDS = ('interpreted', 'compiled')
"""What :func:`use` accepts; ``auto`` picks ``compiled`` when numba imports."""

NUMBA_REQUIREMENT = 'numba==0.68.1'
"""The release the project tests its compiled kernels with (requirements/dev.txt)."""


class KernelError(UserError, RuntimeError):
    """The compiled backend was asked for and cannot be had (numba missing or failing)."""


_entries: list[tuple[str, str, Callable[..., Any]]] = []
_helpers: list[Callable[..., Any]] = []
_hooks: list[Callable[[], None]] = []  # what teaches numba a module's compiled-only parts
_hooked: set[int] = set()
_jitable: set[int] = set()  # ids of the helpers numba knows
_compiled: dict[int, Any] = {}  # id of an entry's Python function -> its numba dispatcher
_backend = 'interpreted'


def helper(fn: F) -> F:
    """Mark ``fn`` as called by kernels; return it unchanged."""
    _helpers.append(fn)
    if _backend == 'compiled':
        _make_jitable(fn)
    return fn


def entry(fn: F) -> F:
    """Mark ``fn`` as a kernel its module calls by name; return the backend's function."""
    _entries.append((fn.__module__, fn.__name__, fn))
    if _backend == 'compiled':
        return _dispatcher(fn)  # type: ignore[no-any-return]
    return fn


def when_compiled(hook: Callable[[], None]) -> Callable[[], None]:
    """
    Run ``hook`` once numba is wanted, before any kernel compiles; return it unchanged.

    For what numba must be told in its own terms: an error path's implementation with a
    constant message (numba formats no values into an exception), an ``overload``.
    """
    _hooks.append(hook)
    if _backend == 'compiled':
        _run_hook(hook)
    return hook


def backend() -> str:
    """Return the backend in use: ``interpreted`` or ``compiled``."""
    return _backend


def available() -> str | None:
    """Return None when numba imports, else why not (one line)."""
    try:
        import numba  # noqa: F401
    except Exception as exc:  # an ImportError, or a broken llvmlite
        return f'numba does not import ({type(exc).__name__}: {exc})'
    return None


def use(name: str) -> str:
    """
    Run every kernel with backend ``name`` from now on; return the backend now in use.

    ``auto`` is ``compiled`` when numba imports and ``interpreted`` otherwise. Switching
    between flights is safe; inside one it would mix backends, whose values are the same.

    Raises
    ------
    KernelError
        For ``compiled`` without a working numba, with the way to install it.
    ValueError
        For a name that is not a backend.

    """
    global _backend
    if name == 'auto':
        name = 'interpreted' if available() is not None else 'compiled'
    if name not in BACKENDS:
        choices = ', '.join(BACKENDS)
        raise ValueError(f'unknown kernel backend {name!r}: use one of {choices} or auto')
    if name == 'compiled':
        reason = available()
        if reason is not None:
            raise KernelError(f'the compiled kernels need numba: {reason}; install it with '
                              f"'pip install {NUMBA_REQUIREMENT}' or use the interpreted "
                              'kernels')
        from larc_common import cpython_math
        cpython_math.register()
        mismatch = cpython_math.check()
        if mismatch is not None:
            raise KernelError('the compiled kernels would not give the bits of this Python '
                              f'({mismatch}); use the interpreted kernels')
        for fn in _helpers:
            _make_jitable(fn)
        for hook in _hooks:
            _run_hook(hook)
    _use_hypot(name)
    for module, attribute, fn in _entries:
        setattr(sys.modules[module], attribute,
                _dispatcher(fn) if name == 'compiled' else fn)
    _backend = name
    return name


@contextlib.contextmanager
def using(name: str) -> Iterator[str]:
    """Run the kernels with backend ``name`` (:func:`use`) inside the block, then as before."""
    previous = _backend
    try:
        yield use(name)
    finally:
        use(previous)


def python_function(kernel: Callable[..., Any]) -> Callable[..., Any]:
    """Return the Python function of ``kernel``, compiled or not (for tests, benchmarks)."""
    return getattr(kernel, 'py_func', kernel)


def _use_hypot(name: str) -> None:
    # The float namespace's hypot: math's for Python, CPython's algorithm for numba.
    from larc_common import cpython_math, lanes
    hypot = cpython_math.hypot if name == 'compiled' else math.hypot
    lanes.SCALAR.hypot = hypot  # type: ignore[attr-defined]


def _run_hook(hook: Callable[[], None]) -> None:
    if id(hook) not in _hooked:
        hook()
        _hooked.add(id(hook))


def _make_jitable(fn: Callable[..., Any]) -> None:
    if id(fn) not in _jitable:
        from numba.extending import register_jitable
        register_jitable(fn)
        _jitable.add(id(fn))


def _dispatcher(fn: Callable[..., Any]) -> Any:
    dispatcher = _compiled.get(id(fn))
    if dispatcher is None:
        import numba
        # No on-disk cache: numba's cache is keyed on the kernel's own file and would not see
        # a change in a helper of another module.
        dispatcher = _compiled[id(fn)] = numba.njit(fn)
    return dispatcher
