"""
An MCAP writer that packs each message in one call and writes what ``mcap``'s writer writes.

:class:`PackedMcapWriter` takes the calls of :class:`mcap.writer.Writer` and writes the file
``Writer(stream, chunk_size=chunk_size, compression=CompressionType.NONE or ZSTD,
enable_crcs=False)`` writes, byte for byte (``test_bag.py`` compares them). The Message and
Message Index records are packed with ``struct`` as the MCAP specification lays them out;
every other record is built by the ``mcap`` library's public :mod:`mcap.records`. Why, and
the figures: ``doc/recording.md``.
"""

from __future__ import annotations

import struct
from typing import BinaryIO

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
import zstandard

MAGIC = b'\x89MCAP0\r\n'
"""The magic bytes that open and close an MCAP file."""

_MESSAGE = struct.Struct('<BQHIQQ')
"""Message record: opcode, record length, channel id, sequence, log time, publish time [ns]."""
_MESSAGE_FIELDS = 22  # the record length without the payload
# The opcode as a plain int: an IntEnum member costs 0.09 us to look up and packs 0.08 us
# slower, 15 % of a message's cost.
_MESSAGE_OPCODE = int(Opcode.MESSAGE)
_NO_MESSAGE = 2**64  # above every uint64 time: the start time of no message yet
CHUNK_COMPRESSIONS = ('', 'zstd')
"""The MCAP chunk compressions the writer offers: none, or Zstandard (level 3, as mcap's)."""


def _record(record: McapRecord) -> bytes:
    builder = RecordBuilder()
    record.write(builder)
    return bytes(builder.end())


