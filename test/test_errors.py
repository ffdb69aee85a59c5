"""Every error a user can cause is a UserError, and every command line prints it in one line."""

from collections.abc import Callable
import importlib
from pathlib import Path
import pkgutil
from types import ModuleType

from auv_sim_node import demo
from auv_sim_node.plant import PlantError
from auv_sim_node.stepping import LockstepTimeoutError
from ilc_learner import cli as learn_cli
from ilc_learner.learning import LearnError
from ilc_learner.trial import BagError
from larc_bringup import cli, montecarlo_cli
from larc_bringup.executors import ExecutorError
from larc_bringup.graph import GraphError
from larc_bringup.montecarlo import FlightFailedError
from larc_common.cdr import CdrLayoutError
from larc_common.conversions import FrameError
from larc_common.errors import UserError
from larc_common.files import OutputExistsError, OutputPathError
from larc_common.kernels import KernelError
from larc_common.params import MissingParametersError, ParameterError
from larc_guidance.profile import ProfileError
from larc_guidance.trajectory import TrajectoryError
from larc_guidance.trial_clock import OdometryTimeoutError
from larc_recording.recover import BagRecoveryError
import pytest

USER_ERRORS = {
    ParameterError: ValueError, FrameError: ValueError, OutputExistsError: FileExistsError,
    OutputPathError: ValueError, TrajectoryError: ValueError, ProfileError: ValueError,
    BagError: ValueError, LearnError: ValueError, PlantError: RuntimeError,
    LockstepTimeoutError: RuntimeError, GraphError: RuntimeError,
    OdometryTimeoutError: RuntimeError, CdrLayoutError: ValueError, BagRecoveryError: ValueError,
    ExecutorError: RuntimeError, FlightFailedError: RuntimeError, KernelError: RuntimeError,
}
# Errors built from data, not from a message; each is a subclass of a user error above.
STRUCTURED_ERRORS = {MissingParametersError: ParameterError}
CONFIG = Path(__file__).resolve().parents[1] / 'config'
PACKAGES = ('larc_common', 'auv_sim_node', 'larc_guidance', 'larc_dynamics_ctrl', 'ilc_learner',
            'larc_recording', 'larc_bringup')


@pytest.mark.parametrize('error', USER_ERRORS, ids=lambda error: error.__name__)
def test_user_errors_keep_their_standard_base(error: type[Exception]) -> None:
    assert issubclass(error, UserError)
    assert issubclass(error, USER_ERRORS[error])
    raised = error('the problem; the fix')
    assert str(raised) == 'the problem; the fix'


def test_missing_parameters_are_named_in_one_line_file_by_file() -> None:
    assert issubclass(MissingParametersError, STRUCTURED_ERRORS[MissingParametersError])
    error = MissingParametersError.merged([
        MissingParametersError({'sim.yaml': ['vehicle.m11', 'dt']}),
        MissingParametersError({'guidance.yaml': ['trajectory.cage_radius']}),
        MissingParametersError({'guidance.yaml': ['trajectory.cage_radius']})])
    assert error.missing == {'sim.yaml': ['dt', 'vehicle.m11'],
                             'guidance.yaml': ['trajectory.cage_radius']}
    text = str(error)
    assert '\n' not in text
    assert text.startswith('sim.yaml lacks 2 parameters without a default: dt, vehicle.m11; '
                           'guidance.yaml lacks parameter without a default: '
                           'trajectory.cage_radius; ')


def _defined_errors() -> set[str]:
    found = set()
    for package in PACKAGES:
        path = importlib.import_module(package).__path__
        for info in pkgutil.iter_modules(path, f'{package}.'):
            if info.name.endswith(('_node', 'rclpy_adapters')):
                continue  # rclpy adapters, which define no errors
            module = importlib.import_module(info.name)
            found |= {f'{info.name}.{name}' for name, value in vars(module).items()
                      if isinstance(value, type) and issubclass(value, Exception)
                      and value.__module__ == info.name}
    return found


def test_every_error_class_of_the_stack_is_decided() -> None:
    listed = {f'{error.__module__}.{error.__name__}'
              for error in [*USER_ERRORS, *STRUCTURED_ERRORS]}
    assert _defined_errors() == listed | {'larc_common.errors.UserError'}


# Each command line, and a function it calls inside its error handling.
CLIS = [
    pytest.param('learn', learn_cli.main, learn_cli, 'learn',
                 ['bag', '--config', 'g.yaml', '--out', 'k1.csv'], id='learn'),
    pytest.param('run_sil', cli.trial_main, cli, '_resolve_backend', ['--out', 'bag'],
                 id='run_sil'),
    pytest.param('campaign', cli.campaign_main, cli, '_resolve_backend', ['--out', 'c'],
                 id='campaign'),
    pytest.param('compare', cli.compare_main, cli, '_resolve_backend', ['--out', 'c'],
                 id='compare'),
    pytest.param('montecarlo', montecarlo_cli.main, montecarlo_cli, 'check_campaign',
                 ['--trials', '1', '--out', 'mc'], id='montecarlo'),
    pytest.param('plant_demo', demo.main, demo, 'run_demo',
                 ['--config', str(CONFIG / 'auv_sim.yaml'), '--out', 'demo'], id='plant_demo'),
]


@pytest.mark.parametrize('error', USER_ERRORS, ids=lambda error: error.__name__)
@pytest.mark.parametrize(('prog', 'main', 'module', 'failing', 'argv'), CLIS)
def test_every_cli_prints_a_user_error_in_one_line(
        prog: str, main: Callable[[list[str]], int], module: ModuleType, failing: str,
        argv: list[str], error: type[Exception], monkeypatch, capsys, tmp_path) -> None:
    message = f'{error.__name__} at the step the user can fix; change the input'

    def fail(*args: object, **kwargs: object) -> None:
        raise error(message)

    monkeypatch.setattr(module, failing, fail)
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 1
    assert capsys.readouterr().err == f'{prog}: {message}\n'
