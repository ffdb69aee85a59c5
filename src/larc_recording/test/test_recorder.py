"""
The trial recorder: its ROS-free core, and ``larc_recorder`` as a process on a real graph.

The node tests start the installed console script in a DDS domain of their own, publish
from this process with rclpy, stop the recorder with a signal and read the bag back with
rosbags and with the ``mcap`` library. They skip, with the reason, where rclpy is absent.
"""

from __future__ import annotations

from collections.abc import Iterator
import contextlib
import functools
import importlib.util
import os
from pathlib import Path
import random
import signal
import subprocess
import sys
import threading
import time
from typing import Any

from larc_common import topics
from larc_common.files import OutputExistsError
from larc_common.params import ParameterError, resolve_parameters
from larc_common.state import VehicleState, WrenchCommand
from larc_recording.bag import jazzy_typestore
from larc_recording.recording import (
    ConnectionWatch,
    Drain,
    message_class_path,
    plan_recording,
    RecorderConfig,
    Recording,
    SCHEMA,
)
import pytest
from rosbags.rosbag2 import Reader

REASON = 'the recorder node needs rclpy from the ROS 2 Jazzy wheels (scripts/setup.sh)'
RECORDER = Path(sys.executable).with_name('larc_recorder')
TIMEOUT_S = 45.0  # generous: discovery on a loaded 2-core machine can take 10 s and more
PUBLISH_PERIOD_S = 0.01  # the recorder's readers keep 10 messages: it may stall 100 ms


def _without_tf(msgtype: str) -> bool:
    return not msgtype.startswith('tf2_msgs/')


# The ROS-free core.

def test_plan_skips_the_tf_topics_visibly_when_tf2_msgs_is_missing() -> None:
    plan = plan_recording(topics.TRIAL_TOPICS, _without_tf)
    assert [s.spec for s in plan.skipped] == [topics.TF, topics.TF_STATIC]
    assert plan.recorded == tuple(s for s in topics.TRIAL_TOPICS
                                  if s not in (topics.TF, topics.TF_STATIC))
    report = plan.skipped_report('vehicle1')
    assert report is not None
    assert report.count('\n') == 0  # one line, logged once
    assert report.startswith('not recording /tf, /tf_static: tf2_msgs/msg/TFMessage cannot '
                             'be imported')
    assert 'ros-jazzy-tf2-msgs' in report


def test_plan_records_everything_importable_and_names_other_missing_packages() -> None:
    everything = plan_recording(topics.TRIAL_TOPICS, lambda msgtype: True)
    assert everything.recorded == topics.TRIAL_TOPICS
    assert everything.skipped_report() is None
    plan = plan_recording(topics.TRIAL_TOPICS,
                          lambda msgtype: not msgtype.startswith('trajectory_msgs/'))
    assert plan.skipped_report() == ('not recording /auv/reference: trajectory_msgs/msg/'
                                     'MultiDOFJointTrajectory cannot be imported')


def test_message_class_path_maps_type_names_to_modules() -> None:
    assert message_class_path('nav_msgs/msg/Odometry') == ('nav_msgs.msg', 'Odometry')
    for bad in ('nav_msgs/Odometry', 'nav_msgs/srv/Odometry', '/msg/Odometry'):
        with pytest.raises(ValueError, match='<package>/msg/<Name>'):
            message_class_path(bad)


def test_config_requires_an_output_and_a_known_storage() -> None:
    def config(**values: Any) -> RecorderConfig:
        return RecorderConfig.from_values(resolve_parameters(SCHEMA, values, source='test'))

    assert config(output='bags/a') == RecorderConfig(Path('bags/a'), 'mcap', '',
                                                     ('auv/odometry',), ())
    assert config(output='b', storage='sqlite3', namespace='v1').storage == 'sqlite3'
    with pytest.raises(ParameterError, match='output is required'):
        config()
    with pytest.raises(ParameterError, match='output is required'):
        config(output='  ')
    with pytest.raises(ParameterError, match="storage 'rosbag' is not one of mcap, sqlite3"):
        config(output='b', storage='rosbag')


