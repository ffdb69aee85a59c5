"""
Cost of the bag writer alone: a 600 s trial's messages written again, per message.

Flies the seed route once in the embedded runner, reads its bag into memory, then writes
those messages (already serialised, as the runner's encoders give them) into new bags with
:class:`~larc_recording.bag.BagRecorder`, several times per storage. Prints figures;
asserts nothing. Run with ``.venv/bin/python benchmarks/bench_bag.py [--compression zstd]``
(zstd: MCAP chunk compression; sqlite3 cannot compress and is left out then).
"""

from __future__ import annotations

import argparse
from pathlib import Path
import tempfile
import time

from larc_bringup.lockstep_recording import RECORDED_TOPICS
from larc_bringup.lockstep_runner import run_trial
from larc_bringup.trial_inputs import TrialSettings
from larc_common import topics
from larc_recording.bag import BagRecorder
from rosbags.rosbag2 import Reader

CONFIG = Path(__file__).resolve().parents[1] / 'config'
REPEATS = 3


def main() -> None:
    """Print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--compression', choices=('none', 'zstd'), default='none')
    compression = parser.parse_args().compression
    with tempfile.TemporaryDirectory() as tmp:
        source = Path(tmp) / 'source'
        run_trial(TrialSettings(sim_config=CONFIG / 'auv_sim.yaml',
                                guidance_config=CONFIG / 'larc_guidance.yaml',
                                controller_config=CONFIG / 'larc_dynamics_ctrl.yaml',
                                bag=source))
        specs = {topics.absolute_name(spec): spec for spec in RECORDED_TOPICS}
        with Reader(source) as reader:
            messages = [(specs[c.topic], raw, t) for c, t, raw in reader.messages()]
        size = sum(len(raw) for _, raw, _ in messages)
        print(f'{len(messages)} messages, {size / 1e6:.1f} MB of CDR')
        for storage in ('mcap', 'sqlite3') if compression == 'none' else ('mcap',):
            best_write = best_close = float('inf')
            for k in range(REPEATS if storage == 'mcap' else 1):
                start = time.perf_counter()
                bag = BagRecorder(Path(tmp) / f'{storage}{k}', RECORDED_TOPICS,
                                  storage=storage, compression=compression)
                write = bag.write_raw
                for spec, raw, stamp in messages:
                    write(spec, raw, stamp)
                written = time.perf_counter()
                path = bag.close()
                best_write = min(best_write, written - start)
                best_close = min(best_close, time.perf_counter() - written)
                bag_size = sum(p.stat().st_size for p in path.iterdir())
            print(f'{storage} ({compression}) write_raw '
                  f'{best_write / len(messages) * 1e6:5.2f} us per message ({best_write:.2f} s), '
                  f'close {best_close:.2f} s, '
                  f'bag {bag_size / 1e6:.1f} MB')


if __name__ == '__main__':
    main()
