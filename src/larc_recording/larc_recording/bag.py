"""
Recording rosbag2 bags from the ROS-free executors, with the topics of the ROS graph.

:class:`BagRecorder` writes the topics of the contract (``larc_common.topics``) with their
message types and offered QoS into a rosbag2 directory (MCAP, the Jazzy default, or
sqlite3; bag format version 9, as Jazzy's ``ros2 bag record`` writes it). The bag is written
into a hidden sibling directory and renamed into place when it is closed, so a bag path holds
a complete bag or nothing; a failure removes the partial bag.

MCAP records go through :class:`_FastMcapStorage`, a subclass of rosbags' MCAP storage
writer that builds each message record with one ``struct`` pack instead of a ``BytesIO`` and
five small writes, and each chunk's message index in one pack. Its output is byte for byte
the stock writer's (``test_bag.py`` compares the files); a 600 s trial's 666 000 messages
take about 1 us each instead of 2.7 us (``benchmarks/bench_trial.py``).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping, Sequence
from io import BytesIO
from pathlib import Path
import shutil
import struct
from types import MappingProxyType, TracebackType
from typing import Any
import uuid

from larc_common.conversions import message_types_from_typestore, MessageTypes
from larc_common.files import OutputExistsError
from larc_common.topics import absolute_name, QosSpec, TopicSpec
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionMode
from rosbags.rosbag2.storage_mcap import McapWriter, PendingChunk
from rosbags.typesys import get_typestore, Stores

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
_CHUNK_LIMIT = 2**20  # bytes of records before a chunk is closed, as rosbags does
# MCAP Message record (opcode 0x05): opcode, record length, channel id, sequence, log time,
# publish time; the payload follows.
_MESSAGE = struct.Struct('<BQHIQQ')
_MESSAGE_FIELDS = 22  # the record length without the payload
# MCAP Message Index record (opcode 0x07) header: opcode, record length, channel id, length
# of the (log time, offset) array.
_INDEX = struct.Struct('<BQHI')
_ZERO_TIME = QosTime(sec=0, nsec=0)
_INFINITE = QosTime(sec=9223372036, nsec=854775807)  # rmw's "infinite" duration


class _FastMcapStorage(McapWriter):
    """rosbags' MCAP storage writer with the per-message work packed (see the module doc)."""

    def write(self, connection: Any, timestamp: int, data: bytes | memoryview) -> None:
        """Append one message record to the open chunk (as the stock ``write`` does)."""
        if timestamp < self.message_start_time:
            self.message_start_time = timestamp
        if timestamp > self.message_end_time:
            self.message_end_time = timestamp
        cid = connection.id
        self.channel_stats[cid] += 1
        chunk = self.chunk
        if timestamp < chunk.message_start_time:
            chunk.message_start_time = timestamp
        if timestamp > chunk.message_end_time:
            chunk.message_end_time = timestamp
        bio = chunk.bio
        offset = bio.tell()
        chunk.msgs[cid].append((timestamp, offset))
        bio.write(_MESSAGE.pack(0x05, _MESSAGE_FIELDS + len(data), cid, 0, timestamp,
                                timestamp))
        bio.write(data)
        if offset + 1 + 8 + _MESSAGE_FIELDS + len(data) > _CHUNK_LIMIT:
            self.close_chunk()

    def close_chunk(self) -> None:
        """Write the open chunk, its message indexes and its chunk index entry."""
        chunk = self.chunk
        size = chunk.bio.tell()
        compressed = self.compressor(chunk.bio.getvalue())
        name = self.compression.encode()
        start, end = chunk.message_start_time, chunk.message_end_time
        out = self.bio
        chunk_start = out.tell()
        # Chunk record (0x06): times, uncompressed size, CRC (0: none), compression, records.
        out.write(struct.pack(f'<BQQQQII{len(name)}sQ', 0x06, 40 + len(name) + len(compressed),
                              start, end, size, 0, len(name), name, len(compressed)))
        out.write(compressed)
        chunk_end = out.tell()
        offsets = []
        for cid, msgs in chunk.msgs.items():
            offsets.append((cid, out.tell()))
            flat = [value for entry in msgs for value in entry]
            out.write(_INDEX.pack(0x07, 6 + 8 * len(flat), cid, 8 * len(flat)))
            out.write(struct.pack(f'<{len(flat)}Q', *flat))
        # Chunk Index record body (0x08, written in the summary by the stock close()).
        entry = BytesIO()
        entry.write(struct.pack('<QQQQI', start, end, chunk_start, chunk_end - chunk_start,
                                10 * len(offsets)))
        for cid, offset in offsets:
            entry.write(struct.pack('<HQ', cid, offset))
        entry.write(struct.pack(f'<QI{len(name)}sQQ', out.tell() - chunk_end, len(name), name,
                                len(compressed), size))
        self.chunks.append(entry)
        self.chunk = PendingChunk(2**63 - 1, 0, BytesIO(), defaultdict(list))


