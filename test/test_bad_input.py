"""
Every bad input is refused in one line that names the problem and the fix (issue 13).

Each case runs a command line in-process through its ``main(argv)`` and checks: the exit
status (1 for an unusable input, argparse's 2 for a bad option value), one line on stderr
``prog: problem; fix`` (argparse: its usage, then ``prog: error: ...``), and that the working
directory, where every output would go, holds exactly the same files, byte for byte, after.
Two cases run through the installed console scripts, to prove no traceback reaches a user.
"""

from collections.abc import Callable
import hashlib
from pathlib import Path
import shutil
import subprocess
import sys

from auv_sim_node import demo
from ilc_learner import cli as learn_cli
from larc_bringup.cli import campaign_main, compare_main, trial_main
from larc_bringup.trial_inputs import load_trial_inputs, TrialSettings
from larc_common import topics
from larc_guidance.profile import FeedforwardProfile, ProfileMetadata, save_profile
from larc_recording.bag import jazzy_typestore
import numpy as np
import pytest
from rosbags.highlevel import AnyReader

SEED_CONFIG = Path(__file__).resolve().parents[1] / 'config'
SEED_FILES = {'sim_config': SEED_CONFIG / 'auv_sim.yaml',
              'guidance_config': SEED_CONFIG / 'larc_guidance.yaml',
              'controller_config': SEED_CONFIG / 'larc_dynamics_ctrl.yaml'}

Main = Callable[[list[str]], int]
PROGS: dict[str, tuple[Main, str]] = {
    'learn': (learn_cli.main, 'learn'), 'run_sil': (trial_main, 'run_sil.sh'),
    'campaign': (campaign_main, 'campaign.sh'), 'compare': (compare_main, 'compare.sh'),
    'plant_demo': (demo.main, 'plant_demo')}


@pytest.fixture(scope='module')
def workspace(tmp_path_factory, short_configs) -> Path:
    """
    Return a folder laid out as a user's runs: configs, a bag, a profile, a file, a folder.

    ``cfg/`` holds the 60 s route's parameter files, ``mpc/`` the same with an unknown
    ``controller_type``, ``pid/`` with ``controller_type: pid``, ``unsafe/`` without the
    cage radius, the simulator's step and thrust limit and the controller's surge inertia,
    ``k0/`` a bag flown on the 60 s route and ``seed_route.profile.csv`` a profile of the
    seed's 600 s route.
    """
    root = tmp_path_factory.mktemp('runs')
    shutil.copytree(short_configs['dir'], root / 'cfg')
    for kind in ('mpc', 'pid'):
        shutil.copytree(root / 'cfg', root / kind)
        controller = root / kind / 'larc_dynamics_ctrl.yaml'
        text = controller.read_text()
        assert 'controller_type: arc ' in text
        controller.write_text(text.replace('controller_type: arc ', f'controller_type: {kind} '))
    shutil.copytree(root / 'cfg', root / 'unsafe')
    for name, lines in (('larc_guidance.yaml', ['      cage_radius: 9.7 ']),
                        ('auv_sim.yaml', ['    dt: 0.01 ', '      tau1_max: 13.166 ']),
                        ('larc_dynamics_ctrl.yaml', ['      m11: 4.5135 '])):
        path = root / 'unsafe' / name
        text = path.read_text()
        for line in lines:
            assert text.count(line) == 1, line
            start = text.index(line)
            text = text[:start] + text[text.index('\n', start) + 1:]
        path.write_text(text)
    (root / 'half').mkdir()
    shutil.copy(root / 'cfg' / 'larc_guidance.yaml', root / 'half')
    assert trial_main(['--backend', 'embedded', '--quiet', '--config-dir', str(root / 'cfg'),
                       '--out', str(root / 'k0')]) == 0
    (root / 'a_file').write_text('not a bag, not a profile\n')
    (root / 'a_folder').mkdir()
    profile = root / 'seed_route.profile.csv'
    seed_id = load_trial_inputs(TrialSettings(**SEED_FILES)).trajectory.trajectory_id
    save_profile(profile, FeedforwardProfile(np.array([0.0, 600.0]), np.zeros((2, 3)),
                                             ProfileMetadata(iteration=1,
                                                             trajectory_id=seed_id)))
    return root


