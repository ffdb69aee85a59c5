"""
The node graph for real: run_sil.sh --backend ros, each node its own process, over DDS.

Needs rclpy (scripts/setup.sh installs the Jazzy wheels); skipped with the reason elsewhere.
Each test runs in a DDS domain of its own so that nothing else on the machine joins in.
"""

import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
import time

from ilc_learner.learning import learn
from ilc_learner.metrics import trial_metrics
from ilc_learner.trial import read_trial
from ilc_learner.update import DEFAULT_GAIN, QFilter
from larc_bringup.cli import compare_main
import numpy as np
import pytest
from routes import write_twelve_second_route
import yaml

pytestmark = pytest.mark.slow  # whole trials or nodes over DDS: seconds each

pytest.importorskip('rclpy', reason='the node graph needs rclpy: run scripts/setup.sh')

ROOT = Path(__file__).resolve().parents[1]
RUN_SIL = ROOT / 'scripts' / 'run_sil.sh'
NODES = ('auv_sim_node', 'trajectory_publisher', 'ffc_los_guidance', 'larc_controller',
         'larc_recorder')
WINDOW = (5.0, 60.0)


def _env(domain: int) -> dict[str, str]:
    return {**os.environ, 'ROS_DOMAIN_ID': str(domain)}


def _run_sil(*args: str, domain: int, timeout: float = 300.0) -> subprocess.CompletedProcess:
    return subprocess.run(['bash', str(RUN_SIL), *args], env=_env(domain), timeout=timeout,
                          capture_output=True, text=True, check=False)


def test_graph_trial_flies_the_embedded_runners_loop(short_configs, tmp_path):
    """Separate processes, a complete MCAP bag, learnable, and the same errors as embedded."""
    bag = tmp_path / 'graph'
    result = _run_sil('--backend', 'ros', '--config-dir', str(short_configs['dir']),
                      '--out', str(bag), domain=61)
    assert result.returncode == 0, result.stderr[-3000:]
    started = [line for line in result.stderr.splitlines() if line.startswith('graph: /')]
    assert [Path(line.split()[1]).name for line in started] == list(NODES)
    for name in NODES:  # each its own process, with its own log
        assert (bag / 'logs' / f'{name}.log').is_file()
    assert not list(tmp_path.glob('.graph*')), 'no staging directory left behind'

    mcap_reader = pytest.importorskip('mcap.reader')
    with (bag / 'graph.mcap').open('rb') as stream:
        summary = mcap_reader.make_reader(stream).get_summary()
    topics = {channel.topic for channel in summary.channels.values()}
    assert {'/auv/odometry', '/auv/reference', '/auv/wrench_command', '/clock'} <= topics

    trial = read_trial(bag)
    assert trial.t[0] == 0.0 and trial.t[-1] == pytest.approx(60.0)
    # Lockstep: every step waits for the command of its own odometry, none is late; the
    # latency is the stack's round trip, reported in the trial's line and in the logs.
    timing = json.loads((bag / 'logs' / 'auv_sim_node.timing.json').read_text())
    assert timing['steps'] >= 6000 and timing['late_steps'] == 0
    assert timing['answered'] >= timing['steps']
    assert 0.0 < timing['latency_p50'] <= timing['latency_p99'] <= timing['latency_max']
    assert 'odometry-to-wrench latency p50 ' in result.stdout
    assert f"late steps 0 of {timing['steps']} (0.00 %)" in result.stdout
    # Through the same script, so both executors run in the same Python and numpy (the
    # compatibility pass runs this test under other versions than run_sil.sh's .venv).
    result = _run_sil('--backend', 'embedded', '--config-dir', str(short_configs['dir']),
                      '--out', str(tmp_path / 'embedded'), domain=61)
    assert result.returncode == 0, result.stderr[-3000:]
    embedded_trial = read_trial(tmp_path / 'embedded')
    # Lockstep flies the embedded runner's loop: the same odometry at the same stamps, to
    # the last bit.
    assert np.array_equal(trial.t, embedded_trial.t)
    assert np.array_equal(trial.position, embedded_trial.position)
    graph_totals = trial_metrics(trial, WINDOW)
    embedded_totals = trial_metrics(embedded_trial, WINDOW)
    for kind in ('mae', 'mse'):
        assert graph_totals[kind]['total'] == pytest.approx(embedded_totals[kind]['total'],
                                                            rel=0.10)
    learn(bag, tmp_path / 'k1.profile.csv', previous_path=None,
          config=short_configs['guidance'], gain=DEFAULT_GAIN, q_filter=QFilter('unity'), dt=0.01,
          force=False)
    assert (tmp_path / 'k1.profile.csv').stat().st_size > 0


