"""
Trials and learning without bags: what the embedded runner keeps in memory is the bag's.

A Monte Carlo campaign flies each draw's trials with ``bag=None, collect=True``, passes each
learned profile to the next trial as an object and draws the cage through
``guidance_overrides``; a checker recomputes some draws through bags and files, so each of
these must give the bag path's numbers bit for bit. The route is 30 s (10 s spiral, 20 s
helix), disturbed from t = 0, with odometry noise and a command delay of two steps.
"""

from dataclasses import fields, replace
from pathlib import Path
import re

from ilc_learner.learning import learn, learn_from_trial
from ilc_learner.trial import BagError, read_trial, Trial
from ilc_learner.update import DEFAULT_GAIN, QFilter
from larc_bringup.lockstep_runner import (
    as_received,
    forget_route_references,
    IN_MEMORY_SOURCE,
    received_reference,
    reference_at,
    route_references,
    RouteReferences,
    run_trial,
    TrialResult,
)
from larc_bringup.trial_inputs import load_trial_inputs, TrialSettings
from larc_common.lanes import LANES
from larc_common.params import ParameterError
from larc_common.state import VehicleState
from larc_guidance.profile import (
    FeedforwardProfile,
    load_profile,
    ProfileError,
    ProfileMetadata,
)
from larc_guidance.trajectory import (
    NetCageSpiral,
    ReferenceSample,
    TrajectoryError,
    unstack_samples,
    WaypointRoute,
)
import numpy as np
import pytest
from routes import edited, write_noisy_thirty_second_route

CONFIG = Path(__file__).resolve().parents[3] / 'config'
WINDOW = (5.0, 25.0)
LEARNING = {'gain': DEFAULT_GAIN, 'q_filter': QFilter('unity'), 'dt': 0.01, 'window': WINDOW}
ARRAYS = ('t', 'position', 'reference_position', 'path_error', 'attitude_error', 'feedforward')


@pytest.fixture(scope='module')
def configs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Parameter files of the 30 s route, with sensor noise and the disturbance from t = 0."""
    return write_noisy_thirty_second_route(tmp_path_factory.mktemp('configs'))


def settings(configs: dict[str, Path], **options: object) -> TrialSettings:
    """Return the settings of a trial on the 30 s route with a command delay of 2 steps."""
    return replace(TrialSettings(sim_config=configs['sim'], guidance_config=configs['guidance'],
                                 controller_config=configs['controller'],
                                 command_delay_steps=2), **options)


def assert_same_trial(mine: Trial, theirs: Trial) -> None:
    for name in ARRAYS:
        assert np.array_equal(getattr(mine, name), getattr(theirs, name)), name
    assert mine.has_feedforward == theirs.has_feedforward


def collected(result: TrialResult) -> Trial:
    assert result.trial is not None
    return result.trial


@pytest.fixture(scope='module')
def arc(configs: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> TrialResult:
    """Return ARC flown with a bag and collect."""
    inputs = load_trial_inputs(settings(configs))
    assert inputs.sim.noise is not None and inputs.sim.command_delay_steps == 2
    bag = tmp_path_factory.mktemp('arc') / 'arc'
    return run_trial(settings(configs, bag=bag), collect=True)


@pytest.fixture(scope='module')
def arc_profile(configs: dict[str, Path], arc: TrialResult,
                tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Return the profile learn() writes from the ARC trial's bag."""
    assert arc.bag is not None
    out = tmp_path_factory.mktemp('profiles') / 'k1.profile.csv'
    learn(arc.bag, out, previous_path=None, config=configs['guidance'], force=False, **LEARNING)
    return out


@pytest.mark.slow
def test_the_collected_trial_is_the_trial_read_from_the_same_runs_bag(
        configs: dict[str, Path], arc: TrialResult) -> None:
    assert arc.bag is not None
    trial = collected(arc)
    from_bag = read_trial(arc.bag, duration=load_trial_inputs(settings(configs)).trajectory
                          .duration)
    assert_same_trial(trial, from_bag)
    assert trial.source == from_bag.source == str(arc.bag)
    assert trial.t.size == arc.steps + 1 and trial.has_feedforward
    # Without a bag the run writes nothing and keeps the same trial.
    bare = run_trial(settings(configs), collect=True)
    assert bare.bag is None and bare.messages == 0
    assert_same_trial(collected(bare), from_bag)
    assert collected(bare).source == IN_MEMORY_SOURCE
    assert run_trial(settings(configs)).trial is None


