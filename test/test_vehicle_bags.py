"""
The learner on bags recorded the way a vehicle records them, made from one of our trials.

One embedded trial of a 60 s route (100 Hz odometry) is rewritten as a vehicle's
``ros2 bag record`` would hold it (:mod:`vehicle_bags`): under a namespace, REP-105
odometry, 20 Hz odometry, stamps at a wall-clock epoch, messages out of order and twice,
and a NaN. Each must give the clean bag's profile, or be refused in one line.
"""

from pathlib import Path

from ilc_learner.cli import main
from ilc_learner.trial import read_trial
from ilc_learner.update import DEFAULT_GAIN, DEFAULT_LEAD_S
from larc_bringup.lockstep_runner import run_trial
from larc_bringup.trial_inputs import TrialSettings
from larc_guidance.profile import FeedforwardProfile, load_profile
import numpy as np
import pytest
from vehicle_bags import EPOCH_NS, rewrite_bag

pytestmark = pytest.mark.slow  # an embedded trial, then a learner run per bag: seconds each

DURATION = 60.0


@pytest.fixture(scope='module')
def trial(short_configs) -> dict[str, Path]:
    """Return the configurations and the bag of one ARC trial of the 60 s route."""
    bag = short_configs['dir'] / 'k0'
    if not bag.exists():
        run_trial(TrialSettings(bag=bag, sim_config=short_configs['sim'],
                                guidance_config=short_configs['guidance'],
                                controller_config=short_configs['controller']))
    return {**short_configs, 'bag': bag}


def learned(bag: Path, trial: dict[str, Path], out: Path, *options: str) -> FeedforwardProfile:
    """Learn from ``bag`` through the command line and return the profile written."""
    assert main([str(bag), '--out', str(out), '--config', str(trial['guidance']),
                 *options]) == 0
    return load_profile(out)


@pytest.fixture(scope='module')
def clean(trial, tmp_path_factory) -> FeedforwardProfile:
    """Return the profile learned from the trial's own bag."""
    return learned(trial['bag'], trial, tmp_path_factory.mktemp('clean') / 'k1.csv')


