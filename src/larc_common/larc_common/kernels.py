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
whole flights. Compiled, a math domain error gives NaN where Python raises; the callers keep
non-finite values out. Measurements: ``src/larc_common/doc/kernels.md``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
import contextlib
import os
import sys
import threading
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
_taught: set[Callable[..., Any]] = set()  # the helpers and hooks numba has been given
_compiled: dict[Callable[..., Any], Any] = {}  # an entry's Python function -> its dispatcher
_backend = 'interpreted'
_prepared = False  # numba knows the helpers, hooks and CPython's math, checked
_lock = threading.Lock()


def helper(fn: F) -> F:
    """Mark ``fn`` as called by kernels; return it unchanged."""
    _helpers.append(fn)
    if _prepared:  # numba was taught the others already (a module imported since)
        _teach(fn, _make_jitable)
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
    if _prepared:
        _teach(hook, _run)
    return hook


def backend() -> str:
    """Return the backend in use: ``interpreted`` or ``compiled``."""
    return _backend


def available() -> str | None:
    """Return None when numba imports, else why not (one line)."""
    if 'numba' not in sys.modules:
        # Intel SVML's sin and cos are not the C library's; numba enables it where found.
        os.environ['NUMBA_DISABLE_INTEL_SVML'] = '1'
    try:
        import numba  # noqa: F401
    except Exception as exc:  # an ImportError, or a broken llvmlite
        return f'numba does not import ({type(exc).__name__}: {exc})'
    return None


def use(name: str) -> str:
    """
    Run every kernel with backend ``name`` from now on; return the backend now in use.

    ``auto`` is ``compiled`` when numba imports and ``interpreted`` otherwise. Asking for the
    backend in use costs nothing; the first switch to ``compiled`` in a process teaches numba
    the helpers and checks CPython's math (:func:`larc_common.cpython_math.check`), about
    2 s. Switching between flights is safe; inside one it would mix backends, whose values
    are the same. Thread-safe, but process-wide: a process runs one backend at a time.

    Raises
    ------
    KernelError
        For ``compiled`` without a working numba (with the way to install it), with a numba
        that would not give this Python's bits, or one that fails to compile them.
    ValueError
        For a name that is not a backend.

    """
    global _backend
    if name == 'auto':
        name = 'interpreted' if available() is not None else 'compiled'
    if name not in BACKENDS:
        choices = ', '.join(BACKENDS)
        raise ValueError(f'unknown kernel backend {name!r}: use one of {choices} or auto')
    with _lock:
        if name == _backend:
            return name
        if name == 'compiled':
            _prepare_compiled()
        for module, attribute, fn in _entries:
            setattr(sys.modules[module], attribute,
                    _dispatcher(fn) if name == 'compiled' else fn)
        _backend = name
    return name


_FALLBACK = ("use the interpreted kernels (kernels.use('interpreted'), larc_montecarlo "
             '--kernels interpreted)')


def _prepare_compiled() -> None:
    """Teach numba the helpers, the hooks and CPython's math, once a process; check them."""
    global _prepared
    reason = available()
    if reason is not None:
        raise KernelError(f'the compiled kernels need numba: {reason}; install it with '
                          f"'pip install {NUMBA_REQUIREMENT}' or {_FALLBACK}")
    if _prepared:
        return
    from larc_common import cpython_math
    try:
        import numba
        if getattr(numba.config, 'USING_SVML', False):
            raise KernelError('numba uses Intel SVML here, whose sin and cos are not the C '
                              "library's: set NUMBA_DISABLE_INTEL_SVML=1 before numba is "
                              f'imported, or {_FALLBACK}')
        cpython_math.register()
        mismatch = cpython_math.check()
        if mismatch is not None:
            raise KernelError('the compiled kernels would not give the bits of this Python '
                              f'({mismatch}); {_FALLBACK}')
        for fn in _helpers:
            _teach(fn, _make_jitable)
        for hook in _hooks:
            _teach(hook, _run)
    except KernelError:
        raise
    except Exception as exc:  # numba's own errors: an untested release, a broken install
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else ''
        raise KernelError(f'numba failed to prepare the compiled kernels '
                          f'({type(exc).__name__}: {first}); {_FALLBACK}') from exc
    _prepared = True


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


def _teach(fn: Callable[..., Any], how: Callable[[Callable[..., Any]], None]) -> None:
    # Once each: a preparation that failed half-way may be retried.
    if fn not in _taught:
        how(fn)
        _taught.add(fn)


def _run(hook: Callable[[], None]) -> None:
    hook()


def _make_jitable(fn: Callable[..., Any]) -> None:
    from numba.extending import register_jitable
    register_jitable(fn)


def _dispatcher(fn: Callable[..., Any]) -> Any:
    dispatcher = _compiled.get(fn)
    if dispatcher is None:
        import numba
        # No on-disk cache: numba's cache is keyed on the kernel's own file and would not see
        # a change in a helper of another module.
        dispatcher = _compiled[fn] = numba.njit(fn)
    return dispatcher
