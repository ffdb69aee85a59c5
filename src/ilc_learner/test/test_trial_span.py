"""The trial is the span of auv/reference: what a ROS graph's bag holds around it is left out."""

import bisect
import math
from pathlib import Path
import subprocess
import sys

from ilc_learner.cli import main
from ilc_learner.trial import read_trial, Trial, trial_from_messages, TrialTopics
from larc_common.state import VehicleState
from larc_guidance.ffc_los import attitude_errors, serret_frenet_error
from larc_guidance.profile import FeedforwardProfile, load_profile
from larc_guidance.trajectory import NetCageSpiral, reference_for, ReferenceSample
import numpy as np
import pytest

SHORT = NetCageSpiral(spiral_duration=10.0, helix_duration=20.0, spiral_turn_rate=0.3,
                      depth_span=2.0)
OFFSET = (0.0, 0.1, -0.05)


def learned(bag: Path, config: Path, out: Path) -> FeedforwardProfile:
    """Learn from ``bag`` through the CLI and return the profile it wrote."""
    assert main([str(bag), '--out', str(out), '--config', str(config)]) == 0
    return load_profile(out)


def assert_same_trial(trial: Trial, expected: Trial) -> None:
    """Assert that two trials hold the same samples on the trial timebase."""
    np.testing.assert_array_equal(trial.t, expected.t)
    for name in ('position', 'reference_position', 'path_error', 'attitude_error'):
        np.testing.assert_allclose(getattr(trial, name), getattr(expected, name), rtol=0.0,
                                   atol=1e-12, err_msg=name)


def assert_same_profile(profile: FeedforwardProfile, expected: FeedforwardProfile) -> None:
    """Assert that two profiles hold the same offsets and metrics."""
    np.testing.assert_array_equal(profile.times, expected.times)
    np.testing.assert_allclose(profile.offsets, expected.offsets, rtol=0.0, atol=1e-12)
    assert profile.metadata.metrics == pytest.approx(expected.metadata.metrics, abs=1e-12)


@pytest.fixture
def clean(tmp_path: Path, config_file: Path, bags) -> tuple[Trial, FeedforwardProfile]:
    """Return the trial and the learned profile of a bag holding exactly the trial."""
    bag = bags.write(tmp_path / 'clean')
    return read_trial(bag), learned(bag, config_file, tmp_path / 'clean.csv')


def test_odometry_after_the_route_is_left_out(tmp_path: Path, config_file: Path, bags,
                                              clean) -> None:
    # Half a second more odometry at 100 Hz, the vehicle drifting off, no references: the
    # trajectory publisher stopped at the route's end, the recorder did not.
    bag = bags.write(tmp_path / 'after', after=0.5)
    assert_same_trial(read_trial(bag, duration=SHORT.duration), clean[0])
    assert_same_profile(learned(bag, config_file, tmp_path / 'after.csv'), clean[1])


def test_odometry_before_the_first_reference_is_left_out(tmp_path: Path, config_file: Path,
                                                         bags, clean) -> None:
    # A vehicle on wall time: ROS time 1000 s at trial start, the recorder running for 2 s
    # before the trajectory publisher's first reference and 0.5 s after its last.
    bag = bags.write(tmp_path / 'vehicle', start=1000.0, before=2.0, after=0.5)
    assert_same_trial(read_trial(bag, duration=SHORT.duration), clean[0])
    assert_same_profile(learned(bag, config_file, tmp_path / 'vehicle.csv'), clean[1])


def test_odometry_republished_at_the_start_stamp_counts_once(tmp_path: Path,
                                                             config_file: Path, bags,
                                                             clean) -> None:
    # A simulator holding t = 0 republishes odometry stamped 0 until the stack is up; the
    # last one recorded at the stamp (the trial's own, at OFFSET) is kept.
    bag = bags.write(tmp_path / 'held', held_start=5)
    trial = read_trial(bag)
    assert trial.t[0] == 0.0 and trial.t[1] > 0.0
    np.testing.assert_allclose(trial.path_error[0], OFFSET, atol=1e-9)
    assert_same_trial(trial, clean[0])
    assert_same_profile(learned(bag, config_file, tmp_path / 'held.csv'), clean[1])