def refusal(capsys, bag: Path, trial: dict[str, Path], out: Path, *options: str) -> str:
    """Return the one line ``learn`` prints when it refuses ``bag``; nothing is written."""
    assert main([str(bag), '--out', str(out), '--config', str(trial['guidance']),
                 *options]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('learn: '), lines
    assert not out.exists()
    return lines[0]


def test_a_namespaced_bag_learns_the_same_profile(tmp_path: Path, trial, clean,
                                                  capsys) -> None:
    bag = rewrite_bag(trial['bag'], tmp_path / 'ns', namespace='auv7')
    profile = learned(bag, trial, tmp_path / 'k1.csv', '--namespace', 'auv7')
    np.testing.assert_array_equal(profile.offsets, clean.offsets)
    remapped = learned(bag, trial, tmp_path / 'remapped.csv', '--odometry-topic',
                       '/auv7/auv/odometry', '--reference-topic', 'auv7/auv/reference')
    np.testing.assert_array_equal(remapped.offsets, clean.offsets)
    line = refusal(capsys, bag, trial, tmp_path / 'wrong.csv', '--namespace', 'auv8')
    assert f'{bag} has no /auv8/auv/odometry topic; it holds: ' in line
    assert '/auv7/auv/odometry (nav_msgs/msg/Odometry)' in line
    assert '/auv7/auv/reference (trajectory_msgs/msg/MultiDOFJointTrajectory)' in line


def test_rep105_odometry_learns_the_same_profile(tmp_path: Path, trial, clean) -> None:
    # ENU/FLU <-> NED/FSD swaps and negates axes and turns the quaternion by two exact
    # constants: the round trip moves a position by no more than a rounding.
    bag = rewrite_bag(trial['bag'], tmp_path / 'rep105', rep105=True)
    assert read_trial(bag).t.size == read_trial(trial['bag']).t.size
    profile = learned(bag, trial, tmp_path / 'k1.csv')
    np.testing.assert_allclose(profile.offsets, clean.offsets, rtol=0.0, atol=1e-12)


def test_odometry_at_20_hz_learns_the_profile_within_the_interpolation_error(
        tmp_path: Path, trial, clean) -> None:
    # Every fifth odometry message: the 20 Hz trial's samples are the 100 Hz trial's, and
    # the learner interpolates the Serret-Frenet error linearly between them onto the
    # profile's 0.01 s grid. Between samples n = 5 steps apart the linear interpolant of a
    # sequence misses it by at most k (n - k) / 2 max|second difference| <= n^2 / 8 of it
    # (the discrete Green's function); the profile is L_s times that error through the
    # Q-filter, whose forward-backward passes have a non-negative impulse response of unit
    # sum, so it grows no error (the grid's ends and t = lead are samples of both).
    full = read_trial(trial['bag'], duration=DURATION)
    bag = rewrite_bag(trial['bag'], tmp_path / 'odometry_20hz', odometry_every=5)
    slow = read_trial(bag, duration=DURATION)
    index = np.searchsorted(full.t, slow.t)
    np.testing.assert_array_equal(full.t[index], slow.t)
    np.testing.assert_array_equal(full.path_error[index], slow.path_error)
    assert np.max(np.diff(slow.t)) == pytest.approx(0.05)
    interpolated = np.column_stack([np.interp(full.t, slow.t, slow.path_error[:, k])
                                    for k in range(3)])
    miss = np.max(np.abs(interpolated - full.path_error), axis=0)
    second = np.max(np.abs(np.diff(full.path_error, 2, axis=0)), axis=0)
    assert np.all(miss <= 25.0 / 8.0 * second + 1e-12), (miss, second)
    profile = learned(bag, trial, tmp_path / 'k1.csv')
    deviation = np.max(np.abs(profile.offsets - clean.offsets), axis=0)
    print(f'20 Hz against 100 Hz: profile deviation {deviation} m, bound '
          f'{DEFAULT_GAIN * miss} m (L_s x interpolation error {miss} m)')
    assert np.all(deviation <= DEFAULT_GAIN * miss + 1e-12)
    assert DEFAULT_LEAD_S / 0.05 == pytest.approx(round(DEFAULT_LEAD_S / 0.05))


def test_20_hz_odometry_off_the_reference_ticks_covers_the_route(tmp_path: Path, trial,
                                                                 clean) -> None:
    # A 20 Hz driver whose first message comes 52 ms after the first reference and whose
    # last comes 48 ms before the route's end: a complete trial, to one odometry period.
    bag = rewrite_bag(trial['bag'], tmp_path / 'late', odometry_every=5, odometry_phase=4,
                      odometry_delay_ns=12_000_000)
    late = read_trial(bag, duration=DURATION)
    assert late.t[0] == pytest.approx(0.052) and late.t[-1] == pytest.approx(59.952)
    profile = learned(bag, trial, tmp_path / 'k1.csv')
    # The vehicle at t is stamped t + 12 ms: against the reference 12 ms on, the error
    # moves by at most the route's top speed times 12 ms, on top of the 20 Hz sampling's
    # interpolation error (bounded as in the test above); the profile learns L_s of both.
    full = read_trial(trial['bag'], duration=DURATION)
    top_speed = np.max(np.linalg.norm(np.diff(full.reference_position, axis=0), axis=1)) / 0.01
    second = np.max(np.abs(np.diff(full.path_error, 2, axis=0)))
    bound = DEFAULT_GAIN * (top_speed * 0.012 + 25.0 / 8.0 * second)
    assert np.max(np.abs(profile.offsets - clean.offsets)) < bound


def test_out_of_order_and_duplicate_odometry_learns_the_same_profile(tmp_path: Path, trial,
                                                                     clean) -> None:
    bag = rewrite_bag(trial['bag'], tmp_path / 'shuffled', reorder=(100, 1200, 3001, 5998),
                      duplicate=(0, 50, 1201, 3001, 6000))
    profile = learned(bag, trial, tmp_path / 'k1.csv')
    np.testing.assert_array_equal(profile.offsets, clean.offsets)
    assert profile.metadata.metrics == clean.metadata.metrics


def test_stamps_at_a_wall_clock_epoch_learn_the_same_profile(tmp_path: Path, trial) -> None:
    # A driver's clock 3 ms off the trajectory publisher's, so each odometry is paired with
    # a reference advanced by 3 ms: at 1.7e9 s float seconds resolve 238 ns, integer
    # nanoseconds do not lose it.
    at_zero = rewrite_bag(trial['bag'], tmp_path / 'zero', odometry_every=2,
                          odometry_delay_ns=3_000_000)
    at_epoch = rewrite_bag(trial['bag'], tmp_path / 'epoch', odometry_every=2,
                           odometry_delay_ns=3_000_000, shift_ns=EPOCH_NS)
    expected = learned(at_zero, trial, tmp_path / 'zero.csv')
    profile = learned(at_epoch, trial, tmp_path / 'epoch.csv')
    np.testing.assert_allclose(profile.offsets, expected.offsets, rtol=0.0, atol=1e-12)
    assert read_trial(at_epoch).t[0] == pytest.approx(0.003, abs=1e-12)


def test_nan_odometry_is_refused_naming_bag_topic_and_stamp(tmp_path: Path, trial,
                                                            capsys) -> None:
    def lose_fix(index: int, msg) -> None:
        if index in (2500, 4000):
            msg.pose.pose.position.x = float('nan')

    bag = rewrite_bag(trial['bag'], tmp_path / 'nan', namespace='auv7', shift_ns=EPOCH_NS,
                      edit_odometry=lose_fix)
    line = refusal(capsys, bag, trial, tmp_path / 'k1.csv', '--namespace', 'auv7')
    assert (f'{bag}: /auv7/auv/odometry holds NaN or inf in the message stamped '
            '1700000025.123456789 s (25.00 s after the first auv/reference), inside the '
            'trial') in line
    assert 'fix the odometry the driver publishes and fly the trial again' in line
