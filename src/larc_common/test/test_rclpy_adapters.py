"""Declaring a schema on an rclpy node: what was given, what took its default, what is missing."""

from larc_common.params import MissingParametersError, ParamSpec, required
import pytest

rclpy = pytest.importorskip('rclpy', reason='needs rclpy from the ROS 2 Jazzy wheels: run '
                            'scripts/setup.sh')
adapters = pytest.importorskip('larc_common.rclpy_adapters')
Node = pytest.importorskip('rclpy.node').Node
Parameter = pytest.importorskip('rclpy.parameter').Parameter

SCHEMA = (
    ParamSpec('gain', 1.0, 'a gain [-]', 0.0, 10.0),
    ParamSpec('count', 3, 'a count', 1, 5),
    required('dt', 'double', 'step [s]', 1e-4, 1.0),
    required('radius', 'double', 'spiral radius [m]', when=('kind', 'spiral')),
    ParamSpec('kind', 'spiral', 'route kind'),
)


@pytest.fixture
def context():
    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    rclpy.shutdown(context=context)


def _node(context, **overrides):
    return Node('schema_test', context=context,
                parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])


def test_a_value_given_equal_to_its_default_counts_as_given(context) -> None:
    node = _node(context, gain=1.0, dt=0.01, radius=9.7)
    try:
        declared = adapters.declare_parameters(node, SCHEMA)
        assert declared.values == {'gain': 1.0, 'count': 3, 'dt': 0.01, 'radius': 9.7,
                                   'kind': 'spiral'}
        assert declared.defaulted == ('count', 'kind')
        # The default is the node's parameter, typed as declared.
        assert node.get_parameter('count').value == 3
        assert not node.set_parameters([Parameter('count', value=2.5)])[0].successful
    finally:
        node.destroy_node()


def test_every_needed_parameter_left_unset_is_named(context) -> None:
    node = _node(context, gain=2.0)
    try:
        with pytest.raises(MissingParametersError) as refused:
            adapters.declare_parameters(node, SCHEMA)
        assert refused.value.missing == {'node schema_test': ['dt', 'radius']}
    finally:
        node.destroy_node()


def test_a_parameter_needed_for_another_kind_only_may_stay_unset(context) -> None:
    node = _node(context, dt=0.01, kind='waypoints')
    try:
        declared = adapters.declare_parameters(node, SCHEMA)
        assert 'radius' not in declared.values
        assert declared.defaulted == ('gain', 'count')
    finally:
        node.destroy_node()
