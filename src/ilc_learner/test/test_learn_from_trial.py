"""Learning in memory: learn_from_trial gives the profile learn writes, and refuses the same."""

from pathlib import Path

from ilc_learner.learning import as_saved, learn, learn_from_trial, LearnError
from ilc_learner.trial import read_trial
from ilc_learner.update import DEFAULT_GAIN, QFilter
from larc_guidance.profile import (
    FeedforwardProfile,
    load_profile,
    ProfileError,
    ProfileMetadata,
    save_profile,
)
from larc_guidance.trajectory import NetCageSpiral
import numpy as np
import pytest

OTHER_CAGE = NetCageSpiral(spiral_duration=10.0, helix_duration=20.0, spiral_turn_rate=0.3,
                           cage_radius=5.0)
LEARNING = {'gain': DEFAULT_GAIN, 'q_filter': QFilter('unity'), 'dt': 0.01, 'lead': 0.3,
            'window': (5.0, 25.0)}


def wavy(t: float) -> tuple[float, float, float]:
    """Return a Serret-Frenet offset [m] whose learned profile has all 17 digits in use."""
    return (0.02 * np.sin(0.7 * t), 0.1 + 0.03 * np.cos(1.3 * t), -0.05 * np.sin(0.4 * t))


def same_profile(memory: FeedforwardProfile, written: FeedforwardProfile) -> None:
    assert np.array_equal(memory.times, written.times)
    assert np.array_equal(memory.offsets, written.offsets)
    mine, theirs = vars(memory.metadata), vars(written.metadata)
    assert {k: v for k, v in mine.items() if k != 'created'} == \
        {k: v for k, v in theirs.items() if k != 'created'}


def test_learning_in_memory_gives_the_profile_file_learn_writes(tmp_path: Path,
                                                                config_file: Path,
                                                                bags) -> None:
    bag = bags.write(tmp_path / 'k0', offset=wavy)
    written, metrics = learn(bag, tmp_path / 'k1.csv', previous_path=None, config=config_file,
                             force=False, **LEARNING)
    trial = read_trial(bag, duration=bags.route.duration)
    memory, memory_metrics = learn_from_trial(trial, bags.route, None, **LEARNING)
    same_profile(memory, load_profile(tmp_path / 'k1.csv'))
    same_profile(memory, written)
    assert memory_metrics == metrics and 'mae_total' in metrics
    assert memory.metadata.source_bag == str(bag) and memory.metadata.iteration == 1
    # The second iteration, the previous profile in memory or in its file.
    flown = bags.write(tmp_path / 'k1', offset=lambda t: 0.5 * np.array(wavy(t)),
                       feedforward=memory.offset_at)
    second, _ = learn(flown, tmp_path / 'k2.csv', previous_path=tmp_path / 'k1.csv',
                      config=config_file, force=False, **LEARNING)
    again, _ = learn_from_trial(read_trial(flown, duration=bags.route.duration), bags.route,
                                memory, source_bag='trial k1 of draw 7', **LEARNING)
    assert again.metadata.source_bag == 'trial k1 of draw 7' and again.metadata.iteration == 2
    assert np.array_equal(again.offsets, load_profile(tmp_path / 'k2.csv').offsets)
    assert np.array_equal(again.offsets, second.offsets)


def test_learning_in_memory_refuses_what_learn_refuses(tmp_path: Path, bags) -> None:
    trial = read_trial(bags.write(tmp_path / 'k0'), duration=bags.route.duration)
    other, _ = learn_from_trial(read_trial(bags.write(tmp_path / 'other', trajectory=OTHER_CAGE),
                                           duration=OTHER_CAGE.duration),
                                OTHER_CAGE, None, **LEARNING)
    with pytest.raises(ProfileError, match=r'the previous profile \(iteration 1\) was learned '
                                           'on trajectory'):
        learn_from_trial(trial, bags.route, other, **LEARNING)
    with pytest.raises(LearnError, match='does not follow trajectory'):
        learn_from_trial(trial, OTHER_CAGE, None, **LEARNING)
    short = read_trial(bags.write(tmp_path / 'short', until=20.0), duration=bags.route.duration)
    with pytest.raises(LearnError, match=r'short covers trial time 0.00-20.00 s'):
        learn_from_trial(short, bags.route, None, **LEARNING)


def test_as_saved_is_what_a_profile_file_holds(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    offsets = rng.standard_normal((5000, 3)) * 10.0 ** rng.integers(-9, 2, (5000, 3))
    times = np.arange(5000) * 0.01
    path = tmp_path / 'p.csv'
    save_profile(path, FeedforwardProfile(times, offsets, ProfileMetadata(1, 'route')))
    loaded = load_profile(path)
    assert np.array_equal(as_saved(times), loaded.times)
    assert np.array_equal(as_saved(offsets), loaded.offsets)
    assert not np.array_equal(offsets, loaded.offsets)  # the file does round
