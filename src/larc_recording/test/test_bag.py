"""Bag recording: Jazzy's layout, read back by rosbags and by the independent mcap reader."""

import io
from pathlib import Path
import subprocess
import sys
from typing import Any

from larc_common import conversions as cv
from larc_common import topics
from larc_common.files import OutputExistsError, OutputPathError
from larc_common.state import VehicleState
from larc_recording.bag import (
    BagRecorder,
    CHUNK_SIZE,
    jazzy_typestore,
    offered_qos_profile,
)
from larc_recording.mcap_writer import PackedMcapWriter
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
import yaml

TOPICS = [topics.CLOCK, topics.ODOMETRY, topics.PATH]
START_NS = 1_500_000_000
STEP_NS = 10_000_000
SUFFIX = {'mcap': 'mcap', 'sqlite3': 'db3'}


def _record(path: Path, storage: str = 'mcap', n: int = 50, compression: str = 'none') -> None:
    """Record ``n`` clock and odometry messages, 10 ms apart from 1.5 s; nothing on the path."""
    with BagRecorder(path, TOPICS, storage=storage, compression=compression) as bag:
        for k in range(n):
            stamp = START_NS + k * STEP_NS
            t = stamp * 1e-9
            state = VehicleState(t=t, eta=(t, 0.0, 1.0, 0.0, 0.1), nu=(1.0, 0.0, 0.0, 0.0, 0.0))
            bag.write(topics.CLOCK, cv.clock_msg(bag.types, t), stamp)
            bag.write(topics.ODOMETRY, cv.odometry_msg(bag.types, state), stamp)
        assert bag.message_count == 2 * n


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_bag_reads_back_with_types_topics_and_qos(tmp_path: Path, storage: str) -> None:
    path = tmp_path / 'trial'
    _record(path, storage)
    typestore = jazzy_typestore()
    with Reader(path) as reader:
        names = {c.topic: c.msgtype for c in reader.connections}
        assert names == {'/clock': 'rosgraph_msgs/msg/Clock',
                         '/auv/odometry': 'nav_msgs/msg/Odometry',
                         '/auv/path': 'nav_msgs/msg/Path'}
        assert reader.message_count == 100
        assert reader.ros_distro == 'jazzy'
        assert reader.start_time == START_NS
        assert reader.duration == 49 * STEP_NS + 1  # rosbags counts the end inclusively
        clocks = [(t, typestore.deserialize_cdr(raw, c.msgtype).clock)
                  for c, t, raw in reader.messages() if c.topic == '/clock']
    assert [t for t, _ in clocks] == [START_NS + k * STEP_NS for k in range(50)]
    assert [cv.nanoseconds(clock) for _, clock in clocks] == [t for t, _ in clocks]
    metadata = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert metadata['relative_file_paths'] == [f'trial.{SUFFIX[storage]}']
    assert (path / metadata['relative_file_paths'][0]).is_file()
    qos = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
           for t in metadata['topics_with_message_count']}
    assert qos['/auv/path'][0]['durability'] == 'transient_local'
    assert qos['/auv/odometry'][0]['reliability'] == 'reliable'


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_any_reader_deserializes_the_bag_with_the_jazzy_typestore(tmp_path: Path,
                                                                  storage: str) -> None:
    path = tmp_path / 'trial'
    _record(path, storage, n=5)
    with AnyReader([path], default_typestore=jazzy_typestore()) as reader:
        odometry = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                    if c.topic == '/auv/odometry']
    assert [m.pose.pose.position.x for m in odometry] == pytest.approx(
        [(START_NS + k * STEP_NS) * 1e-9 for k in range(5)])
    assert {m.header.frame_id for m in odometry} == {topics.FRAME_ODOM_NED}


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_metadata_is_laid_out_as_jazzy_ros2_bag_record_writes_it(tmp_path: Path,
                                                                 storage: str) -> None:
    path = tmp_path / 'trial'
    _record(path, storage)
    metadata = yaml.safe_load((path / 'metadata.yaml').read_text())
    info = metadata['rosbag2_bagfile_information']
    assert list(metadata) == ['rosbag2_bagfile_information']
    # The keys in the order rosbag2's YAML encoder writes them.
    assert list(info) == ['version', 'storage_identifier', 'duration', 'starting_time',
                          'message_count', 'topics_with_message_count', 'compression_format',
                          'compression_mode', 'relative_file_paths', 'files', 'custom_data',
                          'ros_distro']
    assert info['version'] == 9
    assert info['storage_identifier'] == storage
    assert info['duration'] == {'nanoseconds': 49 * STEP_NS}
    assert info['starting_time'] == {'nanoseconds_since_epoch': START_NS}
    assert info['message_count'] == 100
    typestore = jazzy_typestore()
    assert info['topics_with_message_count'] == [
        {'topic_metadata': {'name': topics.absolute_name(spec), 'type': spec.msgtype,
                            'serialization_format': 'cdr',
                            'offered_qos_profiles': [offered_qos_profile(spec.qos)],
                            'type_description_hash': typestore.hash_rihs01(spec.msgtype)},
         'message_count': count}
        for spec, count in zip(TOPICS, (50, 50, 0), strict=True)]
    assert list(info['topics_with_message_count'][0]['topic_metadata']
                ['offered_qos_profiles'][0]) == [
        'history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan', 'liveliness',
        'liveliness_lease_duration', 'avoid_ros_namespace_conventions']
    assert (info['compression_format'], info['compression_mode']) == ('', '')
    name = f'trial.{SUFFIX[storage]}'
    assert info['relative_file_paths'] == [name]
    assert info['files'] == [{'path': name,
                              'starting_time': {'nanoseconds_since_epoch': START_NS},
                              'duration': {'nanoseconds': 49 * STEP_NS},
                              'message_count': 100}]
    assert info['custom_data'] is None
    assert info['ros_distro'] == 'jazzy'


