"""Loading the simulator's parameter file and refusing bad values."""

from pathlib import Path

from auv_sim_node.config import build_noise, build_plant, NODE_NAME, SCHEMA, SimConfig
from auv_sim_node.disturbance import SEED_COMPONENTS
from larc_common.params import (
    load_parameters,
    MissingParametersError,
    ParameterError,
    read_ros_parameter_file,
    resolve_parameters,
)
import pytest

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'auv_sim.yaml'


def _with(tmp_path: Path, text: str) -> Path:
    """Write the shipped file as the ``/**`` section, with ``text`` in the node's own."""
    path = tmp_path / 'sim.yaml'
    shipped = CONFIG.read_text(encoding='utf-8').replace(f'{NODE_NAME}:\n', '/**:\n', 1)
    path.write_text(f'{shipped}{NODE_NAME}:\n  ros__parameters:\n' + text, encoding='utf-8')
    return path


REQUIRED = [spec.name for spec in SCHEMA if spec.required]


def test_shipped_config_gives_the_seed_scenario() -> None:
    config = SimConfig.from_values(load_parameters(SCHEMA, CONFIG, NODE_NAME))
    assert config.dt == 0.01
    assert config.initial_eta == (0.0, 0.0, 0.15, 0.0, 0.0)
    assert config.initial_nu == (0.01, 0.0, 0.0, 0.0, 0.0)
    assert config.disturbance.onset == 100.0
    for channel, terms in SEED_COMPONENTS.items():
        got = config.disturbance.components[channel]
        assert [(s.amplitude, s.frequency) for s in got] == [
            (s.amplitude, s.frequency) for s in terms]
        assert [s.phase for s in got] == pytest.approx([s.phase for s in terms], abs=1e-15)
    plant = build_plant(config)
    assert plant.state().eta == (0.0, 0.0, 0.15, 0.0, 0.0)
    assert build_noise(config) is None


def test_the_step_and_the_vehicle_have_no_default_and_the_file_sets_them() -> None:
    assert REQUIRED == ['dt', *(f'vehicle.{name}' for name in
                                ('m11', 'm22', 'm33', 'm55', 'm66', 'd_u', 'd_v', 'd_w', 'd_q',
                                 'd_r', 'd_uu', 'd_vv', 'd_ww', 'd_qq', 'd_rr', 'weight',
                                 'buoyancy', 'restoring_moment', 'tau1_max', 'tau2_max',
                                 'tau3_max'))]
    from_file = read_ros_parameter_file(CONFIG, NODE_NAME)
    for spec in SCHEMA:
        if spec.required:
            assert spec.name in from_file, spec.name
        elif spec.name in from_file:  # what the file leaves out is the same as its default
            assert spec.check(from_file[spec.name], source='') == spec.default, spec.name


@pytest.mark.parametrize('name', REQUIRED)
def test_a_file_without_the_step_or_a_vehicle_value_is_refused_naming_it(name: str) -> None:
    given = read_ros_parameter_file(CONFIG, NODE_NAME)
    del given[name]
    with pytest.raises(MissingParametersError) as refused:
        resolve_parameters(SCHEMA, given, source='vehicle.yaml')
    assert refused.value.missing == {'vehicle.yaml': [name]}
    assert f'vehicle.yaml lacks parameter without a default: {name};' in str(refused.value)


def test_an_empty_file_is_refused_naming_every_missing_key(tmp_path: Path) -> None:
    path = tmp_path / 'empty.yaml'
    path.write_text(f'{NODE_NAME}:\n  ros__parameters:\n    publish_tf: false\n')
    with pytest.raises(MissingParametersError) as refused:
        load_parameters(SCHEMA, path, NODE_NAME)
    assert refused.value.missing == {str(path): sorted(REQUIRED)}
    assert f'lacks {len(REQUIRED)} parameters without a default: dt, vehicle.buoyancy' in str(
        refused.value)


def test_integer_for_a_double_is_refused_like_rclpy_does(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match=r'dt .*write 1\.0, not 1'):
        load_parameters(SCHEMA, _with(tmp_path, '    dt: 1\n'), NODE_NAME)


def test_typo_is_refused_with_the_known_names(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match=r'unknown parameter.*vehicle.m1[^1].*known'):
        load_parameters(SCHEMA, _with(tmp_path, '    vehicle:\n      m1: 4.0\n'), NODE_NAME)


def test_out_of_range_and_inconsistent_values_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match=r'vehicle.d_u.*below the minimum'):
        load_parameters(SCHEMA, _with(tmp_path, '    vehicle:\n      d_u: -1.0\n'), NODE_NAME)
    values = load_parameters(
        SCHEMA, _with(tmp_path, '    disturbance:\n      sway:\n        phases: [0.0]\n'),
        NODE_NAME)
    with pytest.raises(ParameterError, match=r'sway.*same length'):
        SimConfig.from_values(values)
    values = load_parameters(
        SCHEMA, _with(tmp_path, '    initial_eta: [0.0, 0.0, 0.0, 1.6, 0.0]\n'), NODE_NAME)
    with pytest.raises(ParameterError, match='pitch'):
        SimConfig.from_values(values)


def test_noise_switch_builds_the_noise_generator(tmp_path: Path) -> None:
    path = _with(tmp_path, '    sensor_noise:\n      enabled: true\n      position_std: 0.1\n')
    config = SimConfig.from_values(load_parameters(SCHEMA, path, NODE_NAME))
    noise = build_noise(config)
    assert noise is not None and noise.levels.position == 0.1


def test_start_gate_waits_for_every_configured_condition(tmp_path: Path) -> None:
    shipped = SimConfig.from_values(load_parameters(SCHEMA, CONFIG, NODE_NAME))
    assert not shipped.start_gate.holds and shipped.start_gate.missing(0, 0, 0) == []
    assert not shipped.lockstep and shipped.publish_clock
    # What run_sil.sh sets: odometry to guidance, controller and recorder; /clock to six
    # subscriptions; the controller's commands.
    sil = SimConfig.from_values(load_parameters(SCHEMA, _with(
        tmp_path, '    start_after_subscribers: 3\n    start_after_clock_subscribers: 6\n'
                  '    start_after_command_publishers: 1\n    lockstep: true\n'), NODE_NAME))
    gate = sil.start_gate
    assert gate.holds and sil.lockstep
    assert gate.missing(3, 6, 0) == ['auv/wrench_command publishers 0/1']
    assert gate.missing(2, 5, 1) == ['auv/odometry subscriptions 2/3', '/clock subscriptions 5/6']
    assert gate.missing(3, 6, 1) == [] and gate.missing(4, 7, 2) == []


def test_lockstep_needs_the_clock(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match='lockstep needs publish_clock'):
        SimConfig.from_values(load_parameters(SCHEMA, _with(
            tmp_path, '    lockstep: true\n    publish_clock: false\n'), NODE_NAME))
