"""
Recover the complete chunks of an MCAP bag whose writer died, as ``ros2 bag reindex`` would.

A recorder killed with SIGKILL leaves its bag in the hidden staging directory
(``.NAME.partial-XXXX/NAME/NAME.mcap``): no summary, no footer, no ``metadata.yaml``, the last
chunk maybe cut. :func:`recover_bag` reads that file sequentially with ``mcap``'s public
:class:`~mcap.stream_reader.StreamReader`, keeps every record up to the first one that is
cut (or does not parse), and writes the messages of the complete chunks into a new, complete
bag through :class:`~larc_recording.bag.BagRecorder`, atomically. Console script:
``larc_bag_recover PARTIAL --out BAG``. Details: ``doc/recording.md``.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
import struct
import sys
from typing import BinaryIO

from larc_common.errors import UserError
from larc_common.files import OutputExistsError
from larc_recording.bag import BagRecorder, BagTopic
from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, Footer, Message, Schema
from mcap.stream_reader import breakup_chunk, StreamReader
import yaml

_HEADER = 9  # opcode (1 byte) and record length (8 bytes) of every MCAP record


class BagRecoveryError(UserError, ValueError):
    """Nothing can be recovered from a file: the message says why the bag is lost."""


@dataclass(frozen=True)
class RecoveredBag:
    """
    What :func:`recover_bag` wrote.

    Attributes
    ----------
    path
        The new bag directory.
    message_count, chunk_count
        Messages recovered, and the complete chunks they came from.
    start_ns, end_ns
        Log times of the first and last recovered message [ns].
    kept_bytes, file_bytes
        Bytes of the source up to the end of the last record kept, and its size.
    stop
        Why reading stopped: ``'footer'`` (the file was complete) or where it was cut.

    """

    path: Path
    message_count: int
    chunk_count: int
    start_ns: int
    end_ns: int
    kept_bytes: int
    file_bytes: int
    stop: str

    def summary(self) -> str:
        """Return one line: messages, time span [s] and path."""
        return (f'recovered {self.message_count} messages, {self.start_ns * 1e-9:.1f}-'
                f'{self.end_ns * 1e-9:.1f} s, into {self.path}')


def find_mcap(partial: Path) -> Path:
    """
    Return the MCAP file of ``partial``: the file itself or the one ``*.mcap`` under it.

    Raises
    ------
    BagRecoveryError
        If there is none, or more than one.

    """
    if partial.is_file():
        return partial
    found = sorted(partial.glob('*.mcap')) + sorted(partial.glob('*/*.mcap'))
    if len(found) != 1:
        what = 'no MCAP file' if not found else f'{len(found)} MCAP files'
        raise BagRecoveryError(f'{partial} holds {what}; name the .mcap file to recover')
    return found[0]


def _record_complete(stream: BinaryIO, offset: int, size: int) -> bool:
    """Whether the record at ``offset`` lies whole within the file's ``size`` bytes."""
    if size - offset < _HEADER:
        return False
    stream.seek(offset + 1)
    length: int = struct.unpack('<Q', stream.read(8))[0]
    return offset + _HEADER + length <= size


