"""Bag recording: readable by rosbags and by the independent mcap reader, atomic."""

from pathlib import Path

from larc_common import conversions as cv
from larc_common import topics
from larc_common.files import OutputExistsError
from larc_common.state import VehicleState
from larc_recording.bag import BagRecorder
import pytest
from rosbags.rosbag2 import Reader
import yaml

TOPICS = [topics.CLOCK, topics.ODOMETRY, topics.PATH]


def _record(path: Path, storage: str = 'mcap', n: int = 50) -> None:
    with BagRecorder(path, TOPICS, storage=storage) as bag:
        for k in range(n):
            t = 0.01 * k
            state = VehicleState(t=t, eta=(t, 0.0, 1.0, 0.0, 0.1), nu=(1.0, 0.0, 0.0, 0.0, 0.0))
            bag.write(topics.CLOCK, cv.clock_msg(bag.types, t), round(t * 1e9))
            bag.write(topics.ODOMETRY, cv.odometry_msg(bag.types, state), round(t * 1e9))


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_bag_reads_back_with_types_topics_and_qos(tmp_path: Path, storage: str) -> None:
    path = tmp_path / 'trial'
    _record(path, storage)
    with Reader(path) as reader:
        names = {c.topic: c.msgtype for c in reader.connections}
        assert names == {'/clock': 'rosgraph_msgs/msg/Clock',
                         '/auv/odometry': 'nav_msgs/msg/Odometry',
                         '/auv/path': 'nav_msgs/msg/Path'}
        assert reader.message_count == 100
    metadata = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert metadata['version'] == 9
    assert metadata['storage_identifier'] == storage
    assert metadata['ros_distro'] == 'jazzy'
    suffix = 'mcap' if storage == 'mcap' else 'db3'
    assert metadata['relative_file_paths'] == [f'trial.{suffix}']
    assert (path / metadata['relative_file_paths'][0]).is_file()
    qos = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
           for t in metadata['topics_with_message_count']}
    assert qos['/auv/path'][0]['durability'] == 'transient_local'
    assert qos['/auv/odometry'][0]['reliability'] == 'reliable'


def test_mcap_bag_opens_with_the_independent_mcap_reader(tmp_path: Path) -> None:
    from mcap.reader import make_reader

    path = tmp_path / 'trial'
    _record(path)
    files = list(path.glob('*.mcap'))
    assert len(files) == 1
    with files[0].open('rb') as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        schemas = {s.name for s in summary.schemas.values()}
        assert {'nav_msgs/msg/Odometry', 'rosgraph_msgs/msg/Clock'} <= schemas
        assert sum(1 for _ in reader.iter_messages()) == 100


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


def test_packed_mcap_storage_writes_what_the_stock_writer_writes(tmp_path: Path) -> None:
    # Several chunks (1 MiB each), three channels, payloads of varying length and a
    # timestamp that goes back: the packed writer must give the stock file byte for byte.
    from larc_recording.bag import _FastMcapStorage, _Writer, jazzy_typestore
    from rosbags.rosbag2 import StoragePlugin, Writer

    typestore = jazzy_typestore()

    def record(writer_class: type, path: Path) -> bytes:
        path.parent.mkdir()
        writer = writer_class(path, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        connections = [writer.add_connection(f'/t{i}', 'std_msgs/msg/String',
                                             typestore=typestore) for i in range(3)]
        for k in range(40000):
            stamp = 10**9 + 10_000_000 * k - (15_000_000 if k % 997 == 0 else 0)
            payload = bytes((k + j) % 251 for j in range(20 + k % 61))
            writer.write(connections[k % 3], stamp, payload)
        writer.close()
        return (path / f'{path.name}.mcap').read_bytes()

    # The same bag name in both: the file embeds its own metadata, which names it.
    packed = record(_Writer, tmp_path / 'packed' / 'bag')
    stock = record(Writer, tmp_path / 'stock' / 'bag')
    assert _Writer.STORAGE_PLUGINS[StoragePlugin.MCAP] is _FastMcapStorage
    assert len(stock) > 3 * 2**20  # several chunks
    assert packed == stock
