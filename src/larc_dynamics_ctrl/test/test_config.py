"""Loading the controller's parameter file and refusing bad values."""

from dataclasses import asdict
from pathlib import Path

from auv_sim_node.hydrodynamics import derive_vehicle_parameters, rounded
from larc_common.params import (
    load_parameters,
    MissingParametersError,
    ParameterError,
    read_ros_parameter_file,
    resolve_parameters,
)
from larc_dynamics_ctrl.config import (
    build_controller,
    ControllerConfig,
    NODE_NAME,
    SCHEMA,
)
from larc_dynamics_ctrl.laws import AdaptiveRobustLaw, PidLaw
from larc_dynamics_ctrl.model import PARAMETER_NAMES
from larc_dynamics_ctrl.tuning import simc_pi
import pytest

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'larc_dynamics_ctrl.yaml'


def _with(tmp_path: Path, text: str) -> Path:
    """Write the shipped file as the ``/**`` section, with ``text`` in the node's own."""
    path = tmp_path / 'controller.yaml'
    shipped = CONFIG.read_text(encoding='utf-8').replace(f'{NODE_NAME}:\n', '/**:\n', 1)
    path.write_text(f'{shipped}{NODE_NAME}:\n  ros__parameters:\n' + text, encoding='utf-8')
    return path


def _config(tmp_path: Path, text: str) -> ControllerConfig:
    return ControllerConfig.from_values(load_parameters(SCHEMA, _with(tmp_path, text),
                                                        NODE_NAME))


def test_shipped_file_gives_the_seed_settings() -> None:
    config = ControllerConfig.from_values(load_parameters(SCHEMA, CONFIG, NODE_NAME))
    assert config.controller_type == 'arc'
    assert config.stale_timeout == 0.2
    assert config.robust.k_d == (2.5, 8.0, 7.5)
    assert (config.robust.delta, config.robust.gamma_p) == (0.05, 0.5)
    assert config.rls.forgetting_factor == 0.98
    assert config.rls.initial_covariance == 100.0
    assert config.rls.rate_limit == 10.0


def test_the_period_the_vehicle_and_the_model_have_no_default() -> None:
    required = {spec.name for spec in SCHEMA if spec.required}
    assert required == {'control_period', *(f'vehicle.{name}' for name in (
        'm11', 'm55', 'm66', 'weight', 'buoyancy', 'restoring_moment', 'tau1_max', 'tau2_max',
        'tau3_max')), *(f'model.{name}.{bound}' for name in PARAMETER_NAMES
                        for bound in ('nominal', 'min', 'max'))}
    from_file = read_ros_parameter_file(CONFIG, NODE_NAME)
    assert required <= set(from_file)
    for spec in SCHEMA:  # what the file sets beyond those is what a missing key would take
        if not spec.required and spec.name in from_file:
            assert spec.check(from_file[spec.name], source='') == spec.default, spec.name


def test_a_file_without_a_limit_or_a_coefficient_names_every_missing_key() -> None:
    given = read_ros_parameter_file(CONFIG, NODE_NAME)
    for name in ('vehicle.tau2_max', 'model.d_q.nominal', 'control_period'):
        del given[name]
    with pytest.raises(MissingParametersError) as refused:
        resolve_parameters(SCHEMA, given, source='ctrl.yaml')
    assert refused.value.missing == {
        'ctrl.yaml': ['control_period', 'model.d_q.nominal', 'vehicle.tau2_max']}


def test_known_model_and_nominal_coefficients_are_the_hull_derivation() -> None:
    # The controller's nominal model is the derivation of auv_sim_node from Table 2, to the
    # five digits of the simulator's file; the bounds are a factor of two around it.
    derived = asdict(derive_vehicle_parameters())
    config = ControllerConfig.from_values(load_parameters(SCHEMA, CONFIG, NODE_NAME))
    for name in ('m11', 'm55', 'm66', 'weight', 'buoyancy', 'restoring_moment',
                 'tau1_max', 'tau2_max', 'tau3_max'):
        assert getattr(config.known, name) == rounded(derived[name]), name
    theta = {name: derived.get(name) for name in PARAMETER_NAMES}
    theta.update(c_u=derived['m22'], c_q=derived['m33'] - derived['m11'],
                 c_r=derived['m22'] - derived['m11'])
    parameters = config.parameters
    for i, name in enumerate(PARAMETER_NAMES):
        assert parameters.nominal[i] == pytest.approx(theta[name], rel=2e-4), name
        assert parameters.minimum[i] == rounded(0.5 * parameters.nominal[i]), name
        assert parameters.maximum[i] == rounded(2.0 * parameters.nominal[i]), name