def test_config_takes_custom_data_as_key_value_strings() -> None:
    def config(**values: Any) -> RecorderConfig:
        return RecorderConfig.from_values(resolve_parameters(SCHEMA, values, source='test'))

    assert config(output='b').custom_data == {}
    assert config(output='b', custom_data=('a.b=2', 'c=x=y', 'd=')).custom_data == {
        'a.b': '2', 'c': 'x=y', 'd': ''}
    for bad in ('no_equals', '=2'):
        with pytest.raises(ParameterError, match=f'custom_data entry {bad!r} is not key=value'):
            config(output='b', custom_data=(bad,))


def test_config_refuses_a_bad_namespace_and_unknown_or_overlapping_gate_topics() -> None:
    def config(**values: Any) -> RecorderConfig:
        return RecorderConfig.from_values(resolve_parameters(SCHEMA, values, source='test'))

    for good in ('', '/', 'trial_1', '/fleet/auv_2/', '_a/b9'):
        assert config(output='b', namespace=good).namespace == good
    # rclpy would raise InvalidTopicNameException at the first subscription: a traceback.
    for bad in ('trial-1', '9a', 'a//b', 'a__b', 'a b', 'ä'):
        with pytest.raises(ParameterError, match=f'namespace {bad!r} is not a ROS 2'):
            config(output='b', namespace=bad)
    with pytest.raises(ParameterError, match='connect_first names auv/odometri, not a trial'):
        config(output='b', connect_first=('auv/wrench_command', 'auv/odometri'))
    with pytest.raises(ParameterError, match='subscribe_last names odometry, not a trial'):
        config(output='b', subscribe_last=('odometry',))
    # The node would look up a subscription it has not made yet (a KeyError).
    with pytest.raises(ParameterError, match='auv/odometry is in both subscribe_last and '
                                             'connect_first'):
        config(output='b', connect_first=('auv/odometry', 'auv/reference'))


def test_the_drain_ends_when_idle_or_at_its_limit_and_says_which(tmp_path: Path) -> None:
    drain = Drain(total=100, now=10.0, idle_s=0.3, limit_s=30.0)
    assert not drain.done(100, 10.2)
    assert not drain.done(150, 10.4)  # messages came: idle again from here
    assert not drain.done(150, 10.6)
    assert drain.done(150, 10.71) and not drain.cut  # idle for 0.3 s: all taken
    busy = Drain(total=0, now=0.0, idle_s=0.3, limit_s=1.0)
    # A backlog that outlasts the limit: ten messages every 0.1 s.
    ended = next(k for k in range(1, 100) if busy.done(10 * k, k / 10))
    assert busy.cut and ended == 10
    # The cut is in the recorder's summary, not only in its log.
    recording = Recording(tmp_path / 'bag', (topics.ODOMETRY,))
    recording.write(topics.ODOMETRY, _cdr_odometry(0.0), 0)
    recording.drain_cut_after = 30.0
    assert recording.close().endswith('; the drain stopped after 30 s with messages still '
                                      'arriving: the bag may end before the trial did')


def test_the_supervisor_waits_out_the_recorders_drain_before_escalating() -> None:
    pytest.importorskip('rclpy', reason='the recorder node needs rclpy')
    from larc_bringup import graph
    from larc_recording.recorder_node import DRAIN_LIMIT_S

    assert graph._RECORDER_STOP_WAITS_S[0] > DRAIN_LIMIT_S + 10.0


def test_config_takes_zstd_compression_for_mcap_only() -> None:
    def config(**values: Any) -> RecorderConfig:
        return RecorderConfig.from_values(resolve_parameters(SCHEMA, values, source='test'))

    assert config(output='b').compression == 'none'
    assert config(output='b', compression='zstd').compression == 'zstd'
    with pytest.raises(ParameterError, match="compression 'lz4' is not one of none, zstd"):
        config(output='b', compression='lz4')
    with pytest.raises(ParameterError, match='needs storage mcap'):
        config(output='b', storage='sqlite3', compression='zstd')


def test_recording_with_zstd_writes_compressed_chunks(tmp_path: Path) -> None:
    from mcap.reader import make_reader

    recording = Recording(tmp_path / 'bag', (topics.ODOMETRY,), compression='zstd')
    for i in range(10000):
        recording.write(topics.ODOMETRY, _cdr_odometry(0.01 * i), i)
    recording.close()
    with (tmp_path / 'bag' / 'bag.mcap').open('rb') as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    assert {index.compression for index in summary.chunk_indexes} == {'zstd'}
    with Reader(tmp_path / 'bag') as reader:
        assert [t for _, t, _ in reader.messages()] == list(range(10000))


