"""Recovery of a truncated MCAP bag: the messages of its complete chunks, no more, no less."""

import itertools
from pathlib import Path
import struct

from larc_common import conversions as cv
from larc_common import topics
from larc_common.files import OutputExistsError
from larc_common.state import VehicleState
from larc_recording import bag as bag_module
from larc_recording.bag import BagRecorder, jazzy_typestore
from larc_recording.recover import BagRecoveryError, main, recover_bag
from mcap.reader import make_reader
import pytest
from rosbags.highlevel import AnyReader
import yaml

TOPICS = [topics.CLOCK, topics.ODOMETRY, topics.PATH]
STEP_NS = 10_000_000
SMALL_CHUNK = 2**14  # a chunk every 40 or so steps, so a small file holds many


def _complete_bag(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, compression: str = 'none',
                  n: int = 200) -> Path:
    """Record ``n`` steps of clock and odometry (distinct, rising log times); return the MCAP."""
    monkeypatch.setattr(bag_module, 'CHUNK_SIZE', SMALL_CHUNK)
    path = tmp_path / 'source'
    with BagRecorder(path, TOPICS, compression=compression) as bag:
        for k in range(n):
            t = k * STEP_NS * 1e-9
            state = VehicleState(t=t, eta=(t, 0.0, 1.0, 0.0, 0.1), nu=(1.0, 0.0, 0.0, 0.0, 0.0))
            bag.write(topics.CLOCK, cv.clock_msg(bag.types, t), k * STEP_NS)
            bag.write(topics.ODOMETRY, cv.odometry_msg(bag.types, state), k * STEP_NS + 1)
    return path / 'source.mcap'


def _record_offsets(data: bytes) -> list[int]:
    """Start of each record after the magic, and the end of the last one (opcode, length)."""
    offsets, offset = [], 8
    while offset < len(data) - 8:
        offsets.append(offset)
        offset += 9 + struct.unpack_from('<Q', data, offset + 1)[0]
    return [*offsets, offset]


def _expected(source: Path, cut: int) -> list[tuple[str, int, bytes]]:
    """Return the messages of the chunks that end by ``cut``, from the complete file."""
    with source.open('rb') as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None
        ends = [index.message_end_time for index in summary.chunk_indexes
                if index.chunk_start_offset + index.chunk_length <= cut]
        last = max(ends, default=-1)
        return [(channel.topic, message.log_time, message.data)
                for _, channel, message in reader.iter_messages(log_time_order=False)
                if message.log_time <= last]


def _read(bag: Path) -> list[tuple[str, int, bytes]]:
    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        return [(connection.topic, t, raw) for connection, t, raw in reader.messages()]


@pytest.mark.slow
def test_cuts_at_every_record_boundary_and_inside_records_recover_the_complete_chunks(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    source = _complete_bag(tmp_path, monkeypatch)
    data = source.read_bytes()
    offsets = _record_offsets(data)
    assert len(offsets) > 20  # header, chunks, message indexes, metadata, summary, footer
    cuts = sorted({cut for start, end in itertools.pairwise(offsets)
                   for cut in (start, start + 1, start + 9, (start + end) // 2, end - 1)
                   if cut < len(data)} | {len(data)})
    first_chunk_end = offsets[2]  # the header, then the first chunk (schemas and channels)
    counts = set()
    for cut in cuts:
        partial = tmp_path / f'cut{cut}.mcap'
        partial.write_bytes(data[:cut])
        out = tmp_path / f'bag{cut}'
        if cut < first_chunk_end:
            with pytest.raises(BagRecoveryError, match='the bag is lost'):
                recover_bag(partial, out)
            assert not out.exists()
            continue
        recovered = recover_bag(partial, out)
        expected = _expected(source, cut)
        assert _read(out) == sorted(expected, key=lambda m: m[1]), cut
        assert recovered.message_count == len(expected)
        assert recovered.end_ns == max(t for _, t, _ in expected)
        if cut == len(data):
            assert recovered.stop == 'footer'
        else:
            assert recovered.stop.startswith('a record cut at byte')
        counts.add(len(expected))
        info = yaml.safe_load((out / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
        assert info['message_count'] == len(expected)
        assert [t['message_count'] for t in info['topics_with_message_count']] == [
            sum(1 for m in expected if m[0] == name) for name in ('/clock', '/auv/odometry',
                                                                  '/auv/path')]
    assert len(counts) > 5 and max(counts) == 400


def test_a_zstd_bag_recovers_into_a_zstd_bag(tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    source = _complete_bag(tmp_path, monkeypatch, compression='zstd', n=2000)
    data = source.read_bytes()
    partial = tmp_path / '.trial.partial-0000' / 'trial'
    partial.mkdir(parents=True)
    cut = len(data) // 2
    (partial / 'trial.mcap').write_bytes(data[:cut])
    recovered = recover_bag(partial.parent, tmp_path / 'trial')
    expected = _expected(source, cut)
    assert 0 < len(expected) < 4000
    assert _read(tmp_path / 'trial') == expected
    assert recovered.chunk_count > 1
    with (tmp_path / 'trial' / 'trial.mcap').open('rb') as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    assert {index.compression for index in summary.chunk_indexes} == {'zstd'}


def test_the_command_refuses_an_existing_out_unless_forced_and_says_what_it_recovered(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    source = _complete_bag(tmp_path, monkeypatch)
    data = source.read_bytes()
    partial = tmp_path / 'partial.mcap'
    partial.write_bytes(data[:len(data) // 2])
    out = tmp_path / 'out'
    out.mkdir()
    assert main([str(partial), '--out', str(out)]) == 1
    assert capsys.readouterr().err.strip().endswith('exists; pass --force to replace it or '
                                                    'choose another --out')
    assert list(out.iterdir()) == []
    assert main([str(partial), '--out', str(out), '--force']) == 0
    expected = _expected(source, len(data) // 2)
    line = capsys.readouterr().out.strip()
    assert line.startswith(f'larc_bag_recover: recovered {len(expected)} messages, 0.0-'
                           f'{max(t for _, t, _ in expected) * 1e-9:.1f} s, into {out} (')
    assert 'reading stopped at a record cut at byte' in line
    assert _read(out) == sorted(expected, key=lambda m: m[1])
    assert sorted(p.name for p in tmp_path.iterdir()) == ['out', 'partial.mcap', 'source']


def test_what_is_no_mcap_or_holds_no_complete_chunk_is_lost_in_one_line(
        tmp_path: Path) -> None:
    text = tmp_path / 'notes.mcap'
    text.write_text('not a bag')
    with pytest.raises(BagRecoveryError, match=r'is no MCAP file .* the bag is lost'):
        recover_bag(text, tmp_path / 'a')
    (tmp_path / 'a_dir_without').mkdir()
    with pytest.raises(BagRecoveryError, match='holds no MCAP file'):
        recover_bag(tmp_path / 'a_dir_without', tmp_path / 'b')
    with pytest.raises(OutputExistsError):
        recover_bag(text, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ['a_dir_without', 'notes.mcap']