def recover_bag(partial: str | Path, out: str | Path, *, force: bool = False,
                compression: str | None = None) -> RecoveredBag:
    """
    Write the messages of the complete chunks of a truncated MCAP into a new bag at ``out``.

    Parameters
    ----------
    partial
        The MCAP file, or a directory holding one (the recorder's staging directory).
    out
        The bag directory to create.
    force
        Replace an existing ``out`` (only once the new bag is complete).
    compression
        Chunk compression of the new bag, ``'none'`` or ``'zstd'``; None: as the source's.

    Raises
    ------
    BagRecoveryError
        If the file is no MCAP or no chunk with its channels is complete (the bag is lost).
    larc_common.files.OutputExistsError
        If ``out`` exists and not ``force``.

    """
    if Path(out).exists() and not force:
        raise OutputExistsError(f'{out} exists; pass --force to replace it or choose another '
                                '--out')
    source = find_mcap(Path(partial))
    size = source.stat().st_size
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[Message] = []
    chunks = 0
    chunk_compression = ''
    kept = 0
    stop = ''
    with source.open('rb') as stream:
        records = StreamReader(stream, emit_chunks=True).records
        while True:
            try:
                record = next(records)
            except StopIteration:
                stop = 'footer'
                break
            except (McapError, struct.error, ValueError) as exc:
                # A cut record fails in many ways (EndOfFile, a short field); a whole one
                # that fails to parse is damage, not truncation: say which it was.
                if kept == 0 or not _record_complete(stream, kept, size):
                    stop = f'a record cut at byte {kept} of {size}'
                else:
                    stop = f'a damaged record at byte {kept} of {size} ({exc!r})'
                break
            if isinstance(record, Chunk):
                try:
                    inner = breakup_chunk(record)
                except (McapError, struct.error, ValueError) as exc:
                    stop = f'a damaged chunk at byte {kept} of {size} ({exc!r})'
                    break
                chunks += 1
                chunk_compression = chunk_compression or record.compression
            else:
                inner = [record]
            for item in inner:
                if isinstance(item, Schema):
                    schemas[item.id] = item
                elif isinstance(item, Channel):
                    channels[item.id] = item
                elif isinstance(item, Message):
                    messages.append(item)
            kept = stream.tell()
            if isinstance(record, Footer):
                stop = 'footer'
                break
    if kept == 0:
        raise BagRecoveryError(f'{source} is no MCAP file (or was cut inside its header): '
                               'the bag is lost')
    if not channels:
        raise BagRecoveryError(f'{source}: the recorder died before its first chunk was '
                               f'complete ({size} bytes, cut at {stop}); the bag is lost')
    topics = [_bag_topic(channel, schemas, source) for channel in channels.values()]
    by_channel = dict(zip(channels, topics, strict=True))
    if compression is None:
        compression = 'zstd' if chunk_compression == 'zstd' else 'none'
    with BagRecorder(out, topics, overwrite=force, compression=compression) as bag:
        for message in messages:
            bag.write_raw(by_channel[message.channel_id], message.data, message.log_time,
                          message.publish_time)
    times = [message.log_time for message in messages]
    return RecoveredBag(path=Path(out), message_count=len(messages), chunk_count=chunks,
                        start_ns=min(times, default=0), end_ns=max(times, default=0),
                        kept_bytes=kept, file_bytes=size, stop=stop)


def _bag_topic(channel: Channel, schemas: dict[int, Schema], source: Path) -> BagTopic:
    """Return the bag topic of a rosbag2 MCAP channel (its type, offered QoS and hash)."""
    schema = schemas.get(channel.schema_id)
    try:
        profiles = yaml.safe_load(channel.metadata['offered_qos_profiles'])
        type_hash = channel.metadata['topic_type_hash']
    except (KeyError, yaml.YAMLError) as exc:
        raise BagRecoveryError(f'{source}: channel {channel.topic} has no rosbag2 metadata '
                               f'({exc}); only rosbag2 MCAP files can be recovered') from exc
    if schema is None or not isinstance(profiles, list) or len(profiles) != 1:
        raise BagRecoveryError(f'{source}: channel {channel.topic} lacks its schema or its '
                               'one offered QoS profile; only rosbag2 MCAP files can be '
                               'recovered')
    return BagTopic(channel.topic, schema.name, profiles[0], type_hash)


def main(argv: list[str] | None = None) -> int:
    """``larc_bag_recover PARTIAL --out BAG [--force]``: exit 1 with one line on an error."""
    parser = argparse.ArgumentParser(
        prog='larc_bag_recover',
        description='Write the complete chunks of a truncated MCAP bag (a recorder that was '
                    'killed) into a new, complete bag with its metadata.yaml.')
    parser.add_argument('partial', type=Path,
                        help='the .mcap file, or the directory holding it (.NAME.partial-*)')
    parser.add_argument('--out', type=Path, required=True, help='bag directory to write')
    parser.add_argument('--force', action='store_true', help='replace an existing --out')
    parser.add_argument('--compression', choices=('none', 'zstd'), default=None,
                        help="chunk compression of the new bag (default: the source's)")
    args = parser.parse_args(argv)
    try:
        recovered = recover_bag(args.partial, args.out, force=args.force,
                                compression=args.compression)
    except UserError as exc:
        print(f'larc_bag_recover: {exc}', file=sys.stderr)
        return 1
    how = ('the file was complete' if recovered.stop == 'footer'
           else f'reading stopped at {recovered.stop}')
    print(f'larc_bag_recover: {recovered.summary()} ({recovered.chunk_count} chunks; {how})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
