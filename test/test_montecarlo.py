"""Monte Carlo campaigns on a 60 s route: executors agree, the files, failures, recordings."""

from concurrent.futures import ProcessPoolExecutor
import hashlib
import json
from pathlib import Path
import shutil

from ilc_learner.learning import learn
from ilc_learner.metrics import trial_metrics
from ilc_learner.trial import read_trial
from ilc_learner.update import QFilter
from larc_bringup import executors, montecarlo_cli
from larc_bringup.executors import campaign_executor, ExecutorError
from larc_bringup.montecarlo import CampaignSpec, fly_trial_set, run_campaign, summarize
from larc_common import kernels
from larc_dynamics_ctrl import identification
from larc_guidance.profile import load_profile
import numpy as np
import pytest

CONFIG = Path(__file__).resolve().parents[1] / 'config'
WINDOW_START = 5.0


@pytest.fixture(scope='module')
def config_dir(tmp_path_factory) -> Path:
    """Return the shipped files on a 60 s route (20 s spiral, 40 s helix), disturbed from 0."""
    base = tmp_path_factory.mktemp('mc_config')
    guidance = (CONFIG / 'larc_guidance.yaml').read_text()
    for old, new in (('spiral_duration: 150.0', 'spiral_duration: 20.0'),
                     ('helix_duration: 450.0', 'helix_duration: 40.0')):
        assert old in guidance
        guidance = guidance.replace(old, new)
    (base / 'larc_guidance.yaml').write_text(guidance)
    (base / 'auv_sim.yaml').write_text(
        (CONFIG / 'auv_sim.yaml').read_text().replace('onset: 100.0', 'onset: 0.0'))
    shutil.copy(CONFIG / 'larc_dynamics_ctrl.yaml', base / 'larc_dynamics_ctrl.yaml')
    return base


def _without_wall_time(entries):
    return [{key: value for key, value in entry.items() if key != 'wall_s'}
            for entry in entries]


@pytest.mark.slow
def test_one_worker_two_workers_and_a_dask_cluster_give_the_same_numbers(config_dir) -> None:
    distributed = pytest.importorskip('distributed')
    spec = CampaignSpec(config_dir=config_dir, seed=3, iterations=1,
                        controllers=('larc', 'arc'), window_start=WINDOW_START)
    runs = []
    for workers in (1, 2):
        with ProcessPoolExecutor(max_workers=workers) as pool:
            runs.append(_without_wall_time(run_campaign(spec, 3, pool)))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            campaign_executor(1, cluster.scheduler_address) as (executor, where):
        assert 'Dask cluster' in where and '(2 workers)' in where
        runs.append(_without_wall_time(run_campaign(spec, 3, executor)))
    assert runs[0] == runs[1] == runs[2]
    assert [entry['index'] for entry in runs[0]] == [0, 1, 2]
    # The draws differ between trials, and so do the flights.
    assert len({json.dumps(entry['draw'], sort_keys=True) for entry in runs[0]}) == 3
    assert len({entry['results']['ARC']['mae'] for entry in runs[0]}) == 3


def test_an_unreachable_scheduler_is_refused_in_one_line(monkeypatch) -> None:
    pytest.importorskip('distributed')
    monkeypatch.setattr(executors, 'CONNECT_TIMEOUT_S', 1.0)
    with pytest.raises(ExecutorError, match=r'cannot reach the Dask scheduler at '
                                            r'tcp://127\.0\.0\.1:9'), \
            campaign_executor(1, 'tcp://127.0.0.1:9'):
        pass


@pytest.mark.slow
def test_compiled_kernels_fly_the_interpreted_campaigns_numbers(config_dir) -> None:
    pytest.importorskip('numba')
    entries = {}
    kernel = identification._estimate
    for backend in ('compiled', 'interpreted'):
        spec = CampaignSpec(config_dir=config_dir, seed=3, iterations=1,
                            controllers=('larc', 'arc', 'rc', 'pid'),
                            window_start=WINDOW_START, kernels=backend)
        before = kernels.backend()
        entries[backend] = _without_wall_time([fly_trial_set(spec, 1)])
        # The trial set switched its process to the campaign's backend, and kept it.
        assert before != backend and kernels.backend() == backend
        kernel = identification._estimate
        assert (kernel is kernels.python_function(kernel)) == (backend == 'interpreted')
    assert entries['compiled'] == entries['interpreted']
    assert entries['compiled'][0]['failed'] == []