@pytest.mark.slow
def test_learning_from_the_collected_trial_gives_the_profile_learn_writes(
        configs: dict[str, Path], arc: TrialResult, arc_profile: Path) -> None:
    trajectory = load_trial_inputs(settings(configs)).trajectory
    profile, metrics = learn_from_trial(collected(arc), trajectory, None, **LEARNING)
    written = load_profile(arc_profile)
    assert np.array_equal(profile.times, written.times)
    assert np.array_equal(profile.offsets, written.offsets)
    assert profile.metadata.source_bag == written.metadata.source_bag == str(arc.bag)
    assert metrics == written.metadata.metrics and 'mae_total' in metrics


@pytest.mark.slow
def test_a_profile_in_memory_flies_as_the_file_learn_writes(
        configs: dict[str, Path], arc: TrialResult, arc_profile: Path) -> None:
    trajectory = load_trial_inputs(settings(configs)).trajectory
    profile, _ = learn_from_trial(collected(run_trial(settings(configs), collect=True)),
                                  trajectory, None, **LEARNING)
    in_memory = run_trial(settings(configs, profile=profile), collect=True)
    from_file = run_trial(settings(configs, profile=arc_profile), collect=True)
    assert_same_trial(collected(in_memory), collected(from_file))
    assert in_memory.saturated_steps == from_file.saturated_steps
    # The profile does act: LARC flies another trajectory than ARC, closer to the path.
    assert not np.array_equal(collected(in_memory).position, collected(arc).position)
    assert np.mean(np.abs(collected(in_memory).path_error)) < \
        np.mean(np.abs(collected(arc).path_error))


def test_a_profile_in_memory_for_another_route_is_refused(configs: dict[str, Path],
                                                          tmp_path: Path) -> None:
    other = load_trial_inputs(settings(
        configs, guidance_overrides={'trajectory.cage_radius': 8.0})).trajectory
    profile, _ = learn_from_trial(_steady_trial(other), other, None, source_bag='draw 3',
                                  **LEARNING)
    with pytest.raises(ProfileError, match=r'the in-memory profile of iteration 1 \(learned '
                                           r'from draw 3\) was learned on trajectory'):
        run_trial(settings(configs, profile=profile, bag=tmp_path / 'bag'), collect=True)
    assert not (tmp_path / 'bag').exists()


def _steady_trial(trajectory) -> Trial:
    """Return a trial that flew ``trajectory`` 0.1 m off to the side, without feedforward."""
    t = np.arange(0.0, trajectory.duration + 1e-9, 0.01)
    reference = np.array([trajectory.sample(float(s)).position for s in t])
    zeros = np.zeros((t.size, 3))
    return Trial(t=t, position=reference, reference_position=reference,
                 path_error=zeros + np.array([0.0, 0.1, 0.0]), attitude_error=zeros[:, :2],
                 feedforward=zeros, has_feedforward=False, source='a steady trial')


@pytest.mark.slow
def test_a_guidance_override_flies_as_the_edited_file(configs: dict[str, Path],
                                                      tmp_path: Path) -> None:
    overrides = {'trajectory.cage_radius': 8.5, 'trajectory.depth_span': 1.2}
    edited_file = tmp_path / 'larc_guidance.yaml'
    edited_file.write_text(edited(configs['guidance'].read_text(),
                                  ('cage_radius: 9.7', 'cage_radius: 8.5'),
                                  ('depth_span: 0.87', 'depth_span: 1.2')))
    overridden = settings(configs, guidance_overrides=overrides)
    by_file = settings(configs, guidance_config=edited_file)
    route = load_trial_inputs(overridden).trajectory
    assert route.trajectory_id == load_trial_inputs(by_file).trajectory.trajectory_id
    assert route.trajectory_id != load_trial_inputs(settings(configs)).trajectory.trajectory_id
    flown = collected(run_trial(overridden, collect=True))
    assert_same_trial(flown, collected(run_trial(by_file, collect=True)))
    assert np.max(np.abs(flown.reference_position[:, :2])) == pytest.approx(8.5, abs=1e-6)


def test_guidance_overrides_reach_the_publisher_and_guidance(configs: dict[str, Path]) -> None:
    inputs = load_trial_inputs(settings(configs, guidance_overrides={'gains.k_x': 0.9}))
    assert inputs.gains.k_x == 0.9
    with pytest.raises(ParameterError, match=r'reference rate \(50.0 Hz\) to match'):
        load_trial_inputs(settings(configs, guidance_overrides={'rate': 50.0}))


