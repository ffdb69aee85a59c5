"""The learner end to end on bags built here, and its refusal of every bad input."""

from pathlib import Path
import re

from ilc_learner.cli import main
from ilc_learner.trial import read_trial
from ilc_learner.update import DEFAULT_GAIN, QFilter
from larc_guidance.profile import load_profile
from larc_guidance.trajectory import NetCageSpiral
import numpy as np
import pytest

SHORT = NetCageSpiral(spiral_duration=10.0, helix_duration=20.0, spiral_turn_rate=0.3,
                      depth_span=2.0)


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_trial_errors_are_the_serret_frenet_offsets(tmp_path: Path, storage: str,
                                                    bags) -> None:
    bag = bags.write(tmp_path / 'bag', storage=storage)
    trial = read_trial(bag)
    assert trial.t[0] == 0.0 and trial.t[-1] == pytest.approx(SHORT.duration)
    np.testing.assert_allclose(trial.path_error, np.tile([0.0, 0.1, -0.05], (trial.t.size, 1)),
                               atol=1e-9)
    # The vehicle flies along its nose: the velocity direction is the attitude offset, to
    # first order in the angles.
    np.testing.assert_allclose(trial.attitude_error, np.tile([0.01, -0.02], (trial.t.size, 1)),
                               atol=1e-4)


def test_first_iteration_learns_the_gain_times_the_error(tmp_path: Path, config_file: Path,
                                                         capsys, bags) -> None:
    bag = bags.write(tmp_path / 'bag')
    out = tmp_path / 'k1.csv'
    assert main([str(bag), '--out', str(out), '--config', str(config_file)]) == 0
    assert 'learned iteration 1' in capsys.readouterr().out
    profile = load_profile(out)
    assert profile.metadata.iteration == 1
    assert profile.metadata.trajectory_id == SHORT.trajectory_id
    assert profile.metadata.learning_gain == DEFAULT_GAIN
    assert profile.metadata.q_filter['kind'] == 'unity'
    assert profile.metadata.metrics['path_mae_cross'] == pytest.approx(0.1)
    # Unit DC gain, so a constant error is learned as L_s e.
    assert profile.offset_at(15.0) == pytest.approx(
        (0.0, DEFAULT_GAIN * 0.1, -DEFAULT_GAIN * 0.05), abs=1e-9)
    assert profile.times[-1] == pytest.approx(SHORT.duration)


@pytest.mark.slow
def test_second_iteration_adds_to_the_previous_profile(tmp_path: Path,
                                                       config_file: Path, bags) -> None:
    first, second = tmp_path / 'k1.csv', tmp_path / 'k2.csv'
    main([str(bags.write(tmp_path / 'b0')), '--out', str(first), '--config',
          str(config_file)])
    previous = load_profile(first)
    remaining = 0.1 * (1.0 - DEFAULT_GAIN)
    bag = bags.write(tmp_path / 'b1', offset=(0.0, remaining, -remaining / 2.0),
                     feedforward=previous.offset_at)
    assert main([str(bag), '--out', str(second), '--previous', str(first), '--config',
                 str(config_file)]) == 0
    profile = load_profile(second)
    assert profile.metadata.iteration == 2
    assert profile.offset_at(15.0)[1] == pytest.approx(
        DEFAULT_GAIN * 0.1 + DEFAULT_GAIN * remaining, abs=1e-9)


def test_seed_q_filter_as_printed_decays_the_learned_term(tmp_path: Path) -> None:
    signal = np.ones((2001, 3))
    assert QFilter('seed').apply(signal, 0.01)[1000] == pytest.approx(np.ones(3) / 121.0)
    assert QFilter('unity').apply(signal, 0.01)[1000] == pytest.approx(np.ones(3))
    # Zero phase: a sinusoid below the cutoff keeps its phase.
    t = np.arange(0.0, 60.0, 0.01)
    wave = np.sin(0.9 * t)[:, None]
    filtered = QFilter('unity').apply(wave, 0.01)[:, 0]
    middle = slice(1000, 5000)
    assert np.argmax(filtered[middle]) == np.argmax(wave[middle, 0])


def test_existing_output_is_kept_without_force(tmp_path: Path, config_file: Path,
                                               capsys, bags) -> None:
    bag = bags.write(tmp_path / 'bag')
    out = tmp_path / 'k1.csv'
    out.write_text('keep me')
    assert main([str(bag), '--out', str(out), '--config', str(config_file)]) == 1
    assert '--force' in capsys.readouterr().err
    assert out.read_text() == 'keep me'
    assert main([str(bag), '--out', str(out), '--config', str(config_file), '--force']) == 0


OTHER_CAGE = NetCageSpiral(spiral_duration=10.0, helix_duration=20.0, spiral_turn_rate=0.3,
                           cage_radius=5.0)