def test_compiled_kernels_without_numba_are_refused_in_one_line(config_dir, tmp_path, capsys,
                                                                 monkeypatch) -> None:
    monkeypatch.setattr(kernels, 'available',
                        lambda: "numba does not import (ModuleNotFoundError: No module named "
                                "'numba')")
    out = tmp_path / 'mc'
    assert montecarlo_cli.main(['--trials', '1', '--out', str(out), '--config-dir',
                                str(config_dir), '--kernels', 'compiled']) == 1
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'Traceback' not in err
    assert err.startswith('montecarlo: the compiled kernels need numba: numba does not import')
    assert "'pip install numba==0.68.1' or use the interpreted kernels" in err
    assert '--kernels interpreted' in err
    assert not out.exists()


@pytest.mark.slow
def test_auto_kernels_fall_back_to_interpreted_and_say_why(config_dir, tmp_path, capsys,
                                                           monkeypatch) -> None:
    monkeypatch.setattr(kernels, '_prepared', False)  # as in a new process
    monkeypatch.setattr('larc_common.cpython_math.check',
                        lambda: 'compiled hypot of 2 gives 1.0 for [0.6, 0.8], this Python 1.0')
    out = tmp_path / 'mc'
    assert montecarlo_cli.main(['--trials', '1', '--out', str(out), '--config-dir',
                                str(config_dir), '--controllers', 'arc', '--quiet',
                                '--window-start', str(WINDOW_START)]) == 0
    first = capsys.readouterr().err.splitlines()[0]
    assert first.endswith('interpreted kernels (the compiled kernels would not give the bits '
                          'of this Python (compiled hypot of 2 gives 1.0 for [0.6, 0.8], this '
                          "Python 1.0); use the interpreted kernels (kernels.use('interpreted'), "
                          'larc_montecarlo --kernels interpreted))'), first
    assert json.loads((out / 'montecarlo.json').read_text())['settings']['kernels'] == \
        'interpreted'


