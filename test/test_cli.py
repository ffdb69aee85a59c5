"""The command lines behind scripts/run_sil.sh, campaign.sh and compare.sh (short route)."""

import json
from pathlib import Path
import shutil

from ilc_learner.trial import BagError
from larc_bringup.cli import (
    campaign_main,
    check_trial_complete,
    compare_main,
    incomplete_bag_line,
    repository_config,
    trial_main,
)
import pytest
import yaml


@pytest.mark.slow
def test_compare_writes_table3_figures_and_bags(tmp_path: Path, short_configs,
                                                capsys) -> None:
    out = tmp_path / 'cmp'
    assert compare_main(['--out', str(out), '--config-dir', str(short_configs['dir']),
                         '--quiet', '--jobs', '1', '--window', '0', '60']) == 0
    document = json.loads((out / 'table3.json').read_text())
    assert set(document) == {'window_s', 'plant', 'controllers'}
    assert document['plant'] == {'command_delay_steps': 0, 'command_delay_s': 0.0,
                                 'actuator_time_constant_s': 0.0,
                                 'controller_command_delay_steps': 0,
                                 'controller_actuator_time_constant_s': 0.0}
    assert list(document['controllers']) == ['LARC', 'ARC', 'RC', 'PID']
    for entry in document['controllers'].values():
        assert set(entry) == {'mae', 'mse', 'bag'}
        for kind in ('mae', 'mse'):
            assert set(entry[kind]) == {'x', 'y', 'z', 'psi', 'theta', 'total'}
            assert entry[kind]['total'] == pytest.approx(
                sum(entry[kind][c] for c in ('x', 'y', 'z', 'psi', 'theta')))
        assert (out / entry['bag'] / 'metadata.yaml').is_file()
    assert document['controllers']['LARC']['mae']['total'] < \
        document['controllers']['ARC']['mae']['total']
    markdown = (out / 'table3.md').read_text()
    assert '| Total MAE |' in markdown and '1.7408' in markdown  # the seed's value beside
    for name in ('fig4_paths', 'fig5_position_errors', 'fig6_attitude_errors',
                 'fig7_control_inputs'):
        assert (out / f'{name}.png').read_bytes()[:4] == b'\x89PNG'
    assert 'LARC vs ARC total MAE' in capsys.readouterr().out
    # A second run refuses to overwrite, and changes nothing.
    before = (out / 'table3.json').read_text()
    assert compare_main(['--out', str(out), '--config-dir', str(short_configs['dir']),
                         '--quiet']) == 1
    assert 'exists; pass --force' in capsys.readouterr().err
    assert (out / 'table3.json').read_text() == before


@pytest.mark.slow
def test_compare_flies_and_states_the_latency_it_is_given(tmp_path: Path, short_configs,
                                                          capsys) -> None:
    common = ['--config-dir', str(short_configs['dir']), '--quiet', '--jobs', '1',
              '--controllers', 'pid', '--window', '0', '60']
    assert compare_main(['--out', str(tmp_path / 'prompt'), *common]) == 0
    late_options = ['--command-delay', '3', '--actuator-time-constant', '0.02']
    assert compare_main(['--out', str(tmp_path / 'late'), *late_options, *common]) == 0
    told = ('plant latency: command delay 3 steps (30 ms), actuator time constant 0.02 s; the '
            'controllers are configured for 3 steps and 0.02 s (ARC and RC predict it, PID is '
            'rated for it)')
    assert told in capsys.readouterr().out
    assert compare_main(['--out', str(tmp_path / 'unknown'), *late_options,
                         '--latency-unknown', *common]) == 0
    assert 'the controllers are configured for none' in capsys.readouterr().out
    prompt, late, unknown = (json.loads((tmp_path / name / 'table3.json').read_text())
                             for name in ('prompt', 'late', 'unknown'))
    assert late['plant'] == {'command_delay_steps': 3, 'command_delay_s': pytest.approx(0.03),
                             'actuator_time_constant_s': 0.02,
                             'controller_command_delay_steps': 3,
                             'controller_actuator_time_constant_s': 0.02}
    assert unknown['plant'] == {**late['plant'], 'controller_command_delay_steps': 0,
                                'controller_actuator_time_constant_s': 0.0}
    assert 'Plant latency: command delay 3 steps (30 ms), actuator time constant 0.02 s; the ' \
        'controllers are configured for 3 steps' in (tmp_path / 'late' / 'table3.md').read_text()
    for name, delay, lag in (('prompt', '0', '0.0'), ('late', '3', '0.02')):
        metadata = yaml.safe_load((tmp_path / name / 'bags' / 'pid' / 'metadata.yaml')
                                  .read_text())['rosbag2_bagfile_information']
        assert metadata['custom_data'] == {'auv_sim_node.command_delay_steps': delay,
                                           'auv_sim_node.actuator_time_constant': lag}
    # The trials flew it: the seed's PID gains, told nothing, track a late command worse than
    # a prompt one, and the PID rated for it does better than they do.
    totals = {name: document['controllers']['PID']['mae']['total']
              for name, document in (('prompt', prompt), ('late', late), ('unknown', unknown))}
    assert totals['unknown'] > totals['prompt'] and totals['late'] < totals['unknown'], totals