def test_connection_watch_reports_once_when_every_topic_has_a_publisher() -> None:
    watch = ConnectionWatch(('/a', '/b'))
    assert watch.update({'/a': 1, '/b': 0}) is None
    assert watch.update({'/a': 1}) is None
    assert watch.update({'/a': 1, '/b': 2}) == 'all 2 topics connected'
    assert watch.connected
    assert watch.update({'/a': 1, '/b': 2}) is None


@functools.cache
def _typestore() -> Any:
    return jazzy_typestore()  # built once: building one takes tens of milliseconds


def _cdr_odometry(t: float) -> bytes:
    from larc_common import conversions as cv

    typestore = _typestore()
    msg = cv.odometry_msg(cv.message_types_from_typestore(typestore), VehicleState(
        t=t, eta=(1.0, 2.0, 3.0, 0.0, 0.5), nu=(1.0, 0.0, 0.0, 0.0, 0.0)))
    return bytes(typestore.serialize_cdr(msg, topics.ODOMETRY.msgtype))


def test_recording_counts_per_topic_and_moves_a_complete_bag_into_place(
        tmp_path: Path) -> None:
    recording = Recording(tmp_path / 'bag', (topics.ODOMETRY, topics.WRENCH_COMMAND),
                          namespace='v1')
    for i in range(3):
        recording.write(topics.ODOMETRY, _cdr_odometry(0.1 * i), 100 + i)
    assert not (tmp_path / 'bag').exists()
    bag = tmp_path / 'bag'
    recording.lost['/v1/auv/wrench_command'] = 8  # what the node's message-lost event counts
    assert recording.close() == (f'3 messages in {bag}: /v1/auv/odometry 3; '
                                 'none on /v1/auv/wrench_command; '
                                 'DDS lost 8 on /v1/auv/wrench_command')
    assert [p.name for p in tmp_path.iterdir()] == ['bag']
    with Reader(tmp_path / 'bag') as reader:
        assert [(c.topic, m) for c, m, _ in reader.messages()] == [
            ('/v1/auv/odometry', 100 + i) for i in range(3)]


def test_recording_refuses_an_existing_output_and_an_abort_leaves_nothing(
        tmp_path: Path) -> None:
    (tmp_path / 'old').mkdir()
    with pytest.raises(OutputExistsError, match='choose another output directory'):
        Recording(tmp_path / 'old', (topics.ODOMETRY,))
    recording = Recording(tmp_path / 'new', (topics.ODOMETRY,))
    recording.write(topics.ODOMETRY, _cdr_odometry(0.0), 1)
    recording.abort()
    assert [p.name for p in tmp_path.iterdir()] == ['old']


# The node, as a process.

@pytest.fixture
def ros() -> Iterator[tuple[Any, int]]:
    """Yield a node of this process in a random domain of its own, and the domain id."""
    rclpy = pytest.importorskip('rclpy', reason=REASON)
    from rclpy.context import Context

    if not RECORDER.is_file():
        pytest.fail(f'{RECORDER} is missing: pip install -e src/larc_recording')
    domain = random.randint(100, 200)
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node('recorder_test', context=context)
    try:
        yield node, domain
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


class _Recorder:
    """``larc_recorder`` as a process, its log (stderr) read line by line by a thread."""

    def __init__(self, domain: int, *params: str) -> None:
        args = [str(RECORDER), '--ros-args', *(a for p in params for a in ('-p', p))]
        self.process = subprocess.Popen(
            args, env={**os.environ, 'ROS_DOMAIN_ID': str(domain)}, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True)
        self.log: list[str] = []
        self._reader = threading.Thread(target=self._read_log, daemon=True)
        self._reader.start()

    def _read_log(self) -> None:
        assert self.process.stderr is not None
        for line in self.process.stderr:
            self.log.append(line)

    def wait_for(self, text: str) -> None:
        """Wait until a line of the log contains ``text``."""
        deadline = time.monotonic() + TIMEOUT_S
        while not any(text in line for line in self.log):
            assert self.process.poll() is None, f'the recorder exited: {self.log}'
            assert time.monotonic() < deadline, f'no {text!r} in the log: {self.log}'
            time.sleep(0.05)

    def wait(self) -> tuple[int, str, str]:
        """Wait for the exit; return the exit status, stdout and stderr."""
        status = self.process.wait(timeout=TIMEOUT_S)
        self._reader.join(timeout=TIMEOUT_S)
        assert self.process.stdout is not None
        return status, self.process.stdout.read(), ''.join(self.log)

    def stop(self, signum: int) -> tuple[str, str]:
        """Send ``signum``, expect exit status 0 and return stdout and stderr."""
        self.process.send_signal(signum)
        status, stdout, stderr = self.wait()
        assert status == 0, stderr
        return stdout, stderr