@pytest.mark.orchestration
def test_a_real_time_trial_reports_its_latency_and_late_steps(short_configs, tmp_path):
    """On the wall clock, as a vehicle runs, steps that used an older command are counted."""
    config = tmp_path / 'config'
    shutil.copytree(short_configs['dir'], config)
    guidance = (config / 'larc_guidance.yaml').read_text()
    assert 'helix_duration: 40.0' in guidance
    (config / 'larc_guidance.yaml').write_text(guidance.replace('helix_duration: 40.0',
                                                                'helix_duration: 2.0'))
    bag = tmp_path / 'rt'
    result = _run_sil('--backend', 'ros', '--real-time-factor', '1', '--config-dir',
                      str(config), '--out', str(bag), domain=62)
    assert result.returncode == 0, result.stderr[-3000:]
    timing = json.loads((bag / 'logs' / 'auv_sim_node.timing.json').read_text())
    # The wall clock does not wait: 22 s of route is about 2200 steps whatever the stack did
    # (the simulator stops first, within a few steps of the route's end).
    assert 2150 <= timing['steps'] <= 2400
    assert 0 <= timing['late_steps'] <= timing['steps']
    assert timing['answered'] <= timing['steps'] + 1
    assert 0.0 < timing['latency_p50'] <= timing['latency_p99'] <= timing['latency_max']
    late = timing['late_steps']
    assert f"late steps {late} of {timing['steps']}" in result.stdout
    log = (bag / 'logs' / 'auv_sim_node.log').read_text()
    assert f"{timing['steps']} steps: odometry-to-wrench latency p50" in log


@pytest.mark.orchestration
def test_graph_flies_the_command_delay_and_the_actuator_lag_as_embedded(short_configs,
                                                                        tmp_path):
    """The latency options reach the simulator and controller nodes: the same trajectory."""
    latency = ('--command-delay', '2', '--actuator-time-constant', '0.05')
    trials = {}
    for backend in ('ros', 'embedded'):
        result = _run_sil('--backend', backend, '--config-dir', str(short_configs['dir']),
                          *latency, '--out', str(tmp_path / backend), domain=66)
        assert result.returncode == 0, result.stderr[-3000:]
        assert 'plant latency: command delay 2 steps (20 ms), actuator time constant 0.05 s; ' \
            'the controllers are configured for 2 steps and 0.05 s' in result.stdout
        trials[backend] = read_trial(tmp_path / backend)
        metadata = yaml.safe_load((tmp_path / backend / 'metadata.yaml').read_text())
        assert metadata['rosbag2_bagfile_information']['custom_data'] == {
            'auv_sim_node.command_delay_steps': '2',
            'auv_sim_node.actuator_time_constant': '0.05'}, backend
    assert np.array_equal(trials['ros'].t, trials['embedded'].t)
    assert np.array_equal(trials['ros'].position, trials['embedded'].position)
    prompt = _run_sil('--backend', 'embedded', '--config-dir', str(short_configs['dir']),
                      '--out', str(tmp_path / 'prompt'), domain=66)
    assert prompt.returncode == 0, prompt.stderr[-3000:]
    assert not np.array_equal(read_trial(tmp_path / 'prompt').position,
                              trials['embedded'].position)
    # Without the controllers' latency (ARC's predictor) the same plant flies otherwise.
    unknown = _run_sil('--backend', 'embedded', '--config-dir', str(short_configs['dir']),
                       *latency, '--latency-unknown', '--out', str(tmp_path / 'unknown'),
                       domain=66)
    assert unknown.returncode == 0, unknown.stderr[-3000:]
    assert not np.array_equal(read_trial(tmp_path / 'unknown').position,
                              trials['embedded'].position)


def test_graph_refuses_an_existing_out_and_leaves_it_alone(short_configs, tmp_path):
    bag = tmp_path / 'old'
    bag.mkdir()
    (bag / 'keep.txt').write_text('old trial')
    result = _run_sil('--backend', 'ros', '--config-dir', str(short_configs['dir']),
                      '--out', str(bag), domain=62, timeout=60.0)
    assert result.returncode == 1
    assert 'exists' in result.stderr.strip().splitlines()[-1]
    assert 'Traceback' not in result.stderr
    assert [p.name for p in bag.iterdir()] == ['keep.txt']