def test_offered_qos_profile_is_the_contract_in_rmw_terms() -> None:
    infinite = {'sec': 9223372036, 'nsec': 854775807}
    assert offered_qos_profile(topics.PATH.qos) == {
        'history': 'keep_last', 'depth': 1, 'reliability': 'reliable',
        'durability': 'transient_local', 'deadline': infinite, 'lifespan': infinite,
        'liveliness': 'automatic', 'liveliness_lease_duration': infinite,
        'avoid_ros_namespace_conventions': False}
    best_effort = topics.QosSpec(depth=5, reliable=False)
    assert offered_qos_profile(best_effort)['reliability'] == 'best_effort'
    assert offered_qos_profile(best_effort)['durability'] == 'volatile'
    # Control-rate publishers keep a deeper history than readers, and offer it.
    assert topics.ODOMETRY.qos.depth == 10
    assert offered_qos_profile(topics.ODOMETRY.qos)['depth'] == 1000
    assert topics.ODOMETRY.qos.offered == topics.QosSpec(depth=1000, publisher_depth=1000)
    assert topics.QosSpec(depth=50, publisher_depth=20).offered.depth == 50


def test_mcap_file_is_laid_out_as_rosbag2s_mcap_plugin_writes_it(tmp_path: Path) -> None:
    from mcap.reader import make_reader

    path = tmp_path / 'trial'
    _record(path)
    typestore = jazzy_typestore()
    assert [p.name for p in sorted(path.iterdir())] == ['metadata.yaml', 'trial.mcap']
    with (path / 'trial.mcap').open('rb') as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert summary is not None
        schemas = {s.id: s for s in summary.schemas.values()}
        for schema in schemas.values():
            assert schema.encoding == 'ros2msg'
            assert schema.data.decode() == typestore.generate_msgdef(schema.name,
                                                                     ros_version=2)[0]
        by_topic = {c.topic: c for c in summary.channels.values()}
        assert list(by_topic) == ['/clock', '/auv/odometry', '/auv/path']
        for spec in TOPICS:
            channel = by_topic[topics.absolute_name(spec)]
            assert channel.message_encoding == 'cdr'
            assert schemas[channel.schema_id].name == spec.msgtype
            assert set(channel.metadata) == {'offered_qos_profiles', 'topic_type_hash'}
            assert yaml.safe_load(channel.metadata['offered_qos_profiles']) == [
                offered_qos_profile(spec.qos)]
            assert channel.metadata['topic_type_hash'] == typestore.hash_rihs01(spec.msgtype)
        assert summary.statistics is not None
        assert summary.statistics.message_count == 100
        assert summary.statistics.channel_message_counts == {
            by_topic['/clock'].id: 50, by_topic['/auv/odometry'].id: 50}
        assert [(m.name, m.metadata) for m in reader.iter_metadata()] == [
            ('rosbag2', {'ROS_DISTRO': 'jazzy'})]
        records = list(reader.iter_messages(log_time_order=True))
    assert len(records) == 100
    assert all(m.log_time == m.publish_time for _, _, m in records)
    odometry = [typestore.deserialize_cdr(m.data, schema.name) for schema, c, m in records
                if c.topic == '/auv/odometry']
    assert [m.pose.pose.position.x for m in odometry] == pytest.approx(
        [(START_NS + k * STEP_NS) * 1e-9 for k in range(50)])


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_a_bag_without_messages_reads_back(tmp_path: Path, storage: str) -> None:
    path = tmp_path / 'trial'
    with BagRecorder(path, TOPICS, storage=storage):
        pass
    with Reader(path) as reader:
        assert reader.message_count == 0
        assert len(reader.connections) == 3
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    # rosbag2's starting time of an empty bag: the largest time point.
    assert info['starting_time'] == {'nanoseconds_since_epoch': 2**63 - 1}
    assert info['duration'] == {'nanoseconds': 0}


