"""
The software-in-the-loop stack end to end on a shortened route, with no ROS installed.

Plant, guidance and controller cores run in the embedded runner, which records real bags;
the learner reads them and writes profiles; the metrics come from the bags. This is also
where the sign convention of the feedforward (larc_guidance.ffc_los) is proven in closed
loop: learning must shrink the error trial after trial.
"""

from pathlib import Path

from ilc_learner.learning import learn
from ilc_learner.metrics import trial_metrics
from ilc_learner.trial import read_trial
from ilc_learner.update import DEFAULT_GAIN, next_feedforward, QFilter
from larc_bringup.lockstep_runner import run_trial
from larc_bringup.trial_inputs import TrialSettings
from larc_common.params import load_parameters
from larc_guidance.config import build_trajectory, GUIDANCE_NODE, GUIDANCE_SCHEMA
from larc_guidance.profile import FeedforwardProfile, load_profile, ProfileMetadata, save_profile
import pytest
from rosbags.rosbag2 import Reader
import yaml

pytestmark = pytest.mark.slow  # whole trials or nodes over DDS: seconds each

WINDOW = (0.0, 60.0)


def _trial(configs: dict[str, Path], bag: Path, profile: Path | None = None,
           controller: str = 'arc', model_error: float = 0.0,
           guidance: Path | None = None) -> float:
    run_trial(TrialSettings(controller_type=controller, profile=profile, bag=bag,
                            sim_config=configs['sim'],
                            guidance_config=guidance or configs['guidance'],
                            controller_config=configs['controller'], model_error=model_error))
    return trial_metrics(read_trial(bag), WINDOW)['mae']['total']


def test_learning_reduces_the_error_at_every_iteration(tmp_path: Path, short_configs) -> None:
    errors, profile = [], None
    for k in range(4):
        bag = tmp_path / f'k{k}'
        errors.append(_trial(short_configs, bag, profile))
        if k < 3:
            next_profile = tmp_path / f'k{k + 1}.profile.csv'
            learn(bag, next_profile, previous_path=profile, config=short_configs['guidance'],
                  gain=DEFAULT_GAIN, q_filter=QFilter('unity'), dt=0.01, force=False)
            profile = next_profile
    print('total MAE per iteration:', errors)
    assert errors[1] < errors[0] and errors[2] < errors[1] and errors[3] < errors[2], errors
    assert errors[1] < 0.85 * errors[0]
    assert load_profile(profile).metadata.iteration == 3


def test_learning_with_the_opposite_sign_makes_it_worse(tmp_path: Path, short_configs) -> None:
    # The same update with -L_s (the literal reading of eqs. (4)-(5)) pushes the vehicle the
    # wrong way.
    first = _trial(short_configs, tmp_path / 'k0')
    times, offsets = next_feedforward(read_trial(tmp_path / 'k0'), None, duration=60.0,
                                      gain=-DEFAULT_GAIN, q_filter=QFilter('unity'),
                                      dt=0.01)
    trajectory = build_trajectory(load_parameters(GUIDANCE_SCHEMA, short_configs['guidance'],
                                                  GUIDANCE_NODE))
    wrong = tmp_path / 'wrong.profile.csv'
    save_profile(wrong, FeedforwardProfile(times, offsets, ProfileMetadata(
        iteration=1, trajectory_id=trajectory.trajectory_id)))
    assert _trial(short_configs, tmp_path / 'k1', wrong) > first


def test_bags_carry_the_graph_topics_and_read_with_an_independent_reader(
        tmp_path: Path, short_configs) -> None:
    from mcap.reader import make_reader

    bag = tmp_path / 'rc'
    _trial(short_configs, bag, controller='rc')
    with Reader(bag) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        assert reader.duration == pytest.approx(60e9, rel=1e-3)
    for name, msgtype in {'/clock': 'rosgraph_msgs/msg/Clock',
                          '/auv/odometry': 'nav_msgs/msg/Odometry',
                          '/auv/wrench_command': 'geometry_msgs/msg/WrenchStamped',
                          '/auv/reference': 'trajectory_msgs/msg/MultiDOFJointTrajectory',
                          '/auv/velocity_setpoint': 'geometry_msgs/msg/TwistStamped',
                          '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
                          '/tf_static': 'tf2_msgs/msg/TFMessage'}.items():
        assert topics[name] == msgtype
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert metadata['version'] == 9 and metadata['storage_identifier'] == 'mcap'
    mcap_file = bag / metadata['relative_file_paths'][0]
    with mcap_file.open('rb') as stream:
        reader = make_reader(stream)
        counts = {}
        for _, channel, _ in reader.iter_messages(topics=['/auv/odometry', '/clock']):
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    assert counts == {'/auv/odometry': 6001, '/clock': 6001}


def test_parametric_uncertainty_hurts_the_fixed_model_and_not_the_adaptive_one(
        tmp_path: Path, short_configs) -> None:
    def total(controller: str, model_error: float) -> float:
        bag = tmp_path / f'{controller}-{model_error}'
        run_trial(TrialSettings(controller_type=controller, bag=bag, model_error=model_error,
                                sim_config=short_configs['sim'],
                                guidance_config=short_configs['guidance'],
                                controller_config=short_configs['controller']))
        return trial_metrics(read_trial(bag), WINDOW)['mae']['total']

    rc_exact, rc_wrong = total('rc', 0.0), total('rc', 0.3)
    arc_exact, arc_wrong = total('arc', 0.0), total('arc', 0.3)
    # RC's fixed bound h_max covers most of the model error (1.564 -> 1.594 measured), ARC's
    # identification nearly all of it (1.5473 -> 1.5479).
    assert rc_wrong > 1.01 * rc_exact
    assert abs(arc_wrong - arc_exact) < 0.25 * (rc_wrong - rc_exact)
    assert arc_wrong < rc_wrong


def test_attitude_gains_above_the_los_rate_cut_the_error(tmp_path: Path, short_configs) -> None:
    # The decision in larc_guidance.ffc_los.GuidanceGains: k_theta = k_psi = 5 1/s with a
    # 30 rad/s command filter, against 1 1/s with 10 rad/s, which sits barely above the
    # LOS convergence rate U_d / Delta = 0.68 1/s.
    text = short_configs['guidance'].read_text()
    for old, new in (('k_theta: 5.0', 'k_theta: 1.0'), ('k_psi: 5.0', 'k_psi: 1.0'),
                     ('filter_frequency: 30.0', 'filter_frequency: 10.0')):
        assert old in text
        text = text.replace(old, new)
    slow = tmp_path / 'slow.yaml'
    slow.write_text(text)
    tight = _trial(short_configs, tmp_path / 'tight', model_error=0.3)
    loose = _trial(short_configs, tmp_path / 'loose', model_error=0.3, guidance=slow)
    print(f'total MAE: attitude gains 5 1/s {tight:.3f}, 1 1/s {loose:.3f}')
    assert tight < 0.5 * loose


def test_the_baselines_rank_as_in_the_seed(tmp_path: Path, short_configs) -> None:
    # Seed Table 3: ARC, then RC, then PID, under parametric uncertainty and disturbance.
    arc, rc, pid = (_trial(short_configs, tmp_path / name, controller=name, model_error=0.3)
                    for name in ('arc', 'rc', 'pid'))
    print(f'total MAE: ARC {arc:.3f}, RC {rc:.3f}, PID {pid:.3f}')
    assert arc < rc < pid
