"""Parameter schema and ROS 2 parameter-file reading."""

from pathlib import Path

from larc_common.params import (
    load_parameters,
    MissingParametersError,
    ParameterError,
    ParamSpec,
    read_ros_parameter_file,
    required,
    resolve_parameters,
)
import pytest

SCHEMA = (
    ParamSpec('gain', 1.0, 'a gain [-]', 0.0, 10.0),
    ParamSpec('count', 3, 'a count', 1, 5),
    ParamSpec('enabled', True, 'a switch'),
    ParamSpec('name', 'x', 'a name'),
    ParamSpec('limits', (1.0, 2.0), 'limits [N]', 0.0, None),
)


def _file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / 'params.yaml'
    path.write_text(text, encoding='utf-8')
    return path


def test_kinds_follow_ros_parameter_types() -> None:
    assert [s.kind for s in SCHEMA] == ['double', 'integer', 'bool', 'string', 'double_array']


def test_nested_sections_flatten_and_node_section_overrides_wildcard(tmp_path: Path) -> None:
    path = _file(tmp_path, '/**:\n  ros__parameters:\n    gain: 2.0\n    count: 4\n'
                           'node:\n  ros__parameters:\n    gain: 3.0\n    a:\n      b: 1.0\n')
    assert read_ros_parameter_file(path, 'node') == {'gain': 3.0, 'count': 4, 'a.b': 1.0}


def test_exponents_without_a_dot_are_doubles_as_rcl_reads_them(tmp_path: Path) -> None:
    # YAML 1.1 (PyYAML) would read 1e-4 as a string; rcl's parser reads a double.
    path = _file(tmp_path, 'node:\n  ros__parameters:\n    a: 1e-4\n    b: 5E3\n    c: -2.5e+2\n'
                           '    d: 7\n    e: .inf\n    f: "1e-4"\n    g: -.5\n    h: +.5e3\n'
                           '    i: -inf\n    j: 2.\n')
    values = read_ros_parameter_file(path, 'node')
    assert values == {'a': 1e-4, 'b': 5e3, 'c': -250.0, 'd': 7, 'e': float('inf'), 'f': '1e-4',
                      'g': -0.5, 'h': 500.0, 'i': float('-inf'), 'j': 2.0}
    assert load_parameters(SCHEMA, _file(tmp_path, 'node:\n  ros__parameters:\n    gain: 2e0\n'),
                           'node')['gain'] == 2.0


def test_defaults_fill_in_and_lists_become_tuples(tmp_path: Path) -> None:
    path = _file(tmp_path, 'node:\n  ros__parameters:\n    limits: [0.5, 4.0]\n')
    values = load_parameters(SCHEMA, path, 'node')
    assert values == {'gain': 1.0, 'count': 3, 'enabled': True, 'name': 'x',
                      'limits': (0.5, 4.0)}


@pytest.mark.parametrize('override, message', [
    ({'gain': 1}, 'expected double, got integer.*write 1.0'),
    ({'gain': 11.0}, 'above the maximum'),
    ({'gain': float('nan')}, 'not finite'),
    ({'count': 2.0}, 'expected integer, got double'),
    ({'enabled': 1}, 'expected bool'),
    ({'limits': (1.0, 2)}, 'expected double_array, got unsupported'),
    ({'limits': (-1.0,)}, 'below the minimum'),
    ({'gian': 1.0}, 'unknown parameter.*gian.*known parameters: count'),
])
def test_bad_values_are_refused_with_a_reason(override: dict, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        resolve_parameters(SCHEMA, override, source='test.yaml')


@pytest.mark.parametrize('text, message', [
    ('other:\n  ros__parameters:\n    gain: 1.0\n', "no section for node 'node'"),
    ('node:\n  gain: 1.0\n', 'needs a ros__parameters mapping'),
    ('- 1\n- 2\n', 'mapping of node names'),
    ('node: [unclosed\n', 'not valid YAML'),
])
def test_malformed_files_are_refused(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        read_ros_parameter_file(_file(tmp_path, text), 'node')


def test_missing_file_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match='cannot read parameter file'):
        read_ros_parameter_file(tmp_path / 'absent.yaml', 'node')


def test_schema_rejects_defaults_ros_cannot_type() -> None:
    with pytest.raises(TypeError, match='empty array'):
        ParamSpec('a', (), 'empty')
    with pytest.raises(TypeError, match='tuples'):
        ParamSpec('a', [1.0], 'list')  # type: ignore[arg-type]


def test_a_parameter_without_a_default_needs_a_type_and_is_required() -> None:
    with pytest.raises(TypeError, match='needs a value_type'):
        ParamSpec('dt', None, 'step [s]')
    with pytest.raises(TypeError, match='for parameters without a default'):
        ParamSpec('dt', 0.01, 'step [s]', value_type='double')
    spec = required('dt', 'double', 'step [s]', 1e-4, 1.0)
    assert spec.required and spec.kind == 'double' and not SCHEMA[0].required
    with pytest.raises(ParameterError, match='below the minimum'):
        spec.check(0.0, source='test.yaml')


def test_missing_parameters_are_all_named_and_conditional_ones_only_when_needed() -> None:
    schema = (*SCHEMA, required('dt', 'double', 'step [s]'),
              required('radius', 'double', 'radius [m]', when=('name', 'spiral')),
              required('route', 'string', 'route file', when=('name', 'x')))
    with pytest.raises(MissingParametersError) as refused:
        resolve_parameters(schema, {}, source='a.yaml')
    assert refused.value.missing == {'a.yaml': ['dt', 'route']}
    assert str(refused.value).startswith(
        'a.yaml lacks 2 parameters without a default: dt, route; ')
    values = resolve_parameters(schema, {'dt': 0.01, 'name': 'spiral', 'radius': 2.0},
                                source='a.yaml')
    assert values['radius'] == 2.0 and 'route' not in values