class PackedMcapWriter:
    """
    Write an MCAP file to ``stream``: chunked, every index, no CRC.

    Parameters
    ----------
    stream
        A binary stream positioned at its start; it is not closed.
    chunk_size
        A chunk is written once its (uncompressed) records exceed this many bytes.
    compression
        Chunk compression, one of :data:`CHUNK_COMPRESSIONS`: ``''`` (none) or ``'zstd'``.

    """

    def __init__(self, stream: BinaryIO, *, chunk_size: int = 2**20,
                 compression: str = '') -> None:
        if compression not in CHUNK_COMPRESSIONS:
            raise ValueError(f'unknown MCAP chunk compression {compression!r}; use one of '
                             f'{CHUNK_COMPRESSIONS}')
        self._stream = stream
        self._chunk_size = chunk_size
        self._compression = compression
        # zstandard.compress(data) is ZstdCompressor().compress(data), which mcap's writer
        # calls per chunk; one compressor for the file spares its set-up.
        self._compressor = zstandard.ZstdCompressor() if compression else None
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk = bytearray()
        # Per channel of the open chunk, its (log time, offset) pairs, flat.
        self._index: dict[int, list[int]] = {}
        self._chunk_start = _NO_MESSAGE
        self._chunk_end = 0
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self.message_counts: dict[int, int] = {}
        """Messages per channel id, in the order of each channel's first message."""
        # The log time span of the chunks written; the open chunk's is _chunk_start/_end.
        self._written_start = _NO_MESSAGE
        self._written_end = 0

    @property
    def message_start_time(self) -> int:
        """Return the earliest log time written [ns]; ``2**64`` before the first message."""
        return min(self._written_start, self._chunk_start)

    @property
    def message_end_time(self) -> int:
        """Return the latest log time written [ns]; 0 before the first message."""
        return max(self._written_end, self._chunk_end)

    def start(self, profile: str, library: str) -> None:
        """Write the magic and the Header record (``profile`` ``'ros2'`` for rosbag2)."""
        self._stream.write(MAGIC + _record(Header(profile=profile, library=library)))

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Add a Schema record to the open chunk and return its id (1, 2, ...)."""
        schema = Schema(id=len(self._schemas) + 1, data=data, encoding=encoding, name=name)
        self._schemas.append(schema)
        self._append(_record(schema))
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str]) -> int:
        """Add a Channel record to the open chunk and return its id (1, 2, ...)."""
        channel = Channel(id=len(self._channels) + 1, topic=topic,
                          message_encoding=message_encoding, metadata=metadata,
                          schema_id=schema_id)
        self._channels.append(channel)
        self._append(_record(channel))
        return channel.id

    def add_message(self, channel_id: int, log_time: int, data: bytes,
                    publish_time: int) -> None:
        """Append one Message record (sequence 0) to the open chunk; times in ns."""
        counts = self.message_counts
        counts[channel_id] = counts.get(channel_id, 0) + 1
        # The file's time span follows from the chunks' (message_start_time).
        if log_time < self._chunk_start:
            self._chunk_start = log_time
        if log_time > self._chunk_end:
            self._chunk_end = log_time
        chunk = self._chunk
        index = self._index.get(channel_id)
        if index is None:
            index = self._index[channel_id] = []
        index += (log_time, len(chunk))
        chunk += _MESSAGE.pack(_MESSAGE_OPCODE, _MESSAGE_FIELDS + len(data), channel_id, 0,
                               log_time, publish_time)
        chunk += data
        if len(chunk) > self._chunk_size:
            self._write_chunk()

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Write a Metadata record (in the data section, outside any chunk)."""
        offset = self._stream.tell()
        record = _record(Metadata(name=name, metadata=data))
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=len(record),
                                                    name=name))
        self._stream.write(record)

    def finish(self) -> None:
        """Write the open chunk, the summary section and the footer."""
        self._write_chunk()
        self._stream.write(_record(DataEnd(data_section_crc=0)))
        summary_start = self._stream.tell()
        statistics = Statistics(
            attachment_count=0, channel_count=len(self._channels),
            channel_message_counts=self.message_counts, chunk_count=len(self._chunk_indexes),
            message_count=sum(self.message_counts.values()),
            message_end_time=self.message_end_time,
            message_start_time=self.message_start_time if self.message_counts else 0,
            metadata_count=len(self._metadata_indexes), schema_count=len(self._schemas))
        groups: list[tuple[Opcode, list[McapRecord]]] = [
            (Opcode.SCHEMA, [*self._schemas]), (Opcode.CHANNEL, [*self._channels]),
            (Opcode.STATISTICS, [statistics]), (Opcode.CHUNK_INDEX, [*self._chunk_indexes]),
            (Opcode.ATTACHMENT_INDEX, []), (Opcode.METADATA_INDEX, [*self._metadata_indexes])]
        summary = bytearray()
        offsets = []
        for opcode, records in groups:
            group = b''.join(_record(record) for record in records)
            offsets.append(SummaryOffset(group_opcode=opcode,
                                         group_start=summary_start + len(summary),
                                         group_length=len(group)))
            summary += group
        summary_offset_start = summary_start + len(summary)
        summary += b''.join(_record(offset) for offset in offsets)
        self._stream.write(summary)
        self._stream.write(_record(Footer(summary_start=summary_start,
                                          summary_offset_start=summary_offset_start,
                                          summary_crc=0)))
        self._stream.write(MAGIC)

    def _append(self, record: bytes) -> None:
        self._chunk += record
        if len(self._chunk) > self._chunk_size:
            self._write_chunk()

    def _write_chunk(self) -> None:
        """Write the open chunk and its Message Index records, if it holds a message."""
        if not self._index:
            return
        data = bytes(self._chunk)
        stored = data if self._compressor is None else self._compressor.compress(data)
        chunk_start = self._stream.tell()
        record = _record(Chunk(compression=self._compression, data=stored,
                               message_end_time=self._chunk_end,
                               message_start_time=self._chunk_start, uncompressed_crc=0,
                               uncompressed_size=len(data)))
        self._stream.write(record)
        index_start = chunk_start + len(record)
        offsets = {}
        indexes = bytearray()
        for channel_id, entries in self._index.items():
            offsets[channel_id] = index_start + len(indexes)
            # Message Index record: opcode, record length, channel id, byte length of the
            # (log time, offset) array, the array.
            indexes += struct.pack(f'<BQHI{len(entries)}Q', Opcode.MESSAGE_INDEX,
                                   6 + 8 * len(entries), channel_id, 8 * len(entries),
                                   *entries)
        self._stream.write(indexes)
        self._chunk_indexes.append(ChunkIndex(
            chunk_length=len(record), chunk_start_offset=chunk_start,
            compression=self._compression, compressed_size=len(stored),
            message_end_time=self._chunk_end,
            message_index_length=len(indexes), message_index_offsets=offsets,
            message_start_time=self._chunk_start, uncompressed_size=len(data)))
        self._written_start = min(self._written_start, self._chunk_start)
        self._written_end = max(self._written_end, self._chunk_end)
        self._chunk = bytearray()
        self._index = {}
        self._chunk_start = _NO_MESSAGE
        self._chunk_end = 0