BAD_BAGS = {
    'empty directory': ({}, 'not a rosbag2 directory'),
    'truncated': ({}, 'corrupt or truncated'),
    'no reference': ({'skip_topics': ('reference',)}, r'3001 odometry and 0 reference'),
    'short': ({'until': 20.0}, r'covers trial time 0.00-20.00 s, but the route lasts 30.00 s'),
    'gap': ({'gap': (12.0, 14.0)},
            r'2.0\d s gap .* at trial time 1[12].\d\d s .*no odometry was recorded there'),
    'other route': ({'trajectory': OTHER_CAGE}, 'does not follow trajectory'),
    'longer route': ({'trajectory': NetCageSpiral(spiral_duration=10.0, helix_duration=25.0,
                                                  spiral_turn_rate=0.3, depth_span=2.0)},
                     r'auv/reference reaches trial time 35.00 s, outside the route'),
    'reference gap': ({'reference_gap': (12.0, 12.8)},
                      r'0.[56]\d s gap .* at trial time 12.[12]\d s \(limit 0.5 s; \d+ odometry '
                      r'messages there have no auv/reference within 0.2 s\)'),
    'nan odometry': ({'nan_at': 12.0},
                     r'/auv/odometry holds NaN or inf in the message stamped 12.000000000 s '
                     r'\(12.00 s after the first auv/reference\), inside the trial; .*fly the '
                     'trial again'),
    'unknown frame': ({'frame_id': 'map'},
                      r"/auv/odometry at 0.000000000 s: odometry in frame 'map' with child "
                      "'base_link_fsd'"),
    'unknown feedforward': ({'feedforward': lambda t: (0.0, 0.01, 0.0)},
                            'flown with a different feedforward.*--previous'),
}


@pytest.mark.parametrize('case', sorted(BAD_BAGS))
def test_bad_bags_are_refused_with_nothing_written(tmp_path: Path, config_file: Path,
                                                   case: str, capsys, bags) -> None:
    options, message = BAD_BAGS[case]
    bag = tmp_path / 'bag'
    if case == 'empty directory':
        bag.mkdir()
    else:
        bags.write(bag, **options)
    if case == 'truncated':
        data = next(bag.glob('*.mcap'))
        data.write_bytes(data.read_bytes()[: data.stat().st_size // 2])
    out = tmp_path / 'k1.csv'
    assert main([str(bag), '--out', str(out), '--config', str(config_file)]) == 1
    err = capsys.readouterr().err
    assert err.startswith('learn: ') and len(err.strip().splitlines()) == 1
    assert re.search(message, err), err
    assert not out.exists()


def test_bad_previous_profiles_are_refused(tmp_path: Path, config_file: Path, capsys,
                                           bags) -> None:
    bag = bags.write(tmp_path / 'bag')
    other_config = bags.config(tmp_path / 'other.yaml', OTHER_CAGE)
    other = tmp_path / 'other.csv'
    assert main([str(bags.write(tmp_path / 'b2', trajectory=OTHER_CAGE)), '--out', str(other),
                 '--config', str(other_config)]) == 0
    out = tmp_path / 'k2.csv'
    assert main([str(bag), '--out', str(out), '--previous', str(other), '--config',
                 str(config_file)]) == 1
    assert 'learned on trajectory' in capsys.readouterr().err
    corrupt = tmp_path / 'corrupt.csv'
    corrupt.write_text('# larc-ilc-profile\n# format_version: 1\nt_s,along_m,cross_m,normal_m\n')
    assert main([str(bag), '--out', str(out), '--previous', str(corrupt), '--config',
                 str(config_file)]) == 1
    assert 'corrupt metadata' in capsys.readouterr().err
    assert not out.exists()


def test_help_explains_every_option(capsys) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(['--help'])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    for option in ('--out', '--previous', '--config', '--gain', '--q-filter', '--dt',
                   '--force', '--namespace', '--odometry-topic', '--reference-topic'):
        assert option in text


def test_phase_lead_reads_the_error_ahead(tmp_path: Path, config_file: Path, bags) -> None:
    # The cross error steps from 0 to 0.1 m at t = 15 s; with a lead of 2 s the learned
    # step sits at 13 s, and the lead is recorded.
    bag = bags.write(tmp_path / 'bag', offset=lambda t: (0.0, 0.1 if t >= 15.0 else 0.0, 0.0))
    out = tmp_path / 'k1.csv'
    assert main([str(bag), '--out', str(out), '--config', str(config_file), '--lead', '2.0',
                 '--q-filter', 'unity']) == 0
    profile = load_profile(out)
    assert profile.metadata.learning_lead == 2.0
    assert profile.offset_at(12.5)[1] == pytest.approx(0.0, abs=1e-3)
    assert profile.offset_at(13.5)[1] == pytest.approx(DEFAULT_GAIN * 0.1, abs=1e-3)
