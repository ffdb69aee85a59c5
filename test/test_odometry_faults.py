"""
Odometry faults in the embedded runner: what reaches the bag, what the loop does with it.

The graph's side (the same faults over DDS, the watchdog on a real clock) is
test_graph_faults.py; the fault model's own statistics are auv_sim_node's test_faults.py.
"""

import itertools
from pathlib import Path

from ilc_learner.trial import read_trial
from larc_bringup.lockstep_runner import run_trial, TrialResult
from larc_bringup.trial_inputs import TrialSettings
from larc_common import topics
from larc_recording.bag import jazzy_typestore
import numpy as np
import pytest
from rosbags.rosbag2 import Reader

pytestmark = pytest.mark.slow  # whole trials: seconds each

STEP_NS = 10_000_000


def fly(short_configs, bag: Path, **faults: float) -> TrialResult:
    return run_trial(TrialSettings(
        bag=bag, sim_config=short_configs['sim'], guidance_config=short_configs['guidance'],
        controller_config=short_configs['controller'],
        sim_overrides={f'faults.{name}': value for name, value in faults.items()}))


def recorded(bag: Path, names: tuple[str, ...] = (topics.ODOMETRY.name,
                                                  topics.WRENCH_COMMAND.name)
             ) -> dict[str, list[tuple[int, object]]]:
    """Return the messages of ``names`` as (header stamp [ns], message), in bag order."""
    typestore = jazzy_typestore()
    found: dict[str, list[tuple[int, object]]] = {name: [] for name in names}
    with Reader(bag) as reader:
        wanted = [c for c in reader.connections if c.topic.lstrip('/') in found]
        for connection, _, data in reader.messages(connections=wanted):
            msg = typestore.deserialize_cdr(data, connection.msgtype)
            stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            found[connection.topic.lstrip('/')].append((stamp, msg))
    return found


@pytest.fixture(scope='module')
def clean(short_configs, tmp_path_factory) -> Path:
    bag = tmp_path_factory.mktemp('clean') / 'clean'
    fly(short_configs, bag)
    return bag


def test_duplicated_odometry_reaches_the_bag_and_changes_nothing_else(short_configs, clean,
                                                                      tmp_path):
    result = fly(short_configs, tmp_path / 'dup', duplicate=0.2, seed=1)
    assert result.faults is not None and result.faults.duplicated > 1000
    messages, reference = recorded(tmp_path / 'dup'), recorded(clean)
    odometry = [stamp for stamp, _ in messages[topics.ODOMETRY.name]]
    assert len(odometry) == result.steps + 1 + result.faults.duplicated
    # One command per state, none for a repetition: the loop flew the fault-free trajectory.
    commands = messages[topics.WRENCH_COMMAND.name]
    assert len(commands) == result.steps + 1
    assert np.array_equal(read_trial(tmp_path / 'dup').position, read_trial(clean).position)
    assert [s for s, _ in commands] == [s for s, _ in reference[topics.WRENCH_COMMAND.name]]


def test_withheld_odometry_gets_no_command_and_late_odometry_arrives_out_of_order(
        short_configs, clean, tmp_path):
    result = fly(short_configs, tmp_path / 'late', drop=0.1, delay=0.1, delay_steps=2, seed=4)
    counts = result.faults
    assert counts is not None and counts.dropped > 400 and counts.delayed > 400
    messages = recorded(tmp_path / 'late')
    odometry = [stamp for stamp, _ in messages[topics.ODOMETRY.name]]
    commands = [stamp for stamp, _ in messages[topics.WRENCH_COMMAND.name]]
    late = [(before, stamp) for before, stamp in itertools.pairwise(odometry)
            if stamp < before]
    # Each late state arrives right behind the state two steps newer, with its own stamp.
    assert late and all(before - stamp == 2 * STEP_NS for before, stamp in late)
    assert len(late) == counts.delayed - counts.expired - counts.pending
    # Commands answer exactly the states that went out on time, each once.
    on_time = sorted(set(odometry) - {stamp for _, stamp in late})
    assert commands == on_time
    assert len(commands) == result.steps + 1 - counts.dropped - counts.delayed
    # The plant held the last command over the missing steps: another trajectory.
    position = read_trial(tmp_path / 'late').position
    assert not np.array_equal(position, read_trial(clean).position[:len(position)])


def test_an_outage_longer_than_stale_timeout_gets_the_watchdogs_zero_then_recovers(
        short_configs, tmp_path):
    fly(short_configs, tmp_path / 'outage', outage_start=20.0, outage_duration=0.45)
    messages = recorded(tmp_path / 'outage')
    odometry = {stamp for stamp, _ in messages[topics.ODOMETRY.name]}
    assert not odometry & set(range(20 * 10**9, 20_450_000_000, STEP_NS))
    commands = messages[topics.WRENCH_COMMAND.name]
    during = [(stamp, msg) for stamp, msg in commands if 20 * 10**9 <= stamp < 20_450_000_000]
    # The controller's watchdog: nothing for stale_timeout (0.2 s) after the last step at
    # 19.99 s, then zero wrench, again once the zero is more than 0.2 s old.
    assert [stamp for stamp, _ in during] == [20_200_000_000, 20_410_000_000]
    for _, msg in during:
        assert (msg.wrench.force.x, msg.wrench.torque.y, msg.wrench.torque.z) == (0.0, 0.0, 0.0)
    after = [msg for stamp, msg in commands if stamp >= 20_450_000_000]
    assert after[0].header.stamp.nanosec == 450_000_000 and after[0].wrench.force.x != 0.0
    trial = read_trial(tmp_path / 'outage')
    assert trial.t[-1] == pytest.approx(60.0)