def _snapshot(root: Path) -> dict[str, str]:
    """Every path under ``root`` with the SHA-256 of its content ('dir' for a directory)."""
    return {str(path.relative_to(root)): 'dir' if path.is_dir() else
            hashlib.sha256(path.read_bytes()).hexdigest() for path in sorted(root.rglob('*'))}


def _refused(prog: str, argv: list[str], root: Path, capsys,
             monkeypatch) -> tuple[int, str]:
    """Run ``prog`` in ``root``; return its exit status and its one error line."""
    main, usage_prog = PROGS[prog]
    monkeypatch.chdir(root)
    before = _snapshot(root)
    capsys.readouterr()
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse
        status = int(exc.code or 0)
    err = capsys.readouterr().err
    assert _snapshot(root) == before, 'a refused command wrote or changed an output'
    assert 'Traceback' not in err
    lines = err.splitlines()
    if status == 2:
        assert lines[0].startswith(f'usage: {usage_prog}')
        assert lines[-1].startswith(f'{usage_prog}: error: ')
        return status, lines[-1]
    assert len(lines) == 1, err
    assert lines[0].startswith(f'{prog}: ')
    return status, lines[0]


LEARN = ['k0', '--config', 'cfg/larc_guidance.yaml']
TRIAL = ['--backend', 'embedded', '--quiet', '--config-dir', 'cfg']
CAMPAIGN = ['--quiet', '--iterations', '1', '--config-dir', 'cfg', '--window', '0', '60']
DEMO = ['--config', 'cfg/auv_sim.yaml']
COMPARE = ['--quiet', '--jobs', '1', '--controllers', 'pid', '--config-dir', 'cfg',
           '--window', '0', '60']