def _digest(directory: Path) -> dict[str, str]:
    return {str(p.relative_to(directory)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(directory.rglob('*')) if p.is_file()}


@pytest.mark.slow
def test_the_campaign_writes_its_record_report_figures_and_log(config_dir, tmp_path,
                                                               capsys) -> None:
    out = tmp_path / 'mc'
    argv = ['--trials', '2', '--seed', '5', '--iterations', '2', '--out', str(out),
            '--workers', '2', '--config-dir', str(config_dir),
            '--window-start', str(WINDOW_START)]
    assert montecarlo_cli.main(argv) == 0
    document = json.loads((out / 'montecarlo.json').read_text())
    assert document['seed'] == 5
    # --kernels auto: compiled wherever numba imports.
    assert document['settings']['kernels'] == (
        'compiled' if kernels.available() is None else 'interpreted')
    assert [entry['index'] for entry in document['trials']] == [0, 1]
    for entry in document['trials']:
        assert set(entry) == {'index', 'draw', 'results', 'failed', 'wall_s'}
        assert set(entry['draw']) == {'vehicle', 'disturbance', 'noise',
                                      'command_delay_steps', 'actuator_time_constant',
                                      'initial_offset', 'cage'}
        results = entry['results']
        assert list(results) == ['ARC', 'LARC', 'RC', 'PID']
        assert [row['k'] for row in results['LARC']] == [1, 2]
        for score in (results['ARC'], results['RC'], results['PID'], *results['LARC']):
            assert score['mae'] > 0.0 and score['mse'] > 0.0
        assert entry['failed'] == []
    assert document['summary'] == summarize(document['trials'], 2)
    assert set(document['summary']['totals']) == {'ARC', 'LARC k=1', 'LARC k=2', 'RC', 'PID'}
    for name in ('montecarlo.md', 'montecarlo_totals.png', 'montecarlo_learning.png'):
        assert (out / name).stat().st_size > 0
    assert (out / 'montecarlo_totals.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    log = (out / 'montecarlo.log').read_text().splitlines()
    assert sorted(line.split(':')[0] for line in log) == ['trial 0', 'trial 1']
    assert 'LARC k = 1: median reduction against ARC' in capsys.readouterr().out
    assert not (out / 'bags').exists()  # nothing kept unless asked
    # Again without --force: refused in one line, nothing touched.
    before = _digest(out)
    assert montecarlo_cli.main(argv) == 1
    assert 'montecarlo.json exists; pass --force' in capsys.readouterr().err
    assert _digest(out) == before


@pytest.mark.slow
def test_a_recorded_trial_recomputes_to_the_campaigns_numbers(config_dir, tmp_path) -> None:
    # What a reviewer does with --bags: score the bags, learn again from ARC's with the
    # trial's own parameter files, and get the campaign's numbers and profile exactly.
    spec = CampaignSpec(config_dir=config_dir, seed=11, iterations=1,
                        controllers=('larc', 'arc', 'pid'), window_start=WINDOW_START,
                        bags=tmp_path / 'bags')
    entry = fly_trial_set(spec, 4)
    trial_dir = tmp_path / 'bags' / 'trial_0004'
    params = trial_dir / 'params'
    duration = 60.0
    for label, score in (('arc', entry['results']['ARC']), ('pid', entry['results']['PID']),
                         ('larc_k1', entry['results']['LARC'][0])):
        metrics = trial_metrics(read_trial(trial_dir / label, duration=duration),
                                (WINDOW_START, duration))
        assert (metrics['mae']['total'], metrics['mse']['total']) == (score['mae'],
                                                                      score['mse'])
    relearned, _ = learn(trial_dir / 'arc', tmp_path / 'k1.profile.csv', previous_path=None,
                         config=params / 'larc_guidance.yaml', gain=spec.gain,
                         q_filter=QFilter(spec.q_filter), dt=spec.dt, force=False,
                         lead=spec.lead, window=(WINDOW_START, duration))
    saved = load_profile(trial_dir / 'k1.profile.csv')
    assert np.array_equal(relearned.offsets, saved.offsets)
    assert np.array_equal(relearned.times, saved.times)
    # The parameter files fly the draw: the embedded runner reproduces ARC's bag.
    from larc_bringup.lockstep_runner import run_trial
    from larc_bringup.trial_inputs import TrialSettings
    again = run_trial(TrialSettings(sim_config=params / 'auv_sim.yaml',
                                    guidance_config=params / 'larc_guidance.yaml',
                                    controller_config=params / 'larc_dynamics_ctrl.yaml',
                                    controller_type='arc', bag=tmp_path / 'again'))
    assert again.bag is not None
    first, second = read_trial(trial_dir / 'arc'), read_trial(again.bag)
    assert np.array_equal(first.position, second.position)


@pytest.mark.slow
@pytest.mark.parametrize(('limit', 'weak', 'reason'), [
    ('tau1_max: 13.166', 'tau1_max: 2.0', 'saturated throughout: the surge actuator was on '
                                         'its limit in '),
    ('tau2_max: 1.5619', 'tau2_max: 0.001', 'diverged: plant state left the model domain at '),
])
def test_a_flight_that_fails_is_reported_with_its_reason(config_dir, tmp_path, limit, weak,
                                                         reason) -> None:
    # 2 N cannot push the vehicle to its route speed: on the limit all along, yet stable.
    # 1 mN m of pitch moment cannot hold the pitch: the vehicle leaves the model's domain.
    weak_dir = tmp_path / 'weak'
    shutil.copytree(config_dir, weak_dir)
    for name in ('auv_sim.yaml', 'larc_dynamics_ctrl.yaml'):
        text = (weak_dir / name).read_text()
        assert limit in text
        (weak_dir / name).write_text(text.replace(limit, weak))
    spec = CampaignSpec(config_dir=weak_dir, seed=0, iterations=1,
                        controllers=('larc', 'arc'), window_start=WINDOW_START)
    entry = fly_trial_set(spec, 0)
    assert 'ARC' not in entry['results'] and entry['results']['LARC'] == []
    reasons = {failure['controller']: failure['reason'] for failure in entry['failed']}
    assert reasons['ARC'].startswith(reason)
    assert reasons['LARC'] == 'not flown: no ARC trial to learn from'
    assert summarize([entry], 1)['failures'] == {'ARC': 1, 'LARC': 1}


@pytest.mark.parametrize(('args', 'status', 'message'), [
    (['--trials', '0'], 2, '--trials must be at least 1'),
    (['--controllers', 'larc,mpc'], 2, '--controllers takes larc, arc, rc, pid'),
    (['--gain', '3'], 2, '--gain must be in (0, 2]'),
    (['--window-start', '90'], 1, 'after the route ends (60.0 s)'),
    (['--scheduler', 'tcp://127.0.0.1:9'], 1, 'cannot reach the Dask scheduler'),
])
def test_bad_campaign_input_is_refused_in_one_line_and_writes_nothing(
        config_dir, tmp_path, capsys, monkeypatch, args, status, message) -> None:
    if '--scheduler' in args:
        pytest.importorskip('distributed')
        monkeypatch.setattr(executors, 'CONNECT_TIMEOUT_S', 1.0)
    out = tmp_path / 'mc'
    argv = ['--trials', '2', '--out', str(out), '--config-dir', str(config_dir),
            '--window-start', str(WINDOW_START), *args]
    if status == 2:
        with pytest.raises(SystemExit) as exit_info:
            montecarlo_cli.main(argv)
        assert exit_info.value.code == 2
    else:
        assert montecarlo_cli.main(argv) == 1
    err = capsys.readouterr().err
    assert message in err and 'Traceback' not in err
    assert not out.exists()


@pytest.mark.slow
def test_a_latency_known_to_the_controllers_is_predicted_and_recorded(config_dir) -> None:
    # The first trial of seed 0 whose draw is two steps late: the seed's gains fly it worse
    # when they are not told of it (measured: total MAE 4.40 against 3.57 configured).
    from larc_bringup.draws import draw_trial
    from larc_bringup.montecarlo import base_scenario

    base = base_scenario(config_dir)
    index = next(i for i in range(20)
                 if draw_trial(0, i, base).command_delay_steps == 2)
    scores = {}
    for known in (False, True):
        spec = CampaignSpec(config_dir=config_dir, seed=0, iterations=0,
                            controllers=('arc',), window_start=WINDOW_START,
                            latency_known=known)
        assert spec.describe()['latency_known'] is known
        entry = fly_trial_set(spec, index)
        assert entry['failed'] == []
        scores[known] = entry['results']['ARC']['mae']
    assert scores[True] < 0.9 * scores[False], scores


@pytest.mark.slow
def test_a_trials_parameter_files_fly_the_latency_as_the_campaign_configured_it(
        config_dir, tmp_path) -> None:
    from larc_bringup.draws import draw_trial
    from larc_bringup.lockstep_runner import run_trial
    from larc_bringup.montecarlo import base_scenario
    from larc_bringup.trial_inputs import TrialSettings

    index = next(i for i in range(20)
                 if draw_trial(0, i, base_scenario(config_dir)).command_delay_steps == 2)
    for known in (False, True):
        bags = tmp_path / f'known_{known}'
        spec = CampaignSpec(config_dir=config_dir, seed=0, iterations=0,
                            controllers=('arc',), window_start=WINDOW_START, bags=bags,
                            latency_known=known)
        fly_trial_set(spec, index)
        trial_dir = bags / f'trial_{index:04d}'
        params = trial_dir / 'params'
        # What --latency-unknown flies: the files' latency.*, as the campaign configured it.
        again = run_trial(TrialSettings(sim_config=params / 'auv_sim.yaml',
                                        guidance_config=params / 'larc_guidance.yaml',
                                        controller_config=params / 'larc_dynamics_ctrl.yaml',
                                        controller_type='arc', bag=tmp_path / f'again_{known}'))
        assert again.bag is not None
        assert np.array_equal(read_trial(trial_dir / 'arc').position,
                              read_trial(again.bag).position), known

