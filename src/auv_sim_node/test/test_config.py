"""Loading the simulator's parameter file and refusing bad values."""

from pathlib import Path

from auv_sim_node.config import build_noise, build_plant, NODE_NAME, SCHEMA, SimConfig
from auv_sim_node.disturbance import SEED_COMPONENTS
from larc_common.params import load_parameters, ParameterError
import pytest

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'auv_sim.yaml'


def _with(tmp_path: Path, text: str) -> Path:
    path = tmp_path / 'sim.yaml'
    path.write_text(f'{NODE_NAME}:\n  ros__parameters:\n' + text, encoding='utf-8')
    return path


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


def test_defaults_equal_the_shipped_file() -> None:
    from_file = load_parameters(SCHEMA, CONFIG, NODE_NAME)
    defaults = load_parameters(SCHEMA, None, NODE_NAME)
    assert set(from_file) == set(defaults)
    for name, value in defaults.items():
        assert from_file[name] == pytest.approx(value, rel=1e-12), name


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