CASES = [
    # learn --out: the user's report, and its relatives.
    pytest.param('learn', [*LEARN, '--out', 'no/such/k1.profile.csv'], 1,
                 ['no/such does not exist', 'create the folder or choose another --out'],
                 id='learn-out-parent-missing'),
    pytest.param('learn', [*LEARN, '--out', 'a_folder', '--force'], 1,
                 ['a_folder is a directory; --force replaces files only'],
                 id='learn-out-directory-force'),
    pytest.param('learn', [*LEARN, '--out', 'a_folder'], 1,
                 ['a_folder is a directory; --force replaces files only'],
                 id='learn-out-directory'),
    pytest.param('learn', [*LEARN, '--out', 'a_file/k1.profile.csv'], 1,
                 ['a_file is not a directory', 'create the folder or choose another --out'],
                 id='learn-out-parent-is-a-file'),
    pytest.param('learn', [*LEARN, '--previous', 'a_folder', '--out', 'k1.profile.csv'], 1,
                 ['cannot read profile a_folder: Is a directory; give a profile file'],
                 id='learn-previous-directory'),
    pytest.param('learn', ['k0', '--config', 'nothing.yaml', '--out', 'k1.profile.csv'], 1,
                 ['cannot read parameter file nothing.yaml: No such file or directory; give a '
                  'ROS 2 parameter YAML file'], id='learn-config-missing'),
    # run_sil --out, --profile, --config-dir.
    pytest.param('run_sil', [*TRIAL, '--out', 'a_file', '--force'], 1,
                 ['a_file is a file; --force replaces directories only: choose another --out'],
                 id='run_sil-out-file-force'),
    pytest.param('run_sil', [*TRIAL, '--out', 'a_file/k1'], 1,
                 ['a_file is a file, so a_file/k1 cannot be created; choose another --out'],
                 id='run_sil-out-parent-is-a-file'),
    pytest.param('run_sil', [*TRIAL, '--controller', 'larc', '--profile', 'none.csv', '--out',
                             'k1'], 1,
                 ['cannot read profile none.csv: No such file or directory; give a profile'],
                 id='run_sil-profile-missing'),
    pytest.param('run_sil', [*TRIAL, '--profile', 'a_folder', '--out', 'k1'], 1,
                 ['cannot read profile a_folder: Is a directory; give a profile file'],
                 id='run_sil-profile-directory'),
    pytest.param('run_sil', ['--backend', 'embedded', '--config-dir', 'none', '--out', 'k1'], 1,
                 ['--config-dir none is not a directory; pass a directory with auv_sim.yaml'],
                 id='run_sil-config-dir-missing'),
    pytest.param('run_sil', ['--backend', 'embedded', '--config-dir', 'half', '--out', 'k1'], 1,
                 ['--config-dir half lacks auv_sim.yaml, larc_dynamics_ctrl.yaml; pass a '
                  'directory with'], id='run_sil-config-dir-lacks-files'),
    # controller_type: the file's value counts, and an unknown one is refused naming the file.
    pytest.param('run_sil', ['--backend', 'embedded', '--config-dir', 'mpc', '--out', 'k1'], 1,
                 ["controller_type 'mpc' in mpc/larc_dynamics_ctrl.yaml is unknown; write one "
                  'of arc, rc, pid there'], id='run_sil-controller-file-unknown'),
    # What a vehicle's safety depends on has no default: every missing one is named.
    pytest.param('learn', ['k0', '--config', 'unsafe/larc_guidance.yaml', '--out',
                           'k1.profile.csv'], 1,
                 ['unsafe/larc_guidance.yaml lacks parameter without a default: '
                  'trajectory.cage_radius;', "config/ holds the seed vehicle's values"],
                 id='learn-config-without-cage-radius'),
    pytest.param('learn', ['k0', '--out', 'k1.profile.csv'], 2,
                 ['the following arguments are required: --config'],
                 id='learn-config-not-given'),
    pytest.param('run_sil', ['--backend', 'embedded', '--config-dir', 'unsafe', '--out', 'k1'],
                 1, ['unsafe/auv_sim.yaml lacks 2 parameters without a default: dt, '
                     'vehicle.tau1_max; unsafe/larc_guidance.yaml lacks parameter without a '
                     'default: trajectory.cage_radius; unsafe/larc_dynamics_ctrl.yaml lacks '
                     'parameter without a default: vehicle.m11;'],
                 id='run_sil-every-missing-key-of-every-file'),
    # Option values no trial can fly: argparse's exit 2, before anything runs.
    pytest.param('run_sil', [*TRIAL, '--model-error', 'nan', '--out', 'k1'], 2,
                 ['--model-error must be in [0, 1)', 'got nan'], id='run_sil-model-error-nan'),
    pytest.param('run_sil', [*TRIAL, '--model-error', '-0.1', '--out', 'k1'], 2,
                 ['--model-error must be in [0, 1)', 'got -0.1'],
                 id='run_sil-model-error-negative'),
    pytest.param('run_sil', [*TRIAL, '--real-time-factor', '-1', '--out', 'k1'], 2,
                 ['--real-time-factor must be a positive speed'], id='run_sil-rtf-negative'),
    pytest.param('run_sil', [*TRIAL, '--real-time-factor', 'nan', '--out', 'k1'], 2,
                 ['--real-time-factor must be a positive speed', 'got nan'],
                 id='run_sil-rtf-nan'),
    pytest.param('run_sil', [*TRIAL, '--driver-timeout', '-1', '--out', 'k1'], 2,
                 ['--driver-timeout must be a positive time [s], got -1'],
                 id='run_sil-driver-timeout-negative'),
    pytest.param('run_sil', [*TRIAL, '--driver-timeout', 'nan', '--out', 'k1'], 2,
                 ['--driver-timeout must be a positive time [s], got nan'],
                 id='run_sil-driver-timeout-nan'),
    # run_sil's odometry faults: option values (exit 2), then what only the files decide.
    pytest.param('run_sil', [*TRIAL, '--odometry-drop', '1.5', '--out', 'k1'], 2,
                 ['--odometry-drop is a probability in [0, 1], got 1.5'],
                 id='run_sil-odometry-drop-above-1'),
    pytest.param('run_sil', [*TRIAL, '--odometry-duplicate', 'nan', '--out', 'k1'], 2,
                 ['--odometry-duplicate is a probability in [0, 1], got nan'],
                 id='run_sil-odometry-duplicate-nan'),
    pytest.param('run_sil', [*TRIAL, '--odometry-delay-steps', '0', '--out', 'k1'], 2,
                 ['--odometry-delay-steps must be at least 1, got 0'],
                 id='run_sil-odometry-delay-steps-zero'),
    pytest.param('run_sil', [*TRIAL, '--odometry-outage', '10', '-1', '--out', 'k1'], 2,
                 ['--odometry-outage START DURATION needs two times >= 0 [s], got 10 -1'],
                 id='run_sil-odometry-outage-negative'),
    pytest.param('run_sil', [*TRIAL, '--fault-seed', '-3', '--out', 'k1'], 2,
                 ['--fault-seed must be in [0, 2^31), got -3'], id='run_sil-fault-seed-negative'),
    pytest.param('run_sil', [*TRIAL, '--odometry-drop', '0.6', '--odometry-delay', '0.6',
                             '--out', 'k1'], 1,
                 ['faults.drop + faults.delay must not exceed 1, got 0.6 + 0.6'],
                 id='run_sil-odometry-drop-plus-delay'),
    pytest.param('run_sil', [*TRIAL, '--odometry-delay', '0.1', '--odometry-delay-steps', '20',
                             '--out', 'k1'], 1,
                 ["odometry delayed by 20 steps (0.2 s) is not below the controller's "
                  'stale_timeout (0.2 s)', 'delay fewer steps'],
                 id='run_sil-odometry-delay-past-stale-timeout'),
    pytest.param('run_sil', ['--backend', 'ros', '--vehicle', '--quiet', '--config-dir', 'cfg',
                             '--odometry-drop', '0.05', '--out', 'k1'], 1,
                 ['the odometry fault options need the simulator: a --vehicle trial has none'],
                 id='run_sil-odometry-faults-on-a-vehicle'),
    pytest.param('run_sil', [*TRIAL, '--command-delay', '-1', '--out', 'k1'], 2,
                 ['--command-delay must be a whole number of control steps in 0-1000',
                  'got -1'], id='run_sil-command-delay-negative'),
    pytest.param('run_sil', [*TRIAL, '--command-delay', '1.5', '--out', 'k1'], 2,
                 ["argument --command-delay: invalid int value: '1.5'"],
                 id='run_sil-command-delay-fraction'),
    pytest.param('run_sil', [*TRIAL, '--actuator-time-constant', 'nan', '--out', 'k1'], 2,
                 ['--actuator-time-constant must be a time in 0-10 s (0 = no lag), got nan'],
                 id='run_sil-actuator-time-constant-nan'),
    pytest.param('run_sil', [*TRIAL, '--actuator-time-constant', '-0.05', '--out', 'k1'], 2,
                 ['--actuator-time-constant must be a time in 0-10 s', 'got -0.05'],
                 id='run_sil-actuator-time-constant-negative'),
    pytest.param('run_sil', ['--backend', 'ros', '--vehicle', '--command-delay', '2', '--out',
                             'k1'], 2,
                 ['--command-delay and --actuator-time-constant set the simulator; with '
                  '--vehicle'], id='run_sil-command-delay-vehicle'),
    # campaign
    pytest.param('campaign', [*CAMPAIGN, '--command-delay', '1001', '--out', 'c'], 2,
                 ['--command-delay must be a whole number of control steps', 'got 1001'],
                 id='campaign-command-delay-too-long'),
    pytest.param('campaign', [*CAMPAIGN, '--actuator-time-constant', 'inf', '--out', 'c'], 2,
                 ['--actuator-time-constant must be a time in 0-10 s', 'got inf'],
                 id='campaign-actuator-time-constant-inf'),
    pytest.param('campaign', [*CAMPAIGN, '--gain', 'nan', '--out', 'c'], 2,
                 ['--gain must be in (0, 2], got nan'], id='campaign-gain-nan'),
    pytest.param('campaign', [*CAMPAIGN, '--gain', '-0.5', '--out', 'c'], 2,
                 ['--gain must be in (0, 2], got -0.5'], id='campaign-gain-negative'),
    pytest.param('campaign', [*CAMPAIGN, '--window', '60', '0', '--out', 'c'], 2,
                 ['--window T0 T1 needs 0 <= T0 < T1 [s], got 60 0'],
                 id='campaign-window-empty'),
    pytest.param('campaign', ['--quiet', '--config-dir', 'cfg', '--out', 'c'], 1,
                 ['--window starts at 100 s, after the route ends (60.0 s); choose T0 T1'],
                 id='campaign-window-after-route'),
    pytest.param('campaign', [*CAMPAIGN, '--from-bag', 'k0', '--out', 'a_file'], 1,
                 ['a_file is a file; --force replaces directories only'],
                 id='campaign-out-file'),
    pytest.param('campaign', [*CAMPAIGN, '--from-bag', 'k0', '--out', 'a_file/c'], 1,
                 ['a_file is a file, so a_file/c cannot be created'],
                 id='campaign-out-parent-is-a-file'),
    pytest.param('campaign', [*CAMPAIGN[:3], '--config-dir', 'mpc', '--window', '0', '60',
                              '--out', 'c'], 1,
                 ["controller_type 'mpc' in mpc/larc_dynamics_ctrl.yaml is unknown"],
                 id='campaign-controller-file-unknown'),
    # compare
    pytest.param('compare', [*COMPARE, '--out', 'a_file'], 1,
                 ['a_file is a file; --force replaces directories only'], id='compare-out-file'),
    pytest.param('compare', [*COMPARE, '--out', 'a_file/cmp'], 1,
                 ['a_file is a file, so a_file/cmp cannot be created'],
                 id='compare-out-parent-is-a-file'),
    pytest.param('compare', [*COMPARE, '--jobs', '0', '--out', 'cmp'], 2,
                 ['--jobs must be at least 1, got 0'], id='compare-jobs-zero'),
    pytest.param('compare', [*COMPARE, '--command-delay', '-2', '--out', 'cmp'], 2,
                 ['--command-delay must be a whole number of control steps', 'got -2'],
                 id='compare-command-delay-negative'),
    pytest.param('compare', [*COMPARE, '--actuator-time-constant', '11', '--out', 'cmp'], 2,
                 ['--actuator-time-constant must be a time in 0-10 s', 'got 11'],
                 id='compare-actuator-time-constant-too-long'),
    pytest.param('compare', [*COMPARE[:5], '--config-dir', 'cfg', '--out', 'cmp'], 1,
                 ['--window starts at 100 s, after the route ends (60.0 s)'],
                 id='compare-window-after-route'),
    pytest.param('compare', [*COMPARE[:5], '--config-dir', 'none', '--out', 'cmp'], 1,
                 ['--config-dir none is not a directory'], id='compare-config-dir-missing'),
    pytest.param('compare', [*COMPARE[:5], '--config-dir', 'mpc', '--window', '0', '60',
                             '--out', 'cmp'], 1,
                 ["controller_type 'mpc' in mpc/larc_dynamics_ctrl.yaml is unknown"],
                 id='compare-controller-file-unknown'),
    # plant_demo
    pytest.param('plant_demo', [*DEMO, '--out', 'a_file'], 1,
                 ['a_file is a file; --force replaces directories only'],
                 id='plant_demo-out-file'),
    pytest.param('plant_demo', [*DEMO, '--out', 'a_file/demo'], 1,
                 ['a_file is a file, so a_file/demo cannot be created'],
                 id='plant_demo-out-parent-is-a-file'),
    pytest.param('plant_demo', [*DEMO, '--yaw-rate', 'nan', '--out', 'demo'], 2,
                 ['--yaw-rate must be a finite rate [rad/s], got nan'],
                 id='plant_demo-yaw-rate-nan'),
    pytest.param('plant_demo', ['--config', 'unsafe/auv_sim.yaml', '--out', 'demo'], 1,
                 ['unsafe/auv_sim.yaml lacks 2 parameters without a default: dt, '
                  'vehicle.tau1_max;'], id='plant_demo-vehicle-without-thrust-limit'),
]


