"""The supervisor's recovery of a killed recorder's bag, without starting any node."""

from pathlib import Path
import time

from larc_bringup.graph import recover_killed_recorder
from larc_common import conversions as cv
from larc_common import topics
from larc_recording import bag as bag_module
from larc_recording.bag import BagRecorder
import pytest
from rosbags.rosbag2 import Reader


def _staging_with_cut_bag(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Leave what a recorder killed mid-trial leaves: a staging dir with a cut MCAP."""
    monkeypatch.setattr(bag_module, 'CHUNK_SIZE', 2**12)
    with BagRecorder(tmp_path / 'complete', [topics.CLOCK]) as bag:
        for k in range(1000):
            bag.write(topics.CLOCK, cv.clock_msg(bag.types, k * 0.01), k * 10_000_000)
    data = (tmp_path / 'complete' / 'complete.mcap').read_bytes()
    partial = tmp_path / '.trial.partial-1234abcd' / 'trial'
    partial.mkdir(parents=True)
    (partial / 'trial.mcap').write_bytes(data[:len(data) // 2])
    return partial.parent


def test_a_killed_recorders_chunks_are_recovered_into_the_trial_bag(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    since = time.time()
    _staging_with_cut_bag(tmp_path, monkeypatch)
    line = recover_killed_recorder(tmp_path / 'trial', 'SIGKILL', since)
    with Reader(tmp_path / 'trial') as reader:
        count = reader.message_count
        end = reader.end_time
    assert 0 < count < 1000
    trial = tmp_path / 'trial'
    assert line == (f'recorder killed by SIGKILL; recovered {count} messages, '
                    f'0.0-{(end - 1) * 1e-9:.1f} s, into {trial}')
    assert sorted(p.name for p in tmp_path.iterdir()) == ['complete', 'trial']


def test_a_killed_recorder_without_a_complete_chunk_says_the_bag_is_lost(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    since = time.time()
    staging = _staging_with_cut_bag(tmp_path, monkeypatch)
    mcap = staging / 'trial' / 'trial.mcap'
    mcap.write_bytes(mcap.read_bytes()[:100])
    line = recover_killed_recorder(tmp_path / 'trial', 'SIGKILL', since)
    assert line.startswith('recorder killed by SIGKILL; ')
    assert 'the recorder died before its first chunk was complete' in line
    assert line.endswith(f'the bag is lost (kept in {staging})')
    assert not (tmp_path / 'trial').exists()
    staging_gone = tmp_path / 'other'
    assert recover_killed_recorder(staging_gone, 'SIGSEGV', since) == (
        f'recorder killed by SIGSEGV; the bag is lost: it left no staging directory beside '
        f'{staging_gone}')