def test_odometry_a_step_after_the_last_reference_is_paired_up_to_the_route_end(
        tmp_path: Path, bags) -> None:
    # The last reference is a step short of the route's end: the odometry at the end is
    # paired with it, advanced by one step with the Taylor error |jerk| dt^3 / 6 of the
    # helix (jerk R omega2^3, 4.4e-9 m); the odometry past the end is not.
    dt = 0.01
    taylor = SHORT.cage_radius * SHORT.helix_turn_rate**3 * dt**3 / 6.0
    bag = bags.write(tmp_path / 'bag', references_until=SHORT.duration - dt, after=0.5)
    trial = read_trial(bag, duration=SHORT.duration)
    assert trial.t[-1] == pytest.approx(SHORT.duration, abs=1e-12)
    assert trial.t[-2] == pytest.approx(SHORT.duration - dt, abs=1e-12)
    np.testing.assert_allclose(trial.reference_position[-1],
                               SHORT.sample(SHORT.duration).position, rtol=0.0,
                               atol=1.01 * taylor)
    np.testing.assert_allclose(trial.path_error[-1], OFFSET, rtol=0.0, atol=1.01 * taylor)
    # Without the route's duration the bag alone ends the trial at its last reference.
    assert read_trial(bag).t[-1] == pytest.approx(SHORT.duration - 0.01, abs=1e-12)


def test_a_bag_of_a_longer_route_is_refused_without_a_traceback(tmp_path: Path,
                                                                config_file: Path,
                                                                bags) -> None:
    longer = NetCageSpiral(spiral_duration=10.0, helix_duration=25.0, spiral_turn_rate=0.3,
                           depth_span=2.0)
    bag = bags.write(tmp_path / 'bag', trajectory=longer)
    out = tmp_path / 'k1.csv'
    result = subprocess.run(
        [sys.executable, '-m', 'ilc_learner.cli', str(bag), '--out', str(out), '--config',
         str(config_file)], capture_output=True, text=True, check=False, timeout=120)
    assert result.returncode == 1, result.stderr
    assert 'Traceback' not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('learn: '), result.stderr
    assert 'auv/reference reaches trial time 35.00 s, outside the route [0, 30.00] s' in lines[0]
    assert not out.exists()


def test_a_namespaced_bag_is_read_by_suffix_or_by_its_namespace(tmp_path: Path,
                                                                config_file: Path, bags,
                                                                clean, capsys) -> None:
    # ros2 bag record under a namespace: found by suffix as the only /auv/odometry, or
    # named; a wrong name is refused listing what the bag holds.
    bag = bags.write(tmp_path / 'ns', namespace='auv7')
    assert_same_trial(read_trial(bag), clean[0])
    assert_same_trial(read_trial(bag, names=TrialTopics(namespace='auv7')), clean[0])
    assert_same_trial(read_trial(bag, names=TrialTopics(odometry='/auv7/auv/odometry',
                                                        reference='auv7/auv/reference')),
                      clean[0])
    out = tmp_path / 'k1.csv'
    assert main([str(bag), '--out', str(out), '--config', str(config_file),
                 '--odometry-topic', '/odom']) == 1
    line = capsys.readouterr().err.strip()
    assert line.startswith(f'learn: {bag} has no /odom topic; it holds: ')
    assert '/auv7/auv/odometry (nav_msgs/msg/Odometry)' in line
    assert '/auv7/auv/reference (trajectory_msgs/msg/MultiDOFJointTrajectory)' in line
    assert '\n' not in line and not out.exists()


def test_odometry_out_of_order_or_twice_pairs_as_in_order_with_the_last_recorded() -> None:
    # Steps of 0.01 s on SHORT, the vehicle 0.1 m to starboard of the reference.
    stamps = [k * 10_000_000 for k in range(201)]
    references = [(stamp, SHORT.sample(stamp * 1e-9)) for stamp in stamps]

    def state(stamp: int, dy: float) -> VehicleState:
        p = SHORT.sample(stamp * 1e-9).position
        return VehicleState(t=stamp * 1e-9, eta=(p[0], p[1] + dy, p[2], 0.0, 0.0),
                            nu=(0.5, 0.0, 0.0, 0.0, 0.0))

    in_order = [(stamp, state(stamp, 0.1)) for stamp in stamps]
    expected = trial_from_messages(in_order, references, [], source='in order', duration=2.0)
    # Reversed, with an earlier copy of two messages recorded first: the last recorded counts.
    shuffled = [(stamps[50], state(stamps[50], 0.3)), (stamps[7], state(stamps[7], 0.3)),
                *reversed(in_order)]
    trial = trial_from_messages(shuffled, list(reversed(references)), [], source='shuffled',
                                duration=2.0)
    for name in ('t', 'position', 'reference_position', 'path_error', 'attitude_error'):
        assert np.array_equal(getattr(trial, name), getattr(expected, name)), name
    assert trial.t.size == 201
    # And the last recorded copy is the one kept when it is the odd one.
    late = [*in_order, (stamps[50], state(stamps[50], 0.3))]
    kept = trial_from_messages(late, references, [], source='late', duration=2.0)
    assert kept.position[50, 1] == pytest.approx(expected.position[50, 1] + 0.2, abs=1e-12)
    assert np.array_equal(np.delete(kept.position, 50, axis=0),
                          np.delete(expected.position, 50, axis=0))


