"""The trial's inputs: typed, validated, and refused before anything runs."""

from dataclasses import replace
from pathlib import Path

from auv_sim_node.config import build_plant
from larc_bringup.trial_inputs import load_trial_inputs, TrialSettings
from larc_common.params import load_parameters, ParameterError
from larc_dynamics_ctrl.config import NODE_NAME, SCHEMA
import pytest

CONFIG = Path(__file__).resolve().parents[3] / 'config'
FILES = {'sim_config': CONFIG / 'auv_sim.yaml', 'guidance_config': CONFIG / 'larc_guidance.yaml',
         'controller_config': CONFIG / 'larc_dynamics_ctrl.yaml'}


def test_inputs_carry_the_controller_type_and_the_model_error() -> None:
    inputs = load_trial_inputs(TrialSettings(controller_type='rc', model_error=0.3, **FILES))
    configured = load_parameters(SCHEMA, FILES['controller_config'], NODE_NAME)
    assert inputs.controller.controller_type == 'rc'
    c_u = configured['model.c_u.nominal']
    assert isinstance(c_u, float)
    assert inputs.controller.parameters.nominal[0] == c_u * (1.0 - 0.3)
    assert inputs.sim.dt == 0.01
    assert inputs.trajectory.duration == pytest.approx(600.0)
    assert inputs.profile is None


@pytest.mark.parametrize(('settings', 'message'), [
    ({'controller_type': 'lqr'}, "controller type 'lqr' is unknown"),
    ({'model_error': 0.6},
     r'model error 0.6 puts model.c_u.nominal \(2.872\) below its bound 3.5894'),
    ({'model_error': 1.0}, r'model error 1.0 must be in \[0, 1\)'),
])
def test_bad_settings_are_refused(settings: dict[str, object], message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        load_trial_inputs(TrialSettings(**{**FILES, **settings}))  # type: ignore[arg-type]


@pytest.mark.parametrize(('old', 'new', 'message'), [
    ('rate: 100.0', 'rate: 50.0', r'reference rate \(50.0 Hz\) to match the simulator step'),
    ('ffc_los_guidance:\n  ros__parameters:\n',
     'ffc_los_guidance:\n  ros__parameters:\n    trajectory:\n      cage_radius: 8.0\n',
     'describe different routes'),
])
def test_inconsistent_guidance_files_are_refused(tmp_path: Path, old: str, new: str,
                                                 message: str) -> None:
    text = FILES['guidance_config'].read_text()
    assert old in text
    guidance = tmp_path / 'larc_guidance.yaml'
    guidance.write_text(text.replace(old, new))
    with pytest.raises(ParameterError, match=message):
        load_trial_inputs(TrialSettings(**{**FILES, 'guidance_config': guidance}))


def test_the_trials_latency_overrides_the_simulator_file() -> None:
    shipped = load_trial_inputs(TrialSettings(**FILES)).sim
    assert (shipped.command_delay_steps, shipped.actuator_time_constant) == (0, 0.0)
    delayed = load_trial_inputs(TrialSettings(command_delay_steps=2,
                                              actuator_time_constant=0.05, **FILES)).sim
    assert (delayed.command_delay_steps, delayed.actuator_time_constant) == (2, 0.05)
    plant = build_plant(delayed)
    assert (plant.command_delay_steps, plant.actuator_time_constant) == (2, 0.05)


@pytest.mark.parametrize(('settings', 'message'), [
    ({'command_delay_steps': -1}, 'command delay -1 must be a whole number of steps'),
    ({'command_delay_steps': 1.5}, 'command delay 1.5 must be a whole number of steps'),
    ({'actuator_time_constant': float('nan')}, 'actuator time constant nan must be >= 0 s'),
    ({'actuator_time_constant': -0.1}, r'actuator time constant -0.1 must be >= 0 s'),
])
def test_a_latency_no_plant_can_fly_is_refused(settings: dict[str, object],
                                               message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        load_trial_inputs(TrialSettings(**{**FILES, **settings}))  # type: ignore[arg-type]


def test_the_controllers_are_told_the_simulators_latency_only_when_asked() -> None:
    late = TrialSettings(command_delay_steps=2, actuator_time_constant=0.05, **FILES)
    unknown = load_trial_inputs(late).controller.latency
    known = load_trial_inputs(replace(late, latency_known=True)).controller
    assert not unknown.present
    assert (known.latency.command_delay_steps, known.latency.actuator_time_constant) == (2, 0.05)
    assert known.pid.kp[1] < known.pid_configured.kp[1]  # rated for it


def test_a_latency_in_steps_of_another_period_is_refused(tmp_path: Path) -> None:
    text = FILES['controller_config'].read_text()
    old = 'control_period: 0.01 '
    assert old in text
    controller = tmp_path / 'larc_dynamics_ctrl.yaml'
    controller.write_text(text.replace(old, 'control_period: 0.005 '))
    settings = replace(TrialSettings(**FILES), controller_config=controller,
                       command_delay_steps=2, latency_known=True)
    refused = r'control_period \(0.005 s\) is not the simulator.s dt \(0.01 s\)'
    with pytest.raises(ParameterError, match=refused):
        load_trial_inputs(settings)