@contextlib.contextmanager
def _recorder(domain: int, *params: str) -> Iterator[_Recorder]:
    recorder = _Recorder(domain, *params)
    try:
        yield recorder
    finally:
        if recorder.process.poll() is None:
            recorder.process.kill()
        recorder.process.wait(timeout=TIMEOUT_S)
        for stream in (recorder.process.stdout, recorder.process.stderr):
            if stream is not None:
                stream.close()


def _recordable() -> list[topics.TopicSpec]:
    """Return the trial topics, without TF where tf2_msgs is missing (the Jazzy wheels)."""
    tf = importlib.util.find_spec('tf2_msgs') is not None
    return [s for s in topics.TRIAL_TOPICS if tf or s not in (topics.TF, topics.TF_STATIC)]


def _publish_everything(node: Any, recorder: _Recorder) -> dict[str, Any]:
    """
    Return publishers of every recordable topic, once the recorder has matched them all.

    Waiting for the recorder's own "all connected" (its readers matched our writers), not
    only for our writers' match, keeps the first messages from waiting for a DDS heartbeat.
    """
    from larc_common.rclpy_adapters import qos_profile

    publishers = {}
    for spec in _recordable():
        module, name = message_class_path(spec.msgtype)
        publishers[spec.name] = node.create_publisher(
            getattr(importlib.import_module(module), name), spec.name, qos_profile(spec.qos))
    recorder.wait_for(f'all {len(publishers)} topics connected')
    deadline = time.monotonic() + TIMEOUT_S
    while not all(p.get_subscription_count() for p in publishers.values()):
        assert time.monotonic() < deadline, 'the recorder never subscribed'
        time.sleep(0.05)
    return publishers


def _odometry_and_commands(n: int) -> Iterator[tuple[int, Any]]:
    """Yield (publisher index, message): odometry and wrench commands, interleaved."""
    from larc_common import conversions as cv

    types = cv.message_types_from_rclpy()
    for i in range(n):
        t = 0.01 * i
        yield 0, cv.odometry_msg(types, VehicleState(
            t=t, eta=(0.1 * i, 0.0, 5.0, 0.0, 0.0), nu=(1.0, 0.0, 0.0, 0.0, 0.0)))
        yield 1, cv.command_msg(types, t, WrenchCommand(float(i), 0.0, 0.0))