@pytest.mark.slow
def test_trial_and_campaign(tmp_path: Path, short_configs, capsys) -> None:
    config = ['--config-dir', str(short_configs['dir']), '--quiet', '--window', '0', '60']
    with pytest.raises(SystemExit):
        trial_main(['--controller', 'larc', '--out', str(tmp_path / 'x'), *config])
    assert '--profile' in capsys.readouterr().err
    assert trial_main(['--backend', 'embedded', '--controller', 'pid', '--out',
                       str(tmp_path / 'pid'), *config]) == 0
    assert 'wrote' in capsys.readouterr().out
    assert trial_main(['--backend', 'embedded', '--real-time-factor', '2.0', '--out',
                       str(tmp_path / 'rt'), *config]) == 1
    assert '--real-time-factor is for --backend ros' in capsys.readouterr().err
    assert trial_main(['--backend', 'embedded', '--vehicle', '--out', str(tmp_path / 'v'),
                       *config]) == 1
    assert '--vehicle needs --backend ros' in capsys.readouterr().err
    assert not (tmp_path / 'rt').exists() and not (tmp_path / 'v').exists()
    assert campaign_main(['--iterations', '1', '--out', str(tmp_path / 'campaign'),
                          '--from-bag', str(tmp_path / 'pid'), *config]) == 0
    printed = capsys.readouterr().out
    assert 'iteration 0' in printed and 'iteration 1' in printed
    assert 'plant latency: command delay 0 steps (0 ms), actuator time constant 0 s' in printed
    assert (tmp_path / 'campaign' / 'profiles' / 'k1.profile.csv').is_file()
    # What the ROS backend checks after `ros2 launch` (which may return 0 after a failure):
    # the bag must reach the route's end.
    assert check_trial_complete(tmp_path / 'pid', short_configs['guidance']) == \
        pytest.approx(60.0)
    with pytest.raises(BagError, match=r'ends at trial time 60.00 s of the route.s 600.00 s'):
        check_trial_complete(tmp_path / 'pid', repository_config() / 'larc_guidance.yaml')


