"""
Odometry faults in the running graph: run_sil.sh --backend ros with the fault options.

Lockstep with dropped, late and duplicated odometry flies the embedded runner's faulted
loop to the last bit; an outage longer than the controller's stale_timeout gets the
watchdog's zero wrench on the real node clock, then control resumes.
"""

import os
from pathlib import Path
import re
import subprocess

from ilc_learner.trial import read_trial
import numpy as np
import pytest
from routes import write_twelve_second_route
from test_odometry_faults import recorded

# Whole trials over DDS: tens of seconds each.
pytestmark = [pytest.mark.slow, pytest.mark.orchestration]

pytest.importorskip('rclpy', reason='the node graph needs rclpy: run scripts/setup.sh')

ROOT = Path(__file__).resolve().parents[1]
RUN_SIL = ROOT / 'scripts' / 'run_sil.sh'
# One step late: the late state's own reference may still be guidance's newest when it
# arrives, the case where acting on it would race the newer state to the controller.
FAULTS = ['--odometry-drop', '0.05', '--odometry-delay', '0.05', '--odometry-delay-steps', '1',
          '--odometry-duplicate', '0.05', '--fault-seed', '3']


def _run_sil(*args: str, domain: int) -> subprocess.CompletedProcess:
    return subprocess.run(['bash', str(RUN_SIL), *args],
                          env={**os.environ, 'ROS_DOMAIN_ID': str(domain)}, timeout=300.0,
                          capture_output=True, text=True, check=False)


@pytest.fixture(scope='module')
def route(short_configs, tmp_path_factory) -> Path:
    """Return a config directory of a 12 s route in a 2 m cage, disturbed from t = 0."""
    return write_twelve_second_route(short_configs, tmp_path_factory.mktemp('faults_route'),
                                     disturbed=True)


def test_faulted_lockstep_flies_the_embedded_runners_faulted_loop(route, tmp_path):
    runs = {}
    for backend in ('ros', 'embedded'):
        result = _run_sil('--backend', backend, '--config-dir', str(route), *FAULTS,
                          '--out', str(tmp_path / backend), domain=68)
        assert result.returncode == 0, result.stderr[-3000:]
        runs[backend] = result.stdout
    # Both executors drew the same faults from the seed. The graph's simulator may take a
    # step or two after the route's end before it is stopped, so its counts may run ahead.
    embedded_counts = _numbers(runs['embedded'], 'odometry faults: ')
    graph_counts = _numbers(runs['ros'], 'odometry faults: ')
    assert embedded_counts[0] > 0 and embedded_counts[1] > 0 and embedded_counts[4] > 0
    for index in (0, 1, 2, 4, 5):  # dropped, delayed, lost, duplicated, states (not held)
        assert 0 <= graph_counts[index] - embedded_counts[index] <= 2
    names = ('auv/odometry', 'auv/velocity_setpoint', 'auv/wrench_command')
    graph, embedded = (recorded(tmp_path / b, names) for b in ('ros', 'embedded'))
    # The same odometry in the same order, late and repeated messages included, and one
    # setpoint and one command for each state that went out on time: no step twice, none
    # on late data.
    odometry = [s for s, _ in embedded['auv/odometry']]
    assert [s for s, _ in graph['auv/odometry']][:len(odometry)] == odometry
    for name in names[1:]:
        wanted = [s for s, _ in embedded[name]]
        assert [s for s, _ in graph[name]][:len(wanted)] == wanted, name
    commands = [s for s, _ in embedded['auv/wrench_command']]
    trial, reference = read_trial(tmp_path / 'ros'), read_trial(tmp_path / 'embedded')
    # The graph's extra steps may release the route's last state late, after the end.
    n = len(reference.t)
    assert len(trial.t) - n in (0, 1)
    assert np.array_equal(trial.t[:n], reference.t)
    assert np.array_equal(trial.position[:n], reference.position)
    # What the controller's step rule made of it: every repeated or late message ignored,
    # no late step, no watchdog step.
    steps, late, ignored, watchdog = _numbers(runs['ros'], 'steps: ')
    assert 0 <= steps - len(commands) <= 1 and late == 0 and watchdog == 0
    assert 0 <= ignored - (len(odometry) - len(commands)) <= 2


def _numbers(output: str, marker: str) -> list[int]:
    """Return the integers of the one line of ``output`` that starts with ``marker``."""
    lines = [line for line in output.splitlines() if line.startswith(marker)]
    assert len(lines) == 1, output
    return [int(n) for n in re.findall(r'\d+', lines[0])]


def test_an_outage_past_stale_timeout_gets_the_watchdogs_zero_and_control_resumes(
        route, tmp_path):
    bag = tmp_path / 'outage'
    result = _run_sil('--backend', 'ros', '--config-dir', str(route), '--odometry-outage',
                      '5.0', '0.45', '--out', str(bag), domain=69)
    assert result.returncode == 0, result.stderr[-3000:]
    assert 'odometry faults: 45 dropped' in result.stdout
    commands = recorded(bag)['auv/wrench_command']
    begin, end = 5_000_000_000, 5_450_000_000
    assert not {s for s, _ in recorded(bag)['auv/odometry']} & set(
        range(begin, end, 10_000_000))
    during = [msg for stamp, msg in commands if begin <= stamp < end]
    # The watchdog (a timer on sim time, every stale_timeout / 2) commands zero once the
    # last step (4.99 s) is more than stale_timeout = 0.2 s old.
    assert during, 'no command during the outage: the watchdog did not fire'
    for msg in during:
        assert (msg.wrench.force.x, msg.wrench.torque.y, msg.wrench.torque.z) == (0.0, 0.0, 0.0)
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        assert 5.19 < stamp < 5.45
    after = [msg for stamp, msg in commands if stamp >= end]
    assert after and after[0].header.stamp.nanosec == 450_000_000
    assert after[0].wrench.force.x != 0.0  # control resumed on the first odometry
    log = (bag / 'logs' / 'larc_controller.log').read_text()
    stale = log.index('odometry stale: zero wrench')
    assert log.index('inputs valid: controlling', stale) > stale
    assert read_trial(bag).t[-1] == pytest.approx(12.0)