@pytest.mark.slow
def test_recorder_writes_every_message_into_a_jazzy_mcap_bag(
        ros: tuple[Any, int], tmp_path: Path) -> None:
    from mcap.reader import make_reader

    node, domain = ros
    bag = tmp_path / 'bag'
    with _recorder(domain, f'output:={bag}') as recorder:
        publishers = _publish_everything(node, recorder)
        pair = (publishers[topics.ODOMETRY.name], publishers[topics.WRENCH_COMMAND.name])
        start_ns = time.time_ns()
        for index, msg in _odometry_and_commands(50):
            pair[index].publish(msg)
            time.sleep(PUBLISH_PERIOD_S / 2)
        for publisher in pair:
            assert publisher.wait_for_all_acked()
        # Acknowledged is in the reader's history, not yet written: the recorder takes what
        # is in flight before it closes the bag (its drain).
        stdout, stderr = recorder.stop(signal.SIGINT)
        end_ns = time.time_ns()
    recordable = _recordable()
    silent = ', '.join(topics.absolute_name(s) for s in recordable
                       if s not in (topics.ODOMETRY, topics.WRENCH_COMMAND))
    assert stdout.strip().splitlines() == [
        f'larc_recorder: 100 messages in {bag}: /auv/odometry 50, /auv/wrench_command 50; '
        f'none on {silent}']
    assert f'recording {len(recordable)} topics into {bag} (mcap)' in stderr
    if topics.TF not in recordable:
        assert stderr.count('not recording /tf, /tf_static: tf2_msgs/msg/TFMessage cannot be '
                            'imported') == 1
    assert stderr.count(f'all {len(recordable)} topics connected') == 1
    assert [p.name for p in tmp_path.iterdir()] == ['bag']  # no staging directory left
    assert 'ros_distro: jazzy' in (bag / 'metadata.yaml').read_text(encoding='utf-8')

    typestore = jazzy_typestore()
    with Reader(bag) as reader:
        assert reader.ros_distro == 'jazzy'
        assert {c.topic: c.msgtype for c in reader.connections} == {
            topics.absolute_name(s): s.msgtype for s in recordable}
        received = [(c.topic, t, typestore.deserialize_cdr(raw, c.msgtype))
                    for c, t, raw in reader.messages()]
    odometry = [m for topic, _, m in received if topic == '/auv/odometry']
    commands = [m for topic, _, m in received if topic == '/auv/wrench_command']
    assert [m.pose.pose.position.x for m in odometry] == pytest.approx(
        [0.1 * i for i in range(50)])
    assert [m.wrench.force.x for m in commands] == [float(i) for i in range(50)]
    # Stamped with the receive time on the node's clock (the system clock: no sim time).
    stamps = [t for _, t, _ in received]
    assert stamps == sorted(stamps)
    assert start_ns <= stamps[0] and stamps[-1] <= end_ns

    with (bag / 'bag.mcap').open('rb') as stream:
        mcap = make_reader(stream)
        records = list(mcap.iter_messages())
        assert mcap.get_header().profile == 'ros2'
    assert len(records) == 100
    assert {(channel.topic, schema.name, channel.message_encoding)
            for schema, channel, _ in records} == {
        ('/auv/odometry', 'nav_msgs/msg/Odometry', 'cdr'),
        ('/auv/wrench_command', 'geometry_msgs/msg/WrenchStamped', 'cdr')}
    assert [message.log_time for _, _, message in records] == stamps


@pytest.mark.slow
def test_sigterm_closes_the_bag_with_sim_time_stamps(ros: tuple[Any, int],
                                                     tmp_path: Path) -> None:
    from larc_common import conversions as cv

    node, domain = ros
    types = cv.message_types_from_rclpy()
    bag = tmp_path / 'bag'
    with _recorder(domain, f'output:={bag}', 'use_sim_time:=true',
                   'storage:=sqlite3') as recorder:
        publishers = _publish_everything(node, recorder)
        clock, odometry = publishers[topics.CLOCK.name], publishers[topics.ODOMETRY.name]
        # The time source takes /clock best effort: several, as a simulator publishes it.
        for _ in range(5):
            clock.publish(cv.clock_msg(types, 42.5))
            time.sleep(0.05)
        time.sleep(0.2)  # for the time source to take the last one before the odometry
        for i in range(10):
            odometry.publish(cv.odometry_msg(types, VehicleState(
                t=42.5, eta=(float(i), 0.0, 5.0, 0.0, 0.0), nu=(0.0,) * 5)))
            time.sleep(PUBLISH_PERIOD_S)
        assert odometry.wait_for_all_acked()
        stdout, _ = recorder.stop(signal.SIGTERM)
    assert stdout.startswith(f'larc_recorder: 15 messages in {bag}: /clock 5, '
                             '/auv/odometry 10; none on')
    assert [p.name for p in tmp_path.iterdir()] == ['bag']
    assert (bag / 'bag.db3').is_file()
    with Reader(bag) as reader:
        assert reader.ros_distro == 'jazzy'
        stamps = [t for c, t, _ in reader.messages() if c.topic == '/auv/odometry']
    assert stamps == [42_500_000_000] * 10  # sim time, which stands at the last /clock