@pytest.mark.parametrize(('overrides', 'message'), [
    ({'trajectory.cage_radus': 8.0},
     "guidance_overrides names 'trajectory.cage_radus', not a parameter of the trajectory "
     'publisher or guidance'),
    ({'trajectory.cage_radius': 8},
     r'trajectory.cage_radius in guidance_overrides: expected double, got integer 8 '
     r'\(ROS 2 rejects an integer for a double'),
    ({'trajectory.cage_radius': '8.0'},
     'trajectory.cage_radius in guidance_overrides: expected double, got string'),
    ({'trajectory.cage_radius': -1.0},
     r'trajectory.cage_radius in guidance_overrides: -1.0 is below the minimum'),
    ({'max_reference_age': 0.1},
     'guidance_overrides sets max_reference_age, which only configures the ROS node'),
    ({'profile': 'k1.profile.csv'}, 'a profile is TrialSettings.profile'),
    ({'trajectory.kind': 'waypoints'}, 'trajectory.waypoints_file is empty'),
])
def test_bad_guidance_overrides_are_refused_naming_them(configs: dict[str, Path],
                                                        overrides: dict[str, object],
                                                        message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        load_trial_inputs(settings(configs, guidance_overrides=overrides))


def test_an_unknown_simulator_override_is_refused_naming_it(configs: dict[str, Path]) -> None:
    with pytest.raises(ParameterError, match=r'sim_overrides names faults\.dorp, not parameters '
                                             'of auv_sim_node'):
        load_trial_inputs(settings(configs, sim_overrides={'faults.dorp': 0.1}))


@pytest.mark.slow
def test_collect_under_odometry_faults_is_the_trial_read_from_the_bag(
        configs: dict[str, Path], tmp_path: Path) -> None:
    faults = {'faults.drop': 0.05, 'faults.delay': 0.05, 'faults.delay_steps': 2,
              'faults.duplicate': 0.05, 'faults.seed': 2}
    result = run_trial(settings(configs, bag=tmp_path / 'faults', sim_overrides=faults),
                       collect=True)
    assert result.faults is not None and result.faults.dropped > 50 \
        and result.faults.delayed > 50 and result.faults.duplicated > 50
    assert result.bag is not None
    from_bag = read_trial(result.bag, duration=result.simulated_s)
    assert_same_trial(collected(result), from_bag)
    assert collected(result).t.size < result.steps + 1  # the dropped states are missing


@pytest.mark.slow
def test_collect_refuses_a_faulty_trial_as_the_reader_refuses_its_bag(
        configs: dict[str, Path], tmp_path: Path) -> None:
    outage = {'faults.outage_start': 12.0, 'faults.outage_duration': 1.0}
    bag = tmp_path / 'outage'
    with pytest.raises(BagError, match=r'gap in the paired odometry at trial time 1[12].\d\d s')\
            as collecting:
        run_trial(settings(configs, bag=bag, sim_overrides=outage), collect=True)
    with pytest.raises(BagError) as reading:
        read_trial(bag, duration=30.0)
    assert str(collecting.value) == str(reading.value)
    with pytest.raises(BagError, match=re.escape(IN_MEMORY_SOURCE) + ' has a 1.01 s gap'):
        run_trial(settings(configs, sim_overrides=outage), collect=True)


def test_a_profile_object_is_taken_as_it_is(configs: dict[str, Path]) -> None:
    route = load_trial_inputs(settings(configs)).trajectory.trajectory_id
    profile = FeedforwardProfile(np.array([0.0, 30.0]), np.zeros((2, 3)),
                                 ProfileMetadata(iteration=1, trajectory_id=route))
    assert load_trial_inputs(settings(configs, profile=profile)).profile is profile


def test_the_route_table_serves_the_uncached_round_trips_bit_for_bit(
        configs: dict[str, Path]) -> None:
    trajectory = load_trial_inputs(settings(configs)).trajectory
    forget_route_references()
    table = route_references(trajectory)
    assert len(table) == 0
    # The stamps of every step, the route's end and a stamp past it (held at the end).
    for ns in (*range(0, 30_000_000_001, 10_000_000), 30_004_000_000):
        received = table.received(ns)
        assert received == reference_at(trajectory, ns)
        assert table.received(ns) is received  # kept, not computed again
        assert table.recorded(ns) == received_reference(received)
    assert len(table) == 3002
    state = VehicleState(t=12.34, eta=(1.0, 2.0, 3.0, 0.1, 0.2),
                         nu=(0.5, 0.01, 0.02, 0.003, 0.004))
    assert table.as_received(state) == as_received(state, trajectory)


def sample_bits(sample: ReferenceSample) -> list[str]:
    """Every float of ``sample`` in hex: equal lists are equal bits (-0.0 is not 0.0)."""
    values = []
    for name in (field.name for field in fields(ReferenceSample)):
        value = getattr(sample, name)
        values.extend(float(v).hex() for v in (value if isinstance(value, tuple) else (value,)))
    return values


def test_a_prepared_route_table_serves_the_uncached_round_trips_bit_for_bit(
        configs: dict[str, Path]) -> None:
    trajectory = load_trial_inputs(settings(configs)).trajectory
    assert isinstance(trajectory, NetCageSpiral)
    # Both stages, the stage boundary's neighbourhood, the route's end and a stamp past it.
    stamps = [*range(0, 30_000_000_001, 10_000_000), 30_004_000_000, 9_999_999_999,
              10_000_000_001]
    table = RouteReferences(trajectory)
    table.prepare(stamps)
    assert len(table) == len(stamps)
    for ns in stamps:
        received = table.received(ns)
        assert sample_bits(received) == sample_bits(reference_at(trajectory, ns))
        assert sample_bits(table.recorded(ns)) == sample_bits(received_reference(received))
    # A stamp it was not given is computed alone, as before.
    assert sample_bits(table.recorded(12_345_678_901)) == sample_bits(
        received_reference(reference_at(trajectory, 12_345_678_901)))
    # Stamps of both blocks at once, out of order and repeated: each its own reference.
    mixed = [stamps[7], 12_345_678_901, stamps[0], stamps[7]]
    lanes = unstack_samples(table.recorded_lanes(mixed), len(mixed))
    assert [sample_bits(s) for s in lanes] == [sample_bits(table.recorded(ns)) for ns in mixed]
    # The lanes of a waypoint route are its samples one by one.
    route = WaypointRoute(np.array([0.0, 10.0, 20.0, 30.0, 40.0]),
                          np.array([[0.0, 0.0, 1.0], [10.0, 2.0, 1.5], [20.0, 8.0, 2.0],
                                    [25.0, 18.0, 3.0], [26.0, 30.0, 4.0]]))
    times = np.linspace(0.0, 40.0, 57)
    lanes = unstack_samples(route.sample(times, LANES), times.size)
    assert [sample_bits(s) for s in lanes] == [sample_bits(route.sample(t))
                                               for t in times.tolist()]
    with pytest.raises(TrajectoryError, match=r'trial time 40\.5 s is outside'):
        trajectory.sample(np.array([1.0, 40.5, -1.0]), LANES)


def test_one_route_is_kept_at_a_time(configs: dict[str, Path]) -> None:
    route = load_trial_inputs(settings(configs)).trajectory
    other = load_trial_inputs(settings(
        configs, guidance_overrides={'trajectory.cage_radius': 8.5})).trajectory
    table = route_references(route)
    assert route_references(load_trial_inputs(settings(configs)).trajectory) is table
    replaced = route_references(other)
    assert replaced is not table and replaced.key != table.key
    assert route_references(route) is not table  # the first route's table was dropped
    forget_route_references()
    assert len(route_references(route)) == 0


@pytest.mark.slow
def test_flights_on_a_warm_route_table_are_the_flights_on_a_cold_one(
        configs: dict[str, Path], tmp_path: Path) -> None:
    forget_route_references()
    cold = run_trial(settings(configs, bag=tmp_path / 'cold'), collect=True)
    assert cold.bag is not None
    trajectory = load_trial_inputs(settings(configs)).trajectory
    table = route_references(trajectory)
    assert len(table) == cold.steps + 1
    # RC warms the table as well; ARC then takes every reference from it, with and without
    # a bag, and flies and collects what the cold flight did and its bag holds.
    run_trial(settings(configs, controller_type='rc'))
    warm = run_trial(settings(configs), collect=True)
    warm_bag = run_trial(settings(configs, bag=tmp_path / 'warm'), collect=True)
    assert route_references(trajectory) is table and len(table) == cold.steps + 1
    from_bag = read_trial(cold.bag, duration=cold.simulated_s)
    for result in (cold, warm, warm_bag):
        assert_same_trial(collected(result), from_bag)
        assert result.saturated_steps == cold.saturated_steps
    assert warm_bag.bag is not None
    assert_same_trial(read_trial(warm_bag.bag, duration=cold.simulated_s), from_bag)
    # A flight on another route after this one is that route's flight on a cold table.
    other = settings(configs, guidance_overrides={'trajectory.cage_radius': 8.5})
    after = collected(run_trial(other, collect=True))
    forget_route_references()
    assert_same_trial(after, collected(run_trial(other, collect=True)))


def test_a_route_that_cannot_be_sampled_leaves_no_bag(
        configs: dict[str, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(self: RouteReferences, stamps: object) -> None:
        raise TrajectoryError('the route cannot be sampled')

    forget_route_references()
    monkeypatch.setattr(RouteReferences, 'prepare', refuse)
    with pytest.raises(TrajectoryError):
        run_trial(settings(configs, bag=tmp_path / 'bag'))
    assert not (tmp_path / 'bag').exists() and list(tmp_path.iterdir()) == []


def test_no_stamps_give_no_lanes(configs: dict[str, Path]) -> None:
    table = RouteReferences(load_trial_inputs(settings(configs)).trajectory)
    empty = table.recorded_lanes([])
    assert empty.t.shape == (0,) and all(c.shape == (0,) for c in empty.position)