def test_bad_input_is_refused_before_any_node_starts(short_configs, tmp_path):
    bag = tmp_path / 'bad'
    result = _run_sil('--backend', 'ros', '--config-dir', str(short_configs['dir']),
                      '--controller', 'larc', '--profile', str(tmp_path / 'missing.csv'),
                      '--out', str(bag), domain=63, timeout=60.0)
    assert result.returncode == 1
    assert 'missing.csv' in result.stderr.strip().splitlines()[-1]
    assert 'Traceback' not in result.stderr and 'graph: /' not in result.stderr
    assert not bag.exists()


@pytest.mark.orchestration
def test_a_node_that_dies_is_named_with_its_status_and_log(short_configs, tmp_path):
    bag = tmp_path / 'died'
    trial = subprocess.Popen(
        ['bash', str(RUN_SIL), '--backend', 'ros', '--config-dir', str(short_configs['dir']),
         '--out', str(bag)], env=_env(66), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True)
    try:
        deadline = time.monotonic() + 60.0
        victim = None
        while victim is None and time.monotonic() < deadline:
            time.sleep(0.5)
            # The trial's processes carry its staging directory in their command lines.
            found = subprocess.run(['pgrep', '-f', f'larc_controller .*{tmp_path}'],
                                   capture_output=True, text=True, check=False).stdout.split()
            victim = int(found[0]) if found else None
        assert victim is not None, 'the controller never started'
        # Once the trial flies (the simulator's log says so; start-up takes seconds when
        # the machine is busy), and a little into it.
        def flying() -> bool:
            return any('starting the trial at t = 0' in log.read_text() for log in
                       tmp_path.glob(f'.{bag.name}.run-*/logs/auv_sim_node.log'))

        while not flying() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert flying(), 'the trial never started'
        time.sleep(1.0)
        os.kill(victim, 9)
        _, stderr = trial.communicate(timeout=120.0)
    finally:
        if trial.poll() is None:
            trial.kill()
    assert trial.returncode == 1
    last = stderr.strip().splitlines()[-1]
    # The dead node is named first, with its status and log. A peer may be named after it:
    # Fast DDS can hold another participant's shutdown while the dead one's lease runs, and
    # the supervisor then reports the escalation it needed rather than hide it.
    assert 'the trial failed: larc_controller was killed by SIGKILL' in last
    assert str(bag / 'logs' / 'larc_controller.log') in last
    # The bag up to that moment stays readable: the recorder was stopped, not killed.
    from rosbags.rosbag2 import Reader

    with Reader(bag) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        end_s = reader.end_time * 1e-9
    assert counts['/auv/odometry'] > 0 and counts['/auv/wrench_command'] > 0
    assert end_s < 60.0, 'the bag ends where the controller died, before the 60 s route'


def _vehicle_route(short_configs, tmp_path) -> Path:
    """Write a 12 s route in a 2 m cage: flown on the wall clock, so kept short."""
    return write_twelve_second_route(short_configs, tmp_path / 'vehicle_config',
                                     disturbed=False)


