"""The rclpy glue: declaring a schema on a node, its executor, how run_node stops a node."""

import os
import signal
import subprocess
import sys
import time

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


_FROZEN_READER = """
import rclpy
from rclpy.node import Node
from std_msgs.msg import String
rclpy.init()
node = Node('ack_reader')
node.create_subscription(String, 'ack_test', lambda msg: None, 10)
print('ready', flush=True)
rclpy.spin(node)
"""


@pytest.mark.slow
def test_a_node_waits_for_its_readers_to_acknowledge_and_names_the_topics_they_did_not(
        monkeypatch) -> None:
    # A reader that cannot acknowledge (a stopped process: as a recorder that fell behind)
    # holds the wait to its limit, and its topic is named; once it runs, the wait ends.
    graph = pytest.importorskip('ros_graph_helpers')
    string = pytest.importorskip('std_msgs.msg').String
    with graph.claimed_domain(228) as domain:
        monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        reader = subprocess.Popen([sys.executable, '-c', _FROZEN_READER],
                                  stdout=subprocess.PIPE, text=True)
        context = rclpy.Context()
        rclpy.init(context=context)
        node = Node('ack_writer', context=context)
        try:
            assert reader.stdout is not None and reader.stdout.readline() == 'ready\n'
            publisher = node.create_publisher(string, 'ack_test', 10)
            deadline = time.monotonic() + 20.0
            while publisher.get_subscription_count() < 1:
                assert time.monotonic() < deadline, 'the reader never matched'
                time.sleep(0.05)
            assert adapters.await_acknowledgements(node, 5.0) == []  # nothing sent yet
            os.kill(reader.pid, signal.SIGSTOP)
            for k in range(5):
                publisher.publish(string(data=str(k)))
            began = time.monotonic()
            assert adapters.await_acknowledgements(node, 0.5) == ['/ack_test']
            assert time.monotonic() - began >= 0.45
            os.kill(reader.pid, signal.SIGCONT)
            assert adapters.await_acknowledgements(node, 10.0) == []
        finally:
            reader.kill()  # SIGKILL works on a stopped process too
            reader.wait(timeout=10)
            if reader.stdout is not None:
                reader.stdout.close()
            node.destroy_node()
            rclpy.shutdown(context=context)


@pytest.mark.slow
def test_a_stop_signal_is_taken_between_callbacks_with_the_context_still_up(
        monkeypatch) -> None:
    # rclpy's own handler would shut the context down at the signal: no acknowledgement
    # could then be awaited, and a message being taken would fail (ros2/rclpy#848).
    graph = pytest.importorskip('ros_graph_helpers')
    seen: list = []

    def await_acknowledgements(node, limit_s):
        seen.append(('acks', rclpy.ok(context=node.context), limit_s))
        return []

    def make():
        node = Node('stop_test')

        def tick() -> None:
            os.kill(os.getpid(), signal.SIGINT)
            seen.append('callback went on after the signal')
        node.create_timer(0.01, tick)
        return node

    monkeypatch.setattr(adapters, 'await_acknowledgements', await_acknowledgements)
    before = signal.getsignal(signal.SIGINT)
    with graph.claimed_domain(228) as domain:
        monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        adapters.run_node('stop_test', make)  # returns: exit status 0
    assert seen == ['callback went on after the signal', ('acks', True, adapters.ACK_WAIT_S)]
    assert signal.getsignal(signal.SIGINT) is before
    assert not rclpy.ok()


@pytest.mark.slow
def test_a_node_that_ends_itself_waits_for_its_readers_only_if_it_asks(monkeypatch) -> None:
    # The trajectory publisher ends the trial by exiting. In lockstep nothing flies on
    # meanwhile, and a lagging recorder needs its last references: it asks to wait. On the
    # wall clock the plant flies on while it waits, so it exits at once.
    graph = pytest.importorskip('ros_graph_helpers')
    waited: list = []
    monkeypatch.setattr(adapters, 'await_acknowledgements',
                        lambda node, limit_s: waited.append(limit_s) or [])

    with graph.claimed_domain(228) as domain:
        monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        adapters.run_node('until_test', lambda: Node('until_test'), until=lambda node: True,
                          await_readers=lambda node: False)
        assert waited == []
        adapters.run_node('until_test', lambda: Node('until_test'), until=lambda node: True,
                          await_readers=lambda node: True)
    assert waited == [adapters.ACK_WAIT_S]