def test_pid_gains_follow_the_documented_simc_rule() -> None:
    config = ControllerConfig.from_values(load_parameters(SCHEMA, CONFIG, NODE_NAME))
    tuning = simc_pi(config.known, config.parameters, config.robust.k_d)
    assert config.pid.kp == config.robust.k_d
    assert config.pid.ki == tuple(rounded(x, 4) for x in tuning.ki)
    assert config.pid.tracking_time_constant == tuple(
        rounded(x, 4) for x in tuning.integral_time)
    assert config.pid.kd == (0.0, 0.0, 0.0)
    # SIMC's T_i = min(tau1, 4 (tau_c + theta)): the lag in surge, the speed in pitch/yaw.
    assert tuning.integral_time[0] == tuning.time_constant[0]
    assert tuning.integral_time[1] == pytest.approx(4.0 * config.known.m55 / 8.0)


@pytest.mark.parametrize('kind', ['arc', 'rc', 'pid'])
def test_each_controller_type_builds_its_law(kind: str) -> None:
    values = load_parameters(SCHEMA, CONFIG, NODE_NAME)
    controller = build_controller(values, controller_type=kind)
    assert controller.controller_type == kind
    law = controller.law
    if kind == 'pid':
        assert isinstance(law, PidLaw) and controller.estimate_names == ()
    else:
        assert isinstance(law, AdaptiveRobustLaw)
        assert (law.estimator is not None) == (kind == 'arc')
        assert len(controller.estimates()) == len(controller.estimate_names) == 12


@pytest.mark.parametrize(('text', 'match'), [
    ('    robust:\n      k_d: [2.5, -8.0, 7.5]\n', r'robust.k_d .*-8.0 is below the minimum'),
    ('    pid:\n      ki: [1.0, -1.0, 1.0]\n', r'pid.ki .*below the minimum'),
    ('    rls:\n      forgetting_factor: 0.0\n', r'forgetting_factor.*must be in \(0, 1\]'),
    ('    rls:\n      forgetting_factor: 1.2\n', r'forgetting_factor.*above the maximum'),
    ('    rls:\n      rate_limit: 10\n', r'rate_limit.*write 1\.0, not 1'),
    ('    controller_type: lqr\n', r"controller_type 'lqr' is not one of arc, rc, pid"),
    ('    robust:\n      k_d: [2.5, 8.0]\n', r'robust.k_d needs 3 values'),
    ('    model:\n      d_q:\n        nominal: 2.0\n', r'd_q: nominal value 2.0 must lie'),
    ('    robust:\n      h_max: [8.0, 0.2, 0.05]\n',
     r'robust.k_d\[1\] \+ robust.h_max\[1\] / robust.delta \(pitch\) = 12 reaches the '
     r'sampled-data limit 2 m / control_period = 10.15'),
    ('    controller_type: pid\n    pid:\n      kp: [2.5, 11.0, 7.5]\n',
     r'pid.kp\[1\] \(pitch\) = 11 reaches the sampled-data limit'),
    ('    controller_type: pid\n    pid:\n      tracking_time_constant: [0.5, 0.004, 0.03]\n',
     r'tracking_time_constant\[1\] \(pitch\) = 0.004 s must exceed control_period / 2'),
    ('    robust:\n      h_initial: [9.0, 0.025, 0.025]\n', r'h_initial .* must not exceed'),
    ('    vehicle:\n      m55: -0.05\n', r'vehicle.m55 .*below the minimum'),
    ('    stale_timeout: 0.0\n', r'stale_timeout .*below the minimum'),
])
def test_bad_parameters_are_refused_with_the_reason(tmp_path: Path, text: str,
                                                    match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        _config(tmp_path, text)


def test_a_typo_is_refused_with_the_known_names(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match=r'unknown parameter.*robust.kd.*known'):
        _config(tmp_path, '    robust:\n      kd: [2.5, 8.0, 7.5]\n')