def test_bag_compression_zstd_writes_zstd_chunks_and_sqlite3_refuses_it(
        tmp_path: Path, short_configs, capsys) -> None:
    from larc_bringup.stack import plan_stack, StackSettings
    from larc_common.params import ParameterError
    from mcap.reader import make_reader

    config = ['--config-dir', str(short_configs['dir']), '--quiet', '--window', '0', '60']
    assert trial_main(['--backend', 'embedded', '--bag-compression', 'zstd', '--out',
                       str(tmp_path / 'z'), *config]) == 0
    with (tmp_path / 'z' / 'z.mcap').open('rb') as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    assert {index.compression for index in summary.chunk_indexes} == {'zstd'}
    assert check_trial_complete(tmp_path / 'z', short_configs['guidance']) == \
        pytest.approx(60.0)
    assert trial_main(['--backend', 'embedded', '--bag-compression', 'zstd', '--storage',
                       'sqlite3', '--out', str(tmp_path / 's'), *config]) == 1
    assert 'sqlite3 storage cannot compress' in capsys.readouterr().err.strip().splitlines()[-1]
    assert not (tmp_path / 's').exists()
    # The graph passes it to the recorder, and refuses sqlite3 before anything starts.
    settings = StackSettings(config_dir=short_configs['dir'], bag=tmp_path / 'g',
                             compression='zstd')
    assert plan_stack(settings)[-1].overrides['compression'] == 'zstd'
    with pytest.raises(ParameterError, match='--bag-compression zstd needs --storage mcap'):
        plan_stack(StackSettings(config_dir=short_configs['dir'], bag=tmp_path / 'g',
                                 storage='sqlite3', compression='zstd'))


def test_bad_configuration_fails_cleanly(tmp_path: Path, short_configs, capsys) -> None:
    bad = tmp_path / 'bad'
    bad.mkdir()
    for name in ('larc_guidance.yaml', 'larc_dynamics_ctrl.yaml'):
        (bad / name).write_text(short_configs[name.split('.')[0].replace(
            'larc_', '').replace('dynamics_ctrl', 'controller')].read_text())
    (bad / 'auv_sim.yaml').write_text('auv_sim_node:\n  ros__parameters:\n    dt: 1\n')
    assert trial_main(['--out', str(tmp_path / 'b'), '--config-dir', str(bad),
                       '--quiet']) == 1
    assert 'write 1.0' in capsys.readouterr().err
    assert not (tmp_path / 'b').exists()


def test_a_route_the_vehicle_cannot_follow_fails_in_one_line(tmp_path: Path, short_configs,
                                                             capsys) -> None:
    config = tmp_path / 'tight'
    shutil.copytree(short_configs['dir'], config)
    guidance = config / 'larc_guidance.yaml'
    text = guidance.read_text()
    assert 'depth_span: 1.74' in text  # a 200 m descent in the 40 s helix: too steep
    guidance.write_text(text.replace('depth_span: 1.74', 'depth_span: 200.0'))
    assert trial_main(['--backend', 'embedded', '--out', str(tmp_path / 'k0'), '--config-dir',
                       str(config), '--quiet']) == 1
    err = capsys.readouterr().err
    assert err.startswith('run_sil: ') and len(err.splitlines()) == 1
    assert 'left the model domain' in err and 'pi/2' in err
    assert not (tmp_path / 'k0').exists() and not list(tmp_path.glob('.k0*'))


def test_progress_in_a_log_is_one_line_per_tenth_of_the_route(tmp_path: Path, short_configs,
                                                               capsys) -> None:
    assert trial_main(['--backend', 'embedded', '--controller', 'pid', '--out',
                       str(tmp_path / 'pid'), '--config-dir', str(short_configs['dir'])]) == 0
    assert capsys.readouterr().err.splitlines() == [
        f'  PID: {6.0 * n:6.1f} / 60.0 s ({10 * n:3d} %)' for n in range(1, 11)]


def test_a_graph_trial_says_when_its_bag_lacks_messages(tmp_path: Path) -> None:
    log = tmp_path / 'larc_recorder.log'
    assert incomplete_bag_line(tmp_path) is None  # no recorder log (a trial without one)
    complete = 'larc_recorder: 3 messages in /b: /auv/odometry 3'
    log.write_text(f'[INFO] [1.0] [larc_recorder]: all 13 topics connected\n{complete}\n')
    assert incomplete_bag_line(tmp_path) is None
    for clause in ('; DDS lost 4 on /auv/wrench_command',
                   '; the drain stopped after 30 s with messages still arriving: the bag may '
                   'end before the trial did'):
        log.write_text(f'[WARN] [1.0] [larc_recorder]: DDS lost ...\n{complete}{clause}\n')
        assert incomplete_bag_line(tmp_path) == f'the bag is incomplete: {complete}{clause}'