def test_existing_bag_is_kept_and_failed_recording_leaves_nothing(tmp_path: Path) -> None:
    path = tmp_path / 'trial'
    _record(path)
    with pytest.raises(OutputExistsError, match='--force'):
        BagRecorder(path, TOPICS)
    other = tmp_path / 'broken'
    with pytest.raises(RuntimeError, match='simulated'):
        with BagRecorder(other, TOPICS) as bag:
            bag.write(topics.CLOCK, cv.clock_msg(bag.types, 0.0), 0)
            raise RuntimeError('simulated failure')
    assert sorted(p.name for p in tmp_path.iterdir()) == ['trial']


@pytest.mark.parametrize('where', ['trial', 'trial/bag'])
def test_a_file_is_never_replaced_by_a_bag_nor_made_its_parent(tmp_path: Path, where: str) -> None:
    (tmp_path / 'trial').write_bytes(b'a file')
    with pytest.raises(OutputPathError, match='is a file'):
        BagRecorder(tmp_path / where, TOPICS, overwrite=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ['trial']
    assert (tmp_path / 'trial').read_bytes() == b'a file'


def test_overwrite_replaces_a_bag_in_place(tmp_path: Path) -> None:
    path = tmp_path / 'trial'
    _record(path, n=50)
    with BagRecorder(path, TOPICS, overwrite=True) as bag:
        bag.write(topics.CLOCK, cv.clock_msg(bag.types, 0.0), 0)
    with Reader(path) as reader:
        assert reader.message_count == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ['trial']


def test_a_failed_overwrite_keeps_the_bag_it_would_have_replaced(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / 'trial'
    _record(path, n=50)
    before = {p.name: p.read_bytes() for p in path.iterdir()}
    bag = BagRecorder(path, TOPICS, overwrite=True)
    bag.write(topics.CLOCK, cv.clock_msg(bag.types, 0.0), 0)
    rename = Path.rename

    def failing(self: Path, target: Any) -> Path:
        if self.name == 'trial' and Path(target) == path:  # the new bag moving into place
            raise OSError(28, 'No space left on device')
        return rename(self, target)

    monkeypatch.setattr(Path, 'rename', failing)
    with pytest.raises(OSError, match='No space left'):
        bag.close()
    monkeypatch.undo()
    assert {p.name: p.read_bytes() for p in path.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ['trial']


def _mcap_calls(writer: Any, messages: int) -> None:
    """Drive an MCAP writer as a bag does, over several chunks and four channels."""
    writer.start(profile='ros2', library='larc-test')
    string = writer.register_schema('std_msgs/msg/String', 'ros2msg', b'string data')
    clock = writer.register_schema('rosgraph_msgs/msg/Clock', 'ros2msg',
                                   b'builtin_interfaces/Time clock')
    channels = [writer.register_channel(f'/t{i}', 'cdr', string if i % 2 else clock,
                                        {'offered_qos_profiles': f'- depth: {i}',
                                         'topic_type_hash': 'RIHS01_x'})
                for i in range(4)]
    for k in range(messages):
        # Payloads of varying length, and now and then a timestamp that goes back.
        stamp = 10**9 + 10_000_000 * k - (15_000_000 if k % 997 == 0 else 0)
        payload = bytes((k + j) % 251 for j in range(20 + k % 61))
        writer.add_message(channels[k % 3], stamp, payload, stamp)
    writer.add_metadata('rosbag2', {'ROS_DISTRO': 'jazzy'})
    writer.finish()


@pytest.mark.parametrize('messages', [0, 1, 40000])
def test_packed_mcap_writer_writes_what_the_mcap_writer_writes(messages: int) -> None:
    # The mcap library's own writer, with the options the packed one stands for: the packed
    # writer must give its file byte for byte (40000 messages make four chunks).
    from mcap.writer import CompressionType, Writer

    stock, packed = io.BytesIO(), io.BytesIO()
    _mcap_calls(Writer(stock, chunk_size=CHUNK_SIZE, compression=CompressionType.NONE,
                       enable_crcs=False), messages)
    _mcap_calls(PackedMcapWriter(packed, chunk_size=CHUNK_SIZE), messages)
    assert len(stock.getvalue()) > (3 * CHUNK_SIZE if messages > 1 else 0)
    assert packed.getvalue() == stock.getvalue()


@pytest.mark.parametrize('messages', [0, 1, 40000])
def test_packed_mcap_writer_compresses_chunks_as_the_mcap_writer_does(messages: int) -> None:
    from mcap.reader import make_reader
    from mcap.writer import CompressionType, Writer

    stock, packed = io.BytesIO(), io.BytesIO()
    _mcap_calls(Writer(stock, chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD,
                       enable_crcs=False), messages)
    _mcap_calls(PackedMcapWriter(packed, chunk_size=CHUNK_SIZE, compression='zstd'), messages)
    assert packed.getvalue() == stock.getvalue()
    summary = make_reader(io.BytesIO(packed.getvalue())).get_summary()
    assert summary is not None
    indexes = summary.chunk_indexes
    assert len(indexes) == (4 if messages > 1 else messages)
    assert all(i.compression == 'zstd' and i.compressed_size < i.uncompressed_size
               for i in indexes)
    plain = io.BytesIO()
    _mcap_calls(PackedMcapWriter(plain, chunk_size=CHUNK_SIZE), messages)
    records = list(make_reader(io.BytesIO(packed.getvalue())).iter_messages())
    assert [(c.topic, m.log_time, m.data) for _, c, m in records] == [
        (c.topic, m.log_time, m.data)
        for _, c, m in make_reader(io.BytesIO(plain.getvalue())).iter_messages()]
    assert len(records) == messages


def test_a_zstd_bag_reads_back_through_rosbags_and_keeps_rosbag2s_compression_fields(
        tmp_path: Path) -> None:
    from mcap.reader import make_reader

    path = tmp_path / 'trial'
    _record(path, n=20000, compression='zstd')
    plain = tmp_path / 'plain'
    _record(plain, n=20000)
    assert (path / 'trial.mcap').stat().st_size < (plain / 'plain.mcap').stat().st_size / 2
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    # MCAP chunk compression is the storage's: rosbag2's own fields stay empty.
    assert (info['compression_format'], info['compression_mode']) == ('', '')
    with (path / 'trial.mcap').open('rb') as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None and len(summary.chunk_indexes) > 1
    assert {i.compression for i in summary.chunk_indexes} == {'zstd'}
    typestore = jazzy_typestore()
    with AnyReader([path], default_typestore=typestore) as reader:
        got = [(c.topic, t, raw) for c, t, raw in reader.messages()]
    with AnyReader([plain], default_typestore=typestore) as reader:
        assert got == [(c.topic, t, raw) for c, t, raw in reader.messages()]
    assert len(got) == 40000


def test_compression_is_refused_for_sqlite3_and_unknown_names(tmp_path: Path) -> None:
    from larc_common.params import ParameterError

    with pytest.raises(ParameterError, match='sqlite3 storage cannot compress'):
        BagRecorder(tmp_path / 'a', TOPICS, storage='sqlite3', compression='zstd')
    with pytest.raises(ParameterError, match="unknown bag compression 'lz4'"):
        BagRecorder(tmp_path / 'b', TOPICS, compression='lz4')
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_custom_data_goes_into_the_metadata_where_ros2_bag_record_puts_it(
        tmp_path: Path, storage: str) -> None:
    data = {'auv_sim_node.command_delay_steps': '2',
            'auv_sim_node.actuator_time_constant': '0.05'}
    with BagRecorder(tmp_path / 'bag', TOPICS, storage=storage, custom_data=data) as bag:
        bag.write(topics.CLOCK, cv.clock_msg(bag.types, 1.5), START_NS)
    metadata = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    assert metadata['rosbag2_bagfile_information']['custom_data'] == data
    with Reader(tmp_path / 'bag') as reader:  # rosbags reads it as rosbag2 does
        assert reader.message_count == 1
    _record(tmp_path / 'plain', storage)
    plain = yaml.safe_load((tmp_path / 'plain' / 'metadata.yaml').read_text())
    assert plain['rosbag2_bagfile_information']['custom_data'] is None


_FULL_DISK = """
import resource, signal, sys
from pathlib import Path
from larc_common import topics
from larc_recording.bag import BagRecorder
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # writes past the limit fail with EFBIG
bag = BagRecorder(Path(sys.argv[1]), (topics.ODOMETRY,), storage=sys.argv[2])
resource.setrlimit(resource.RLIMIT_FSIZE, (256 * 1024, 256 * 1024))
try:
    try:
        for i in range(100_000):
            bag.write_raw(topics.ODOMETRY, bytes(4) + bytes(700), i)
        bag.close()
    except BaseException:
        bag.abort()
        raise
except OSError as exc:
    print('OSError', exc)
"""


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_a_full_disk_is_an_oserror_with_either_storage_and_leaves_nothing(
        tmp_path: Path, storage: str) -> None:
    # An OSError is what the recorder and the CLIs turn into their one-line message;
    # sqlite3's own error would be a traceback. The file size limit stands in for the disk.
    result = subprocess.run([sys.executable, '-c', _FULL_DISK, str(tmp_path / 'trial'),
                             storage], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.startswith('OSError '), result.stdout
    assert list(tmp_path.iterdir()) == []
