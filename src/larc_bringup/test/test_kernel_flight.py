"""
A flight as one kernel flies the objects' trial bit for bit, on either backend.

The route is 30 s (10 s spiral, 20 s helix), disturbed from t = 0, with odometry noise, a
command delay of two steps and an actuator lag, started 0.4 m off the route: every part of
the loop the campaign's draws reach.
"""

from collections import Counter
from dataclasses import replace
from pathlib import Path

from auv_sim_node.config import build_noise, build_plant
from auv_sim_node.plant import PlantError
from ilc_learner.learning import learn_from_trial
from ilc_learner.trial import Trial
from ilc_learner.update import DEFAULT_GAIN, QFilter
from larc_bringup import kernel_flight
from larc_bringup.lockstep_runner import run_trial, TrialResult
from larc_bringup.trial_inputs import load_trial_inputs, TrialSettings
from larc_common import kernels, topics
from larc_dynamics_ctrl.config import controller_from_config
from larc_guidance.ffc_los import FfcLosGuidance
from larc_guidance.profile import FeedforwardProfile
import numpy as np
import pytest
from routes import write_noisy_thirty_second_route

CONFIG = Path(__file__).resolve().parents[3] / 'config'
ARRAYS = ('t', 'position', 'reference_position', 'path_error', 'attitude_error', 'feedforward')
BACKENDS = ['interpreted', pytest.param('compiled', marks=pytest.mark.slow)]