@pytest.mark.parametrize(('prog', 'argv', 'status', 'fragments'), CASES)
def test_bad_input_is_refused_in_one_line_and_writes_nothing(
        prog: str, argv: list[str], status: int, fragments: list[str], workspace: Path,
        capsys, monkeypatch) -> None:
    got, line = _refused(prog, argv, workspace, capsys, monkeypatch)
    assert got == status, line
    for fragment in fragments:
        assert fragment in line


# Inputs the stack already refused before issue 13; kept so that they stay refused.
GUARDS = [
    pytest.param('learn', ['a_file', '--config', 'cfg/larc_guidance.yaml', '--out',
                           'k1.profile.csv'], 1,
                 ['a_file is not a rosbag2 directory', 'give the directory'],
                 id='learn-not-a-bag'),
    pytest.param('learn', [*LEARN, '--previous', 'seed_route.profile.csv', '--out',
                           'k1.profile.csv'], 1,
                 ['seed_route.profile.csv was learned on trajectory', 'learn a new profile'],
                 id='learn-previous-of-another-route'),
    pytest.param('learn', [*LEARN, '--gain', 'nan', '--out', 'k1.profile.csv'], 2,
                 ['--gain must be in (0, 2], got nan'], id='learn-gain-nan'),
    pytest.param('run_sil', [*TRIAL, '--controller', 'mpc', '--out', 'k1'], 2,
                 ["argument --controller: invalid choice: 'mpc'"], id='run_sil-controller-flag'),
    pytest.param('run_sil', [*TRIAL, '--out', 'k0'], 1,
                 ['k0 exists; pass --force'], id='run_sil-out-exists'),
    pytest.param('campaign', [*CAMPAIGN, '--from-bag', 'a_file', '--out', 'c'], 1,
                 ['a_file is not a rosbag2 directory'], id='campaign-from-bag-not-a-bag'),
]