@pytest.mark.orchestration
def test_vehicle_trial_with_the_simulator_as_stand_in_driver(short_configs, tmp_path):
    config = _vehicle_route(short_configs, tmp_path)
    driver_params = tmp_path / 'driver.yaml'
    driver_params.write_text('/auv_sim_node:\n  ros__parameters:\n    publish_clock: false\n'
                             '    use_sim_time: false\n    real_time_factor: 1.0\n')
    driver = subprocess.Popen(
        [str(Path(sys.executable).with_name('auv_sim_node')), '--ros-args', '--params-file',
         str(config / 'auv_sim.yaml'), '--params-file', str(driver_params)],
        env=_env(64), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(1.0)
        bag = tmp_path / 'vehicle'
        result = _run_sil('--backend', 'ros', '--vehicle', '--config-dir', str(config),
                          '--out', str(bag), domain=64, timeout=120.0)
        assert result.returncode == 0, result.stderr[-3000:]
        names = [Path(line.split()[1]).name for line in result.stderr.splitlines()
                 if line.startswith('graph: /')]
        assert 'auv_sim_node' not in names and 'larc_recorder' in names
        trial = read_trial(bag)
        # The publisher's wall-clock ticks fall anywhere within a step of the route's end.
        assert trial.t[-1] == pytest.approx(12.0, abs=0.02)
        learn(bag, tmp_path / 'k1.profile.csv', previous_path=None,
              config=config / 'larc_guidance.yaml', gain=DEFAULT_GAIN,
              q_filter=QFilter('unity'), dt=0.01, force=False)
    finally:
        driver.terminate()
        driver.wait(timeout=10)


@pytest.mark.orchestration
def test_vehicle_trial_without_a_driver_says_so(short_configs, tmp_path):
    config = _vehicle_route(short_configs, tmp_path)
    bag = tmp_path / 'nodriver'
    result = _run_sil('--backend', 'ros', '--vehicle', '--driver-timeout', '2.0',
                      '--config-dir', str(config), '--out', str(bag), domain=65,
                      timeout=60.0)
    assert result.returncode == 1
    last = result.stderr.strip().splitlines()[-1]
    assert 'trajectory_publisher exited with status 1' in last
    assert 'no auv/odometry within 2 s' in last


@pytest.mark.orchestration
def test_compare_in_the_graph_flies_the_model_error_as_embedded(short_configs, tmp_path,
                                                                 monkeypatch):
    """RC, which the 30 % model error hurts most, gives the embedded runner's Table 3 row."""
    monkeypatch.setenv('ROS_DOMAIN_ID', '67')
    totals = {}
    for backend in ('ros', 'embedded'):
        out = tmp_path / backend
        assert compare_main(['--backend', backend, '--controllers', 'rc', '--out', str(out),
                             '--config-dir', str(short_configs['dir']), '--window', '5', '60',
                             '--quiet']) == 0
        document = json.loads((out / 'table3.json').read_text())
        totals[backend] = document['controllers']['RC']
    for kind in ('mae', 'mse'):
        assert totals['ros'][kind]['total'] == pytest.approx(totals['embedded'][kind]['total'],
                                                             rel=0.02)


@pytest.mark.orchestration
def test_a_recorder_killed_mid_trial_leaves_its_complete_chunks_in_the_bag(short_configs,
                                                                         tmp_path):
    from larc_recording.bag import jazzy_typestore
    from rosbags.highlevel import AnyReader

    bag = tmp_path / 'killed'
    trial = subprocess.Popen(
        ['bash', str(RUN_SIL), '--backend', 'ros', '--config-dir', str(short_configs['dir']),
         '--bag-compression', 'zstd', '--out', str(bag)], env=_env(67),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60.0
        partials: list[Path] = []
        while not partials and time.monotonic() < deadline:
            time.sleep(0.5)
            partials = list(tmp_path.glob('.killed.partial-*/killed/killed.mcap'))
        assert partials, 'the recorder never started its bag'
        # Wait for a few 1 MiB chunks (of uncompressed records) to reach the file.
        while partials[0].stat().st_size < 600_000 and time.monotonic() < deadline + 60.0:
            time.sleep(0.5)
        found = subprocess.run(['pgrep', '-f', f'larc_recorder .*{tmp_path}'],
                               capture_output=True, text=True, check=False).stdout.split()
        assert found, 'the recorder is not running'
        os.kill(int(found[0]), 9)
        _, stderr = trial.communicate(timeout=120.0)
    finally:
        if trial.poll() is None:
            trial.kill()
    assert trial.returncode == 1
    last = stderr.strip().splitlines()[-1]
    assert 'the trial failed: larc_recorder was killed by SIGKILL' in last
    assert 'recorder killed by SIGKILL; recovered ' in last
    assert last.rstrip().endswith(f's, into {bag}')
    assert not list(tmp_path.glob('.killed*')), 'the staging directories are gone'
    assert (bag / 'logs' / 'larc_recorder.log').is_file()
    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        count = sum(1 for _ in reader.messages())
    assert f'recovered {count} messages, 0.0-' in last
    trial_read = read_trial(bag)
    assert trial_read.t[0] == 0.0 and 0.0 < trial_read.t[-1] < 60.0
    # Up to the kill, the recovered odometry is the lockstep trajectory, to the last bit.
    result = _run_sil('--backend', 'embedded', '--config-dir', str(short_configs['dir']),
                      '--out', str(tmp_path / 'embedded'), domain=67)
    assert result.returncode == 0, result.stderr[-3000:]
    embedded_trial = read_trial(tmp_path / 'embedded')
    n = len(trial_read.t)
    assert np.array_equal(trial_read.t, embedded_trial.t[:n])
    assert np.array_equal(trial_read.position, embedded_trial.position[:n])
