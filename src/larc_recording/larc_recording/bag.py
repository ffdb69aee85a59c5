"""
Recording rosbag2 bags from the ROS-free executors, with the topics of the ROS graph.

:class:`BagRecorder` writes the topics of the contract (``larc_common.topics``) with their
message types and offered QoS into a rosbag2 directory as Jazzy's ``ros2 bag record`` does:
MCAP (the Jazzy default; chunks uncompressed or zstd-compressed) or sqlite3, bag format
version 9, Jazzy's ``metadata.yaml``. The bag
is written in a hidden sibling directory and renamed into place when it is closed, so a bag
path holds a complete bag or nothing. Layout and speed: ``doc/recording.md``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
import shutil
import sqlite3
from types import TracebackType
from typing import Any, BinaryIO, Final, Protocol
import uuid

from larc_common.conversions import message_types_from_typestore, MessageTypes
from larc_common.files import check_output_directory, OutputExistsError
from larc_common.params import ParameterError
from larc_common.topics import absolute_name, QosSpec, TopicSpec
from larc_recording.mcap_writer import PackedMcapWriter
from mcap.writer import LIBRARY_IDENTIFIER
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores
import yaml

STORAGES = ('mcap', 'sqlite3')
"""The storage plugins a bag can be written with."""
COMPRESSIONS = ('none', 'zstd')
"""Chunk compressions of an MCAP bag (storage-level, as ``--storage-preset-profile zstd_fast``:
``metadata.yaml`` keeps ``compression_format: ''``)."""
ROS_DISTRO = 'jazzy'
BAG_VERSION: Final = 9
"""rosbag2 bag format version (Jazzy's)."""
CHUNK_SIZE = 2**20
"""Bytes of records in an MCAP chunk before it is written."""
LIBRARY = f'larc_recording; {LIBRARY_IDENTIFIER}'
"""The MCAP header's library field."""
_NO_MESSAGE_START = 2**63 - 1  # rosbag2's starting time of a bag without messages [ns]
_INFINITE = {'sec': 9223372036, 'nsec': 854775807}  # rmw's "infinite" duration


def jazzy_typestore() -> Any:
    """Return the rosbags typestore of ROS 2 Jazzy."""
    return get_typestore(Stores.ROS2_JAZZY)


def offered_qos_profile(spec: QosSpec) -> dict[str, Any]:
    """Return what a publisher with the contract QoS offers, in Jazzy's metadata layout."""
    return {'history': 'keep_last', 'depth': spec.offered.depth,
            'reliability': 'reliable' if spec.reliable else 'best_effort',
            'durability': 'transient_local' if spec.transient_local else 'volatile',
            'deadline': dict(_INFINITE), 'lifespan': dict(_INFINITE),
            'liveliness': 'automatic', 'liveliness_lease_duration': dict(_INFINITE),
            'avoid_ros_namespace_conventions': False}


def _dump(document: object) -> str:
    return yaml.safe_dump(document, sort_keys=False, default_flow_style=False, width=4096)


@dataclass(frozen=True)
class BagTopic:
    """A topic of the bag as its metadata names it: absolute name, type, offered QoS, hash."""

    name: str
    msgtype: str
    qos: dict[str, Any]
    type_hash: str


class _Storage(Protocol):
    """The data file of a bag; channel ids count the bag's topics from 1."""

    path: Path
    message_counts: dict[int, int]
    """Messages per channel id (channels without messages may be absent)."""

    @property
    def message_start_time(self) -> int:
        """Return the earliest timestamp written [ns] (meaningless before a message)."""

    @property
    def message_end_time(self) -> int:
        """Return the latest timestamp written [ns]."""

    def add_message(self, channel_id: int, log_time: int, data: bytes,
                    publish_time: int) -> None: ...

    def close(self) -> None: ...

    def abort(self) -> None: ...


class _McapStorage:
    """The MCAP file of a bag, laid out as rosbag2's MCAP plugin writes it."""

    def __init__(self, path: Path, topics: Sequence[BagTopic], typestore: Any,
                 compression: str) -> None:
        self.path = path
        self._file: BinaryIO = path.open('xb')
        try:
            self._writer = PackedMcapWriter(
                self._file, chunk_size=CHUNK_SIZE,
                compression='' if compression == 'none' else compression)
            self._writer.start(profile='ros2', library=LIBRARY)
            schemas: dict[str, int] = {}
            for topic in topics:
                if topic.msgtype not in schemas:
                    msgdef, _ = typestore.generate_msgdef(topic.msgtype, ros_version=2)
                    schemas[topic.msgtype] = self._writer.register_schema(
                        topic.msgtype, 'ros2msg', msgdef.encode())
                self._writer.register_channel(
                    topic.name, 'cdr', schemas[topic.msgtype],
                    {'offered_qos_profiles': _dump([topic.qos]).strip(),
                     'topic_type_hash': topic.type_hash})
        except BaseException:
            self._file.close()
            raise
        self.add_message = self._writer.add_message
        self.message_counts = self._writer.message_counts

    @property
    def message_start_time(self) -> int:
        return self._writer.message_start_time

    @property
    def message_end_time(self) -> int:
        return self._writer.message_end_time

    def close(self) -> None:
        self._writer.add_metadata('rosbag2', {'ROS_DISTRO': ROS_DISTRO})
        self._writer.finish()
        self._file.close()

    def abort(self) -> None:
        self._file.close()


def _rosbags_qos(profile: dict[str, Any]) -> Qos:
    def time(value: dict[str, int]) -> QosTime:
        return QosTime(sec=value['sec'], nsec=value['nsec'])

    return Qos(history=QosHistory[profile['history'].upper()], depth=profile['depth'],
               reliability=QosReliability[profile['reliability'].upper()],
               durability=QosDurability[profile['durability'].upper()],
               deadline=time(profile['deadline']), lifespan=time(profile['lifespan']),
               liveliness=QosLiveliness[profile['liveliness'].upper()],
               liveliness_lease_duration=time(profile['liveliness_lease_duration']),
               avoid_ros_namespace_conventions=profile['avoid_ros_namespace_conventions'])


class _Sqlite3Storage:
    """The sqlite3 database of a bag, written by rosbags' public rosbag2 writer."""

    def __init__(self, bag: Path, topics: Sequence[BagTopic], typestore: Any) -> None:
        self.path = bag / f'{bag.name}.db3'  # the name rosbags' writer gives it
        self._writer = Writer(bag, version=BAG_VERSION, storage_plugin=StoragePlugin.SQLITE3)
        self._writer.open()
        try:
            self._connections = [self._writer.add_connection(
                topic.name, topic.msgtype, typestore=typestore,
                offered_qos_profiles=[_rosbags_qos(topic.qos)]) for topic in topics]
        except BaseException:
            self._writer.abort()
            raise
        self.message_counts: dict[int, int] = {}
        self.message_start_time = 2**64
        self.message_end_time = 0

    def add_message(self, channel_id: int, log_time: int, data: bytes,
                    publish_time: int) -> None:
        try:
            self._writer.write(self._connections[channel_id - 1], log_time, data)
        except sqlite3.Error as exc:  # a full disk: the OSError the MCAP storage raises
            raise OSError(f'cannot write {self.path}: {exc}') from exc
        self.message_counts[channel_id] = self.message_counts.get(channel_id, 0) + 1
        self.message_start_time = min(self.message_start_time, log_time)
        self.message_end_time = max(self.message_end_time, log_time)

    def close(self) -> None:
        # rosbags writes its own metadata.yaml here; BagRecorder replaces it with Jazzy's.
        try:
            self._writer.close()
        except sqlite3.Error as exc:
            raise OSError(f'cannot write {self.path}: {exc}') from exc
        if not self.path.is_file():
            raise FileNotFoundError(f'rosbags wrote no {self.path.name} in {self.path.parent}')

    def abort(self) -> None:
        self._writer.abort()


def _metadata(storage: str, data: _Storage, topics: Sequence[BagTopic],
              custom_data: Mapping[str, str]) -> dict[str, Any]:
    """Return ``metadata.yaml`` as Jazzy's ``ros2 bag record`` writes it (format 9)."""
    count = sum(data.message_counts.values())
    start = data.message_start_time if count else _NO_MESSAGE_START
    duration = {'nanoseconds': data.message_end_time - start if count else 0}
    starting_time = {'nanoseconds_since_epoch': start}
    return {'rosbag2_bagfile_information': {
        'version': BAG_VERSION,
        'storage_identifier': storage,
        'duration': duration,
        'starting_time': starting_time,
        'message_count': count,
        'topics_with_message_count': [
            {'topic_metadata': {'name': topic.name, 'type': topic.msgtype,
                                'serialization_format': 'cdr',
                                'offered_qos_profiles': [topic.qos],
                                'type_description_hash': topic.type_hash},
             'message_count': data.message_counts.get(channel_id, 0)}
            for channel_id, topic in enumerate(topics, start=1)],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [data.path.name],
        'files': [{'path': data.path.name, 'starting_time': dict(starting_time),
                   'duration': dict(duration), 'message_count': count}],
        'custom_data': dict(custom_data) if custom_data else None,
        'ros_distro': ROS_DISTRO,
    }}


class BagRecorder:
    """
    Write messages of the contract's topics into a new rosbag2 directory.

    Parameters
    ----------
    path
        The bag directory to create; it must not exist unless ``overwrite``.
    topics
        The topics to record (connections are made up front, as ``ros2 bag record`` does);
        a :class:`BagTopic` is taken as it is (the recovery of a bag copies its topics).
    storage
        ``'mcap'`` or ``'sqlite3'``.
    compression
        MCAP chunk compression, ``'none'`` or ``'zstd'`` (sqlite3 refuses ``'zstd'``).
    namespace
        Prefix for the relative topic names (``auv/odometry`` becomes
        ``/<namespace>/auv/odometry``; by default ``/auv/odometry``).
    custom_data
        Key-value strings for ``custom_data`` of ``metadata.yaml``, where
        ``ros2 bag record --custom-data`` puts them (what the trial flew: its latency).

    """

    def __init__(self, path: str | Path, topics: Sequence[TopicSpec | BagTopic], *,
                 storage: str = 'mcap', overwrite: bool = False, namespace: str = '',
                 compression: str = 'none', custom_data: Mapping[str, str] | None = None
                 ) -> None:
        if storage not in STORAGES:
            raise ValueError(f'unknown bag storage {storage!r}; use one of {sorted(STORAGES)}')
        if compression not in COMPRESSIONS:
            raise ParameterError(f'unknown bag compression {compression!r}; use one of '
                                 + ', '.join(COMPRESSIONS))
        if compression != 'none' and storage != 'mcap':
            raise ParameterError(f'{storage} storage cannot compress ({compression} is MCAP '
                                 'chunk compression); use the mcap storage or no compression')
        self.path = Path(path)
        check_output_directory(self.path, overwrite=True)  # never a file, nor under one
        if self.path.exists() and not overwrite:
            raise OutputExistsError(f'{self.path} exists; pass --force to overwrite it or '
                                    'choose another output directory')
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # The bag is written under its own name inside a hidden staging directory, so its
        # data file is named after the bag, and moved into place when complete.
        self._staging = self.path.parent / f'.{self.path.name}.partial-{uuid.uuid4().hex[:8]}'
        self._staging.mkdir()
        self._partial = self._staging / self.path.name
        self._overwrite = overwrite
        self._storage_name = storage
        self._custom_data = {str(key): str(value) for key, value in (custom_data or {}).items()}
        self.typestore = jazzy_typestore()
        self.types: MessageTypes = message_types_from_typestore(self.typestore)
        self._ids = {spec.name: channel_id for channel_id, spec in enumerate(topics, start=1)}
        try:
            self._topics = tuple(
                spec if isinstance(spec, BagTopic) else BagTopic(
                    absolute_name(spec, namespace), spec.msgtype, offered_qos_profile(spec.qos),
                    self.typestore.hash_rihs01(spec.msgtype))
                for spec in topics)
            self._storage: _Storage
            if storage == 'mcap':
                self._partial.mkdir()
                self._storage = _McapStorage(self._partial / f'{self.path.name}.mcap',
                                             self._topics, self.typestore, compression)
            else:
                self._storage = _Sqlite3Storage(self._partial, self._topics, self.typestore)
        except BaseException:
            shutil.rmtree(self._staging, ignore_errors=True)
            raise
        self._add = self._storage.add_message

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return sum(self._storage.message_counts.values())

    def write(self, topic: TopicSpec, msg: Any, timestamp_ns: int) -> None:
        """Record ``msg`` on ``topic`` at ``timestamp_ns`` (the receive time, ROS clock)."""
        data = self.typestore.serialize_cdr(msg, topic.msgtype)
        self._add(self._ids[topic.name], timestamp_ns, data, timestamp_ns)

    def write_raw(self, topic: TopicSpec | BagTopic, data: bytes, timestamp_ns: int,
                  publish_time_ns: int | None = None) -> None:
        """Record already serialised CDR ``data`` (see :mod:`larc_common.cdr`); times in ns."""
        self._add(self._ids[topic.name], timestamp_ns, data,
                  timestamp_ns if publish_time_ns is None else publish_time_ns)

    def close(self) -> Path:
        """Finish the bag and move it into place; return its path (on failure, abort)."""
        try:
            self._storage.close()
            (self._partial / 'metadata.yaml').write_text(
                _dump(_metadata(self._storage_name, self._storage, self._topics,
                                self._custom_data)),
                encoding='utf-8')
            # The bag it replaces moves aside, into the staging directory, and goes only
            # once the new one is in place: a failure in between puts it back, a kill leaves
            # it in the staging directory.
            replaced = None
            if self.path.exists() and self._overwrite:
                replaced = self._staging / 'replaced'
                self.path.rename(replaced)
            try:
                self._partial.rename(self.path)
            except BaseException:
                if replaced is not None:
                    replaced.rename(self.path)
                raise
        except BaseException:
            self.abort()
            raise
        # The bag is complete and in place: what is left to remove cannot undo that.
        shutil.rmtree(self._staging, ignore_errors=True)
        return self.path

    def abort(self) -> None:
        """Discard the bag: nothing is left at ``path`` or beside it."""
        try:
            self._storage.abort()
        finally:
            shutil.rmtree(self._staging, ignore_errors=True)

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
