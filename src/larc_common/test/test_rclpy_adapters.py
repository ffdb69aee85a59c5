"""Declaring a schema on an rclpy node: what was given, what took its default, what is missing."""

from larc_common.errors import UserError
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


def _chatter(received: list, callback=None):
    """Return a node that publishes a string every 10 ms and subscribes to it."""
    string = pytest.importorskip('std_msgs.msg').String

    def make():
        node = Node('take_test')
        publisher = node.create_publisher(string, 'chatter', 10)
        node.create_subscription(string, 'chatter', callback or received.append, 10)
        node.create_timer(0.01, lambda: publisher.publish(string(data='x')))
        return node
    return make


@pytest.mark.slow
def test_a_message_rclpy_fails_to_take_ends_the_node(monkeypatch) -> None:
    # Spinning on would leave the subscription's callback group held by the failed take:
    # the node would neither receive nor run its timer again, a silent zombie.
    graph = pytest.importorskip('ros_graph_helpers')
    executors = pytest.importorskip('rclpy.executors')
    original = executors.Executor._take_subscription
    failures = [RuntimeError("Unable to convert call argument '0' to Python object")]

    def _take_subscription(self, sub):  # where rclpy raises it (ros2/rclpy#848)
        if failures:
            raise failures.pop()
        return original(self, sub)

    monkeypatch.setattr(executors.Executor, '_take_subscription', _take_subscription)
    monkeypatch.setenv(adapters.EXECUTOR_VARIABLE, 'single')  # the executor written in Python
    received: list = []
    with graph.claimed_domain(225) as domain:
        monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        with pytest.raises(RuntimeError, match='Unable to convert'):
            adapters.run_node('take_test', _chatter(received))
    assert not failures and received == []


@pytest.mark.slow
def test_a_take_that_fails_because_the_node_is_shutting_down_is_that_shutdown(
        monkeypatch) -> None:
    # What SIGINT did to a controller in the graph: rclpy's handler shut the context down,
    # and the message being taken at that instant failed to convert (ros2/rclpy#848).
    graph = pytest.importorskip('ros_graph_helpers')
    executors = pytest.importorskip('rclpy.executors')
    taken: list = []

    def _take_subscription(self, sub):
        taken.append(sub)
        rclpy.shutdown()
        raise RuntimeError("Unable to convert call argument '0' to Python object")

    monkeypatch.setattr(executors.Executor, '_take_subscription', _take_subscription)
    monkeypatch.setenv(adapters.EXECUTOR_VARIABLE, 'single')
    with graph.claimed_domain(227) as domain:
        monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        adapters.run_node('take_test', _chatter([]))  # returns: exit status 0
    assert len(taken) == 1


@pytest.mark.slow
def test_an_error_of_a_callback_ends_the_node(monkeypatch) -> None:
    graph = pytest.importorskip('ros_graph_helpers')

    def callback(msg) -> None:
        raise RuntimeError("Unable to convert call argument '0' to Python object")

    with graph.claimed_domain(226) as domain:
        monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        with pytest.raises(RuntimeError, match='Unable to convert'):
            adapters.run_node('take_test', _chatter([], callback))


@pytest.mark.parametrize(('choice', 'kind'), [(None, 'EventsExecutor'),
                                              ('single', 'SingleThreadedExecutor')])
def test_nodes_spin_in_the_events_executor_unless_told_otherwise(
        context, monkeypatch, choice: str | None, kind: str) -> None:
    if choice is None:
        monkeypatch.delenv(adapters.EXECUTOR_VARIABLE, raising=False)
    else:
        monkeypatch.setenv(adapters.EXECUTOR_VARIABLE, choice)
    node = _node(context)
    try:
        executor = adapters.make_executor(node)
        assert type(executor).__name__ == kind
        executor.shutdown()
    finally:
        node.destroy_node()


def test_an_unknown_executor_is_refused_naming_the_choices(context, monkeypatch) -> None:
    monkeypatch.setenv(adapters.EXECUTOR_VARIABLE, 'multi')
    node = _node(context)
    try:
        with pytest.raises(UserError, match="LARC_RCLPY_EXECUTOR='multi' is unknown; set it "
                                            'to events'):
            adapters.make_executor(node)
    finally:
        node.destroy_node()