@pytest.fixture(scope='module')
def configs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Parameter files of the 30 s route, noisy, disturbed from t = 0, started off it."""
    return write_noisy_thirty_second_route(tmp_path_factory.mktemp('configs'))


def settings(configs: dict[str, Path], **options: object) -> TrialSettings:
    """Return a trial on the 30 s route: delay 2 steps, lag 0.05 s, 0.4 m off the route."""
    return replace(TrialSettings(sim_config=configs['sim'], guidance_config=configs['guidance'],
                                 controller_config=configs['controller'],
                                 command_delay_steps=2, actuator_time_constant=0.05,
                                 sim_overrides={'initial_eta': [0.3, -0.2, 0.55, 0.0,
                                                                0.05]}),
                   **options)


def trial(result: TrialResult) -> Trial:
    assert result.trial is not None
    return result.trial


def assert_same_flight(mine: TrialResult, theirs: TrialResult) -> None:
    """Assert that the kernel flew ``mine``, the objects ``theirs``, with the same numbers."""
    assert (mine.loop, theirs.loop) == ('kernel', 'objects')
    assert mine.saturated_steps == theirs.saturated_steps
    assert mine.steps == theirs.steps
    for name in ARRAYS:
        a, b = getattr(trial(mine), name), getattr(trial(theirs), name)
        assert a.shape == b.shape, name
        assert np.array_equal(a.view(np.int64), b.view(np.int64)), name  # bits, signs too
    assert trial(mine).has_feedforward == trial(theirs).has_feedforward


@pytest.fixture(scope='module')
def objects(configs: dict[str, Path]) -> dict[str, TrialResult]:
    """ARC, LARC k = 1 (learned from that ARC) and RC, flown through the objects."""
    arc = run_trial(settings(configs), collect=True, loop='objects')
    trajectory = load_trial_inputs(settings(configs)).trajectory
    profile, _ = learn_from_trial(trial(arc), trajectory, None, gain=DEFAULT_GAIN,
                                  q_filter=QFilter('unity'), dt=0.01, window=(5.0, 25.0))
    larc = run_trial(settings(configs, profile=profile), collect=True, loop='objects')
    rc = run_trial(settings(configs, controller_type='rc'), collect=True, loop='objects')
    return {'arc': arc, 'larc': larc, 'rc': rc, 'profile': profile}


# What the campaign's draws reach besides the settings above: no delay and no lag (the
# plant acting on this step's command), one step of delay, no noise at all, and a
# disturbance that starts during the route or after it.
VARIANTS: dict[str, dict[str, object]] = {
    'delay 0, no lag, disturbance from 12 s': {
        'command_delay_steps': 0, 'actuator_time_constant': 0.0,
        'sim_overrides': {'disturbance.onset': 12.0}},
    'delay 1, lag 0.1 s, no noise, no disturbance on the route': {
        'command_delay_steps': 1, 'actuator_time_constant': 0.1,
        'sim_config': CONFIG / 'auv_sim.yaml'},
}


@pytest.mark.parametrize('backend', BACKENDS)
def test_the_kernel_flies_arc_larc_and_rc_as_the_objects_do(
        configs: dict[str, Path], objects: dict, backend: str) -> None:
    kernels.use(backend)
    assert objects['arc'].saturated_steps != (0, 0, 0)  # the clip and the bound are reached
    assert np.any(trial(objects['larc']).feedforward != 0.0)
    for name, options in (('arc', {}), ('larc', {'profile': objects['profile']}),
                          ('rc', {'controller_type': 'rc'})):
        flown = run_trial(settings(configs, **options), collect=True, loop='kernel')
        assert_same_flight(flown, objects[name])
    # Without collecting, the same flight and nothing kept.
    bare = run_trial(settings(configs), loop='kernel')
    assert bare.trial is None and bare.saturated_steps == objects['arc'].saturated_steps
    assert bare.loop == 'kernel'
    # auto: the kernel when compiled, the objects interpreted.
    assert run_trial(settings(configs)).loop == ('kernel' if backend == 'compiled'
                                                 else 'objects')


@pytest.mark.parametrize('backend', BACKENDS)
@pytest.mark.parametrize('variant', VARIANTS)
def test_the_kernel_flies_the_draws_other_latencies_seas_and_sensors(
        configs: dict[str, Path], objects: dict, backend: str, variant: str) -> None:
    options = VARIANTS[variant]
    kernels.use(backend)
    profile: FeedforwardProfile = objects['profile']
    # A profile over the first half of the route only: zero past its end.
    short = FeedforwardProfile(profile.times[:1500], profile.offsets[:1500], profile.metadata)
    for flight in ({}, {'profile': short}, {'controller_type': 'rc'}):
        by_objects = run_trial(settings(configs, **options, **flight), collect=True,
                               loop='objects')
        assert_same_flight(run_trial(settings(configs, **options, **flight), collect=True,
                                     loop='kernel'), by_objects)
    inputs = load_trial_inputs(settings(configs, **options))
    assert inputs.sim.command_delay_steps == options['command_delay_steps']


@pytest.mark.parametrize('backend', BACKENDS)
def test_a_profile_on_a_grid_not_uniform_is_looked_up_as_the_object_does(
        configs: dict[str, Path], objects: dict, backend: str) -> None:
    kernels.use(backend)
    learned: FeedforwardProfile = objects['profile']
    times = learned.times.copy()
    times[1::2] += 0.003  # not uniform: bisection, not division
    profile = FeedforwardProfile(times, learned.offsets, learned.metadata)
    assert not profile.kernel_terms()[2]
    by_objects = run_trial(settings(configs, profile=profile), collect=True, loop='objects')
    assert_same_flight(run_trial(settings(configs, profile=profile), collect=True,
                                 loop='kernel'), by_objects)


@pytest.mark.parametrize('backend', BACKENDS)
def test_a_flight_off_the_usual_path_is_flown_again_by_the_objects(
        configs: dict[str, Path], monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
        backend: str) -> None:
    # A pitch disturbance no vehicle holds: the state leaves the model's domain, the kernel
    # stops at that step, and the objects fly the trial again and raise what they raise.
    kernels.use(backend)
    returned = []
    fly = kernel_flight.fly
    monkeypatch.setattr(kernel_flight, 'fly',
                        lambda *a, **kw: returned.append(fly(*a, **kw)) or returned[-1])
    wild = {'sim_overrides': {'disturbance.onset': 2.0,
                              'disturbance.pitch.amplitudes': [60.0, 0.2]}}
    for controller in ('arc', 'rc'):
        with pytest.raises(PlantError) as by_objects:
            run_trial(settings(configs, controller_type=controller, **wild), collect=True,
                      loop='objects')
        with pytest.raises(PlantError) as by_kernel:
            run_trial(settings(configs, controller_type=controller, **wild), collect=True,
                      loop='kernel')
        assert returned[-1] is None
        assert str(by_kernel.value) == str(by_objects.value)
        assert 'left the model domain' in str(by_kernel.value)
    # With a bag: the objects record the steps and remove the partial bag, as always.
    bag = tmp_path / 'arc'
    with pytest.raises(PlantError, match='left the model domain'):
        run_trial(settings(configs, bag=bag, **wild), loop='kernel')
    assert len(returned) == 3 and returned[-1] is None
    assert list(tmp_path.iterdir()) == []


def test_the_kernel_flies_only_what_it_supports_and_refuses_before_writing(
        configs: dict[str, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    inputs = load_trial_inputs(settings(configs, controller_type='pid'))
    pid = controller_from_config(inputs.controller)
    assert 'PID' in kernel_flight.supports(pid)
    bag = tmp_path / 'bag'
    with pytest.raises(ValueError, match='loop=kernel: the PID law'):
        run_trial(settings(configs, controller_type='pid', bag=bag), loop='kernel')
    known = load_trial_inputs(settings(configs, latency_known=True))
    assert 'predictor' in kernel_flight.supports(controller_from_config(known.controller))
    with pytest.raises(ValueError, match='loop=kernel: odometry faults'):
        run_trial(settings(configs, bag=bag, sim_overrides={'faults.drop': 0.1}),
                  loop='kernel')
    with pytest.raises(ValueError, match='loop=kernel: a progress callback'):
        run_trial(settings(configs, bag=bag), lambda t, duration: None, loop='kernel')
    with pytest.raises(ValueError, match="unknown loop 'fast'"):
        run_trial(settings(configs), loop='fast')
    assert list(tmp_path.iterdir()) == []  # nothing written, not even a partial bag
    # The kernel interrupted (numba compiling, a ^C): the partial bag goes.

    def interrupted(*args: object, **kwargs: object) -> None:
        raise RuntimeError('interrupted')
    monkeypatch.setattr(kernel_flight, 'fly', interrupted)
    with pytest.raises(RuntimeError, match='interrupted'):
        run_trial(settings(configs, bag=bag), loop='kernel')
    assert list(tmp_path.iterdir()) == []
    monkeypatch.undo()
    # An object already used is refused, not flown from where it stands.
    inputs = load_trial_inputs(settings(configs))
    plant = build_plant(inputs.sim)
    plant.step(0.0, 0.0, 0.0)
    guidance = FfcLosGuidance(inputs.gains, inputs.trajectory.trajectory_id)
    with pytest.raises(ValueError, match='objects as built'):
        kernel_flight.fly(plant, build_noise(inputs.sim), guidance,
                          controller_from_config(inputs.controller), 1, [0.0, 0.01],
                          [0.0, 0.01], np.zeros((2, kernel_flight.REFERENCE_COLUMNS)))


def bag_messages(bag: Path) -> list[tuple[str, int, bytes]]:
    """Return every message of the bag: topic, log time [ns] and CDR bytes, in file order."""
    from mcap.reader import make_reader
    messages = []
    for file in sorted(bag.glob('*.mcap')):
        with file.open('rb') as stream:
            for _, channel, message in make_reader(stream).iter_messages():
                messages.append((channel.topic, message.log_time, bytes(message.data)))
    return messages


@pytest.mark.parametrize('backend', BACKENDS)
def test_a_flight_as_one_kernel_writes_the_objects_bag_byte_for_byte(
        configs: dict[str, Path], objects: dict, tmp_path: Path, backend: str) -> None:
    kernels.use(backend)
    for name, options in (('arc', {}), ('larc', {'profile': objects['profile']}),
                          ('rc', {'controller_type': 'rc'})):
        by_objects = run_trial(settings(configs, bag=tmp_path / f'{name}_objects', **options),
                               collect=True, loop='objects')
        by_kernel = run_trial(settings(configs, bag=tmp_path / f'{name}_kernel', **options),
                              collect=True, loop='kernel')
        assert by_kernel.bag is not None and by_objects.bag is not None
        assert by_kernel.messages == by_objects.messages > 10 * by_kernel.steps
        mine, theirs = bag_messages(by_kernel.bag), bag_messages(by_objects.bag)
        assert len(mine) == by_kernel.messages
        counts = Counter(topic.lstrip('/') for topic, _, _ in mine)
        # The status topics too: throttled diagnostics, decimated estimates.
        assert counts[topics.DIAGNOSTICS.name.lstrip('/')] > 1
        assert counts[topics.PARAMETER_ESTIMATES.name] > 1
        assert mine == theirs, name
        assert_same_flight(by_kernel, by_objects)
        assert trial(by_kernel).source == str(by_kernel.bag)
