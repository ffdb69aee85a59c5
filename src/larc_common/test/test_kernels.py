"""The kernel backends: switching, refusal without numba, the same bits compiled and not."""

import math
import random
import struct
import subprocess
import sys
import textwrap
import types

from larc_common import kernels
import pytest


@kernels.helper
def _toy_helper(a: float, b: float) -> tuple[float, float]:
    return math.atan2(a, b), a * b + math.sin(b)


@kernels.entry
def _toy_kernel(a: float, b: float) -> tuple[float, float, bool]:
    x, y = _toy_helper(a, b)
    return x + y, math.exp(-abs(y)), x > y


_TOY = _toy_kernel


@pytest.fixture
def restore_backend():
    """Put the interpreted kernels back after a test that switches."""
    yield
    kernels.use('interpreted')


def test_the_interpreted_backend_runs_the_python_functions() -> None:
    assert kernels.backend() == 'interpreted'
    assert _toy_kernel is _TOY


def test_the_compiled_backend_rebinds_each_entry_and_can_switch_back(restore_backend) -> None:
    pytest.importorskip('numba')
    assert kernels.use('compiled') == 'compiled' == kernels.backend()
    compiled = globals()['_toy_kernel']
    assert compiled is not _TOY and kernels.python_function(compiled) is _TOY
    assert kernels.use('interpreted') == 'interpreted'
    assert globals()['_toy_kernel'] is _TOY


def test_compiled_kernels_give_the_interpreted_bits(restore_backend) -> None:
    pytest.importorskip('numba')
    kernels.use('compiled')
    compiled = globals()['_toy_kernel']
    rng = random.Random(5)
    cases = [(rng.gauss(0.0, 1.0) * 10.0 ** rng.uniform(-3, 3),
              rng.gauss(0.0, 1.0) * 10.0 ** rng.uniform(-3, 3)) for _ in range(5000)]
    cases += [(0.0, -0.0), (-0.0, 0.0), (math.inf, 1.0), (math.nan, 1.0)]
    for a, b in cases:
        got, want = compiled(a, b), _TOY(a, b)
        assert [_bits(v) for v in got] == [_bits(v) for v in want], (a, b)


def test_auto_picks_compiled_when_numba_imports(restore_backend, monkeypatch) -> None:
    monkeypatch.setattr(kernels, 'available', lambda: 'numba does not import (ImportError: x)')
    assert kernels.use('auto') == 'interpreted'
    pytest.importorskip('numba')
    monkeypatch.undo()
    assert kernels.use('auto') == 'compiled'


def test_compiled_without_numba_is_refused_with_the_fix(monkeypatch) -> None:
    monkeypatch.setattr(kernels, 'available', lambda: 'numba does not import (ImportError: x)')
    with pytest.raises(kernels.KernelError, match=r'need numba: .*ImportError: x.*pip install '
                                                  r'numba==0\.68\.1.*--kernels interpreted'):
        kernels.use('compiled')
    assert kernels.backend() == 'interpreted' and _toy_kernel is _TOY


def test_asking_for_the_backend_in_use_costs_nothing(restore_backend, monkeypatch) -> None:
    pytest.importorskip('numba')
    kernels.use('compiled')
    # Once prepared, a process does not check CPython's math again, and the same backend
    # again changes nothing.
    monkeypatch.setattr(kernels, '_prepare_compiled', lambda: pytest.fail('prepared again'))
    assert kernels.use('compiled') == 'compiled'
    monkeypatch.undo()
    kernels.use('interpreted')
    monkeypatch.setattr('larc_common.cpython_math.check', lambda: pytest.fail('checked again'))
    assert kernels.use('compiled') == 'compiled'


def test_a_module_imported_after_numba_was_prepared_compiles_too(restore_backend) -> None:
    # Prepared once, switched back, then a new module marks a helper and an entry: the next
    # switch, which prepares nothing, must still find the helper known to numba.
    pytest.importorskip('numba')
    kernels.use('compiled')
    kernels.use('interpreted')
    module = types.ModuleType('late_kernels')
    sys.modules[module.__name__] = module  # for good, as an imported module stays
    exec(textwrap.dedent("""
        import math
        from larc_common import kernels

        @kernels.helper
        def late_helper(x):
            return math.sin(x) * 2.0

        @kernels.entry
        def late_kernel(x):
            return late_helper(x) + 1.0
    """), module.__dict__)
    python = module.late_kernel
    kernels.use('compiled')
    assert module.late_kernel is not python
    assert _bits(module.late_kernel(0.3)) == _bits(python(0.3))


def test_numba_failing_to_prepare_the_kernels_is_a_one_line_refusal(monkeypatch) -> None:
    pytest.importorskip('numba')
    from numba.core.errors import TypingError

    def broken() -> None:
        raise TypingError('Failed in nopython mode pipeline\nmany lines')
    monkeypatch.setattr(kernels, '_prepared', False)
    monkeypatch.setattr('larc_common.cpython_math.check', broken)
    with pytest.raises(kernels.KernelError) as error:
        kernels.use('compiled')
    assert str(error.value).startswith('numba failed to prepare the compiled kernels '
                                       '(TypingError: Failed in nopython mode pipeline); ')
    assert '\n' not in str(error.value)
    assert kernels.backend() == 'interpreted'


def test_an_unknown_backend_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown kernel backend 'fast': use one of "
                                         'interpreted, compiled or auto'):
        kernels.use('fast')


def _bits(value: float | bool) -> str:
    # The IEEE bit pattern: float.hex() would print every NaN alike, whatever its sign.
    return repr(value) if isinstance(value, bool) else struct.pack('<d', value).hex()


def test_the_cores_do_not_import_numba_until_compiled_kernels_are_asked_for() -> None:
    # A node process pays neither numba's import (0.3 s, 65 MB) nor its compilation.
    code = ('import sys; import auv_sim_node.plant, larc_dynamics_ctrl.controller, '
            'larc_guidance.ffc_los, larc_bringup.lockstep_runner; '
            "print('numba' in sys.modules)")
    run = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True)
    assert run.stdout.strip() == 'False'