@pytest.mark.parametrize(('prog', 'argv', 'status', 'fragments'), GUARDS)
def test_inputs_refused_before_stay_refused(prog: str, argv: list[str], status: int,
                                            fragments: list[str], workspace: Path, capsys,
                                            monkeypatch) -> None:
    got, line = _refused(prog, argv, workspace, capsys, monkeypatch)
    assert got == status, line
    for fragment in fragments:
        assert fragment in line


@pytest.mark.parametrize(('script', 'argv', 'line'), [
    pytest.param('learn', [*LEARN, '--out', 'a_folder', '--force'],
                 'learn: a_folder is a directory; --force replaces files only: choose a file '
                 'path for --out', id='learn'),
    pytest.param('larc_trial', [*TRIAL, '--out', 'a_file', '--force'],
                 'run_sil: a_file is a file; --force replaces directories only: choose another '
                 '--out', id='larc_trial'),
])
def test_console_scripts_print_no_traceback(script: str, argv: list[str], line: str,
                                            workspace: Path) -> None:
    before = _snapshot(workspace)
    executable = Path(sys.executable).parent / script
    done = subprocess.run([str(executable), *argv], cwd=workspace, capture_output=True,
                          text=True, timeout=60)
    assert (done.returncode, done.stderr, done.stdout) == (1, line + '\n', '')
    assert _snapshot(workspace) == before