class _Writer(Writer):
    """rosbags' rosbag2 writer with the packed MCAP storage and a leaner ``write``."""

    STORAGE_PLUGINS: Mapping[StoragePlugin, Any] = MappingProxyType(
        {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: _FastMcapStorage})

    def write(self, connection: Any, timestamp: int, data: bytes | memoryview) -> None:
        """
        Write as the stock ``write`` does, without its per-message connection search.

        :class:`BagRecorder` passes only connections it added; compressed bags take the
        stock path.
        """
        if self.compression_mode is not CompressionMode.NONE or self.storage is None:
            super().write(connection, timestamp, data)
            return
        self.storage.write(connection, timestamp, data)
        self.counts[connection.id] += 1
        if timestamp < self.min_timestamp:
            self.min_timestamp = timestamp
        if timestamp > self.max_timestamp:
            self.max_timestamp = timestamp


def jazzy_typestore() -> Any:
    """Return the rosbags typestore of ROS 2 Jazzy."""
    return get_typestore(Stores.ROS2_JAZZY)


def offered_qos(spec: QosSpec) -> Qos:
    """Return the rosbag2 QoS record of a contract QoS (what a publisher would offer)."""
    return Qos(history=QosHistory.KEEP_LAST, depth=spec.depth,
               reliability=QosReliability.RELIABLE if spec.reliable
               else QosReliability.BEST_EFFORT,
               durability=QosDurability.TRANSIENT_LOCAL if spec.transient_local
               else QosDurability.VOLATILE,
               deadline=_INFINITE, lifespan=_INFINITE, liveliness=QosLiveliness.AUTOMATIC,
               liveliness_lease_duration=_INFINITE, avoid_ros_namespace_conventions=False)


class BagRecorder:
    """
    Write messages of the contract's topics into a new rosbag2 directory.

    Parameters
    ----------
    path
        The bag directory to create; it must not exist unless ``overwrite``.
    topics
        The topics to record (connections are made up front, as ``ros2 bag record`` does).
    storage
        ``'mcap'`` or ``'sqlite3'``.
    namespace
        Prefix for the relative topic names (``auv/odometry`` becomes
        ``/<namespace>/auv/odometry``; by default ``/auv/odometry``).

    """

    def __init__(self, path: str | Path, topics: Sequence[TopicSpec], *, storage: str = 'mcap',
                 overwrite: bool = False, namespace: str = '') -> None:
        if storage not in STORAGES:
            raise ValueError(f'unknown bag storage {storage!r}; use one of {sorted(STORAGES)}')
        self.path = Path(path)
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
        self.typestore = jazzy_typestore()
        self.types: MessageTypes = message_types_from_typestore(self.typestore)
        self._writer = _Writer(self._partial, version=9, storage_plugin=STORAGES[storage])
        self._connections = {}
        self.message_count = 0
        try:
            self._writer.open()
            for spec in topics:
                self._connections[spec.name] = self._writer.add_connection(
                    absolute_name(spec, namespace), spec.msgtype, typestore=self.typestore,
                    offered_qos_profiles=[offered_qos(spec.qos)])
        except BaseException:
            self.abort()
            raise

    def write(self, topic: TopicSpec, msg: Any, timestamp_ns: int) -> None:
        """Record ``msg`` on ``topic`` at ``timestamp_ns`` (the receive time, ROS clock)."""
        self._writer.write(self._connections[topic.name], timestamp_ns,
                           self.typestore.serialize_cdr(msg, topic.msgtype))
        self.message_count += 1

    def write_raw(self, topic: TopicSpec, data: bytes, timestamp_ns: int) -> None:
        """Record already serialised CDR ``data`` (see :mod:`larc_recording.cdr`)."""
        self._writer.write(self._connections[topic.name], timestamp_ns, data)
        self.message_count += 1

    def close(self) -> Path:
        """Finish the bag and move it into place; return its path."""
        self._writer.close()
        metadata = self._partial / 'metadata.yaml'
        # ros2 bag info on Jazzy reports the distribution the bag was recorded with.
        metadata.write_text(metadata.read_text(encoding='utf-8').replace(
            '\n  ros_distro: rosbags\n', '\n  ros_distro: jazzy\n'), encoding='utf-8')
        if self.path.exists() and self._overwrite:
            shutil.rmtree(self.path)
        self._partial.rename(self.path)
        self._staging.rmdir()
        return self.path

    def abort(self) -> None:
        """Discard the bag: nothing is left at ``path`` or beside it."""
        try:
            if self._writer.storage is not None:
                self._writer.close()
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