@pytest.mark.slow
def test_a_publisher_that_goes_on_does_not_hold_the_stop_open(ros: tuple[Any, int],
                                                              tmp_path: Path) -> None:
    from larc_common import conversions as cv
    from larc_recording.recorder_node import DRAIN_LIMIT_S

    node, domain = ros
    types = cv.message_types_from_rclpy()
    msg = cv.odometry_msg(types, VehicleState(t=1.0, eta=(0.0,) * 5, nu=(0.0,) * 5))
    bag = tmp_path / 'bag'
    with _recorder(domain, f'output:={bag}') as recorder:
        odometry = _publish_everything(node, recorder)[topics.ODOMETRY.name]
        sent = 0
        for _ in range(100):  # a vehicle's driver at 200 Hz
            odometry.publish(msg)
            sent += 1
            time.sleep(0.005)
        recorder.process.send_signal(signal.SIGINT)
        before_stop = sent
        deadline = time.monotonic() + DRAIN_LIMIT_S / 2
        while recorder.process.poll() is None:  # the driver does not stop with the trial
            assert time.monotonic() < deadline, 'the drain waited for the publisher to stop'
            odometry.publish(msg)
            sent += 1
            time.sleep(0.005)
        status, stdout, _ = recorder.wait()
    assert status == 0
    assert sent > before_stop + 20  # it went on while the recorder drained and closed
    with Reader(bag) as reader:
        recorded = sum(1 for c, _, _ in reader.messages() if c.topic == '/auv/odometry')
    # What DDS had received when the signal's handler ran, give or take the messages on the
    # way (100 ms of them either side), not what came in during the drain.
    assert before_stop - 20 <= recorded <= before_stop + 20
    assert f'{recorded} messages in {bag}' in stdout


@pytest.mark.parametrize(('output', 'message'), [
    ('bag', 'exists; choose another output directory'), ("''", 'output is required'),
    (None, 'output is required')], ids=['existing output', 'empty output', 'no output'])
def test_a_refused_output_exits_1_with_one_line_and_touches_nothing(
        ros: tuple[Any, int], tmp_path: Path, output: str | None, message: str) -> None:
    _, domain = ros
    existing = output == 'bag'
    bag = tmp_path / 'bag'
    if existing:
        bag.mkdir()
        (bag / 'metadata.yaml').write_text('keep me\n', encoding='utf-8')
    params = [] if output is None else [f'output:={bag if existing else output}']
    with _recorder(domain, *params) as recorder:
        status, stdout, stderr = recorder.wait()
    assert status == 1
    assert len(stderr.strip().splitlines()) == 1, stderr
    assert stderr.startswith('larc_recorder: ') and message in stderr
    assert 'Traceback' not in stderr and not stdout
    if existing:
        assert [p.name for p in tmp_path.rglob('*')] == ['bag', 'metadata.yaml']
        assert (bag / 'metadata.yaml').read_text(encoding='utf-8') == 'keep me\n'
    else:
        assert not list(tmp_path.iterdir())


def test_the_progress_stamp_is_read_from_the_raw_odometry() -> None:
    pytest.importorskip('rclpy', reason='the recorder node needs rclpy')
    from larc_recording.recorder_node import header_stamp_ns

    assert header_stamp_ns(_cdr_odometry(12.345)) == 12_345_000_000
    assert header_stamp_ns(memoryview(_cdr_odometry(0.0))) == 0


def test_recorder_on_an_rmw_without_message_lost_events_records_and_says_so(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # rmw_fastrtps reports lost messages; an RMW that cannot must not stop the recording.
    rclpy = pytest.importorskip('rclpy', reason=REASON)
    from larc_recording.recorder_node import RecorderNode
    from rclpy.event_handler import UnsupportedEventTypeError
    from rclpy.node import Node

    create_subscription = Node.create_subscription
    refused = []

    def without_message_lost(self, *args, event_callbacks=None, **kwargs):
        if event_callbacks is not None and event_callbacks.message_lost is not None:
            refused.append(args[1])
            raise UnsupportedEventTypeError('message lost events are not supported')
        return create_subscription(self, *args, **kwargs)

    monkeypatch.setattr(Node, 'create_subscription', without_message_lost)
    bag = tmp_path / 'bag'
    rclpy.init(args=['--ros-args', '-p', f'output:={bag}'])
    node = None
    try:
        node = RecorderNode()
        assert node._lost_unreported
        assert refused and sorted(node._recorded) == sorted(refused)  # each one subscribed
        node.recording.abort()
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