def rows_one_by_one(odometry: list[tuple[int, VehicleState]],
                    references: list[tuple[int, ReferenceSample]], duration: float
                    ) -> np.ndarray:
    """
    Return the trial's rows by read_trial's rules, message by message, on floats.

    The oracle of the array core: the newest reference stamped at most 1 ns after each
    odometry message (the last recorded of a stamp), advanced to it by ``reference_for``,
    none past the route's end; the errors of the float functions.
    """
    by_stamp = dict(sorted(odometry, key=lambda item: item[0]))
    ordered = sorted(references, key=lambda item: item[0])
    ref_stamps = [stamp for stamp, _ in ordered]
    rows = []
    for stamp, state in by_stamp.items():
        index = bisect.bisect_right(ref_stamps, stamp + 1) - 1
        if index < 0:
            continue
        ref_stamp, sample = ordered[index]
        reference = reference_for((stamp - ref_stamp) * 1e-9, 0.0, sample, 0.2)
        if index == len(ordered) - 1 and stamp > ref_stamp + 1 and (
                reference is None or reference.t > duration):
            continue
        if reference is None:
            continue
        rows.append((reference.t, *state.eta[:3], *reference.position,
                     *serret_frenet_error(state.eta[:3], reference),
                     *attitude_errors(state.eta, state.nu, reference)))
    return np.array(rows)


def test_the_rows_of_irregular_messages_are_the_float_functions_rows_bit_for_bit() -> None:
    rng = np.random.default_rng(4)
    steps = [k * 10_000_000 for k in range(0, 3001)]
    references = [(stamp, SHORT.sample(min(stamp * 1e-9, SHORT.duration)))
                  for stamp in steps if not 700 <= stamp // 10_000_000 < 760]  # 0.6 s lost

    def state(stamp: int, speed: float) -> VehicleState:
        p = SHORT.sample(min(stamp * 1e-9, SHORT.duration)).position
        noise = rng.normal(scale=0.05, size=5)
        return VehicleState(t=stamp * 1e-9, eta=(p[0] + noise[0], p[1] + noise[1],
                                                 p[2] + noise[2], noise[3], noise[4]),
                            nu=(speed, 0.01, -0.02, 0.003, 0.004))

    # Odometry late (3 ms) and on time, slow at the start (the pitch and heading errors
    # stand in below 0.2 m/s), repeated, out of order, before the first reference and
    # after the last, and 1 ns before a reference (a stamp rounded the other way: it pairs
    # with that reference).
    odometry = [(stamp + (3_000_000 if k % 7 == 3 else 0), state(stamp, min(1.2, 0.01 * k)))
                for k, stamp in enumerate(steps)]
    odometry += [(steps[40], state(steps[40], 0.5)), (-5_000_000, state(0, 0.0)),
                 (30_300_000_000, state(steps[-1], 1.0)), (steps[100] + 4_999_999,
                                                           state(steps[100], 1.0)),
                 (steps[101] - 1, state(steps[101], 1.0))]
    odometry[10], odometry[11] = odometry[11], odometry[10]
    trial = trial_from_messages(odometry, references, [], source='irregular',
                                duration=SHORT.duration)
    got = np.column_stack((trial.t, trial.position, trial.reference_position,
                           trial.path_error, trial.attitude_error))
    expected = rows_one_by_one(odometry, references, SHORT.duration)
    assert got.shape == expected.shape and got.shape[0] > 2900
    assert got.tobytes() == expected.tobytes()


def test_a_limit_that_is_not_a_number_refuses_no_reference() -> None:
    # reference_for() refuses where abs(age) > max_age: never, for a NaN limit.
    stamps = [k * 10_000_000 for k in range(101)]
    references = [(stamp, SHORT.sample(stamp * 1e-9)) for stamp in stamps]
    odometry = [(stamp + 3_000_000, VehicleState(t=stamp * 1e-9, eta=(0.0,) * 5, nu=(1.0,) * 5))
                for stamp in stamps]
    trial = trial_from_messages(odometry, references, [], source='nan limit',
                                max_reference_age=math.nan, duration=SHORT.duration)
    assert trial.t.size == 101