def test_the_controller_files_type_is_flown_unless_the_flag_overrides_it(
        workspace: Path) -> None:
    files = {'sim_config': workspace / 'pid' / 'auv_sim.yaml',
             'guidance_config': workspace / 'pid' / 'larc_guidance.yaml',
             'controller_config': workspace / 'pid' / 'larc_dynamics_ctrl.yaml'}
    assert load_trial_inputs(TrialSettings(**files)).controller.controller_type == 'pid'
    flagged = TrialSettings(controller_type='rc', **files)
    assert load_trial_inputs(flagged).controller.controller_type == 'rc'
    assert load_trial_inputs(TrialSettings(**SEED_FILES)).controller.controller_type == 'arc'


@pytest.mark.parametrize(('flag', 'flown'), [([], 'PID'), (['--controller', 'rc'], 'RC')])
def test_run_sil_flies_the_files_controller_unless_told_otherwise(
        flag: list[str], flown: str, workspace: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / 'k0'
    assert trial_main(['--backend', 'embedded', '--quiet', '--config-dir',
                       str(workspace / 'pid'), '--out', str(out), *flag]) == 0
    assert capsys.readouterr().out.startswith(f'{flown}: 60 s simulated')
    # What the bag proves was flown: PID estimates nothing, RC publishes its robust bounds.
    with AnyReader([out], default_typestore=jazzy_typestore()) as reader:
        estimates = sum(connection.msgcount for connection in reader.connections
                        if connection.topic == '/' + topics.PARAMETER_ESTIMATES.name)
    assert (estimates > 0) == (flown != 'PID')
