"""
launch_testing check of the whole SIL stack on a ROS 2 Jazzy machine.

Runs the stack on a 60 s route in lockstep and checks that the launch ends by itself when
the route is complete, with a bag the learner can read. Run with
``launch_test src/larc_bringup/test/test_sil_launch.py`` or ``colcon test`` where ROS 2 is
sourced; elsewhere it is skipped with the reason below.
"""

import os
from pathlib import Path
import tempfile
import unittest

import pytest

REASON = 'needs a sourced ROS 2 Jazzy (rclpy, launch_testing); runs on a Jazzy machine only'
pytest.importorskip('rclpy', reason=REASON)
pytest.importorskip('launch_testing', reason=REASON)
# A DDS domain of the test's own (unless one is set), away from other ROS traffic; the
# launched processes inherit it.
os.environ.setdefault('ROS_DOMAIN_ID', str(10 + os.getpid() % 90))

# pytest is imported above for the skips, out of ament's import order: a bare noqa, since
# ruff does not know flake8-import-order's I100.
from ament_index_python.packages import get_package_share_directory  # noqa
from ilc_learner.learning import learn  # noqa: E402
from ilc_learner.trial import read_trial  # noqa: E402
from ilc_learner.update import DEFAULT_GAIN, QFilter  # noqa: E402
import launch  # noqa: E402
from launch.launch_description_sources import PythonLaunchDescriptionSource  # noqa: E402
import launch_testing.actions  # noqa: E402
import launch_testing.asserts  # noqa: E402

WORK = Path(tempfile.mkdtemp(prefix='larc_sil_launch_'))
BAG = WORK / 'bag'


def _short_config_dir() -> str:
    share = Path(get_package_share_directory('larc_bringup')) / 'config'
    guidance = (share / 'larc_guidance.yaml').read_text()
    for old, new in (('spiral_duration: 150.0', 'spiral_duration: 20.0'),
                     ('spiral_turn_rate: 0.12566370614359174', 'spiral_turn_rate: 0.14'),
                     ('helix_duration: 450.0', 'helix_duration: 40.0'),
                     ('depth_span: 19.55', 'depth_span: 1.74')):
        guidance = guidance.replace(old, new)
    (WORK / 'larc_guidance.yaml').write_text(guidance)
    for name in ('auv_sim.yaml', 'larc_dynamics_ctrl.yaml'):
        (WORK / name).write_text((share / name).read_text())
    return str(WORK)


@pytest.mark.launch_test
def generate_test_description():
    """Include the SIL launch file on the short route."""
    path = os.path.join(get_package_share_directory('larc_bringup'), 'launch',
                        'larc_sil.launch.py')
    arguments = {'config_dir': _short_config_dir(), 'out': str(BAG), 'controller': 'arc'}
    stack = launch.actions.IncludeLaunchDescription(PythonLaunchDescriptionSource(path),
                                                    launch_arguments=arguments.items())
    return launch.LaunchDescription([stack, launch_testing.actions.ReadyToTest()])


class TestRuns(unittest.TestCase):
    """The stack runs until the route is complete."""

    def test_route_completes(self, proc_output):
        proc_output.assertWaitFor('route complete', timeout=120, stream='stderr')


@launch_testing.post_shutdown_test()
class TestAfterShutdown(unittest.TestCase):
    """Every process exited cleanly and the bag serves the learner."""

    def test_exit_codes(self, proc_info):
        launch_testing.asserts.assertExitCodes(proc_info, allowable_exit_codes=[0, -2, -15])

    def test_the_launch_ended_because_the_route_was_complete(self, proc_info, proc_output):
        # The trajectory publisher exits 0 by itself at the route's end (exit_when_complete,
        # which only reaches it because the launch qualifies the node's name); a launch
        # ended by launch_testing would have stopped it with a signal.
        info = [i for i in proc_info.process_names() if 'trajectory_publisher' in i]
        self.assertEqual(len(info), 1, proc_info.process_names())
        self.assertEqual(proc_info[info[0]].returncode, 0)
        launch_testing.asserts.assertInStderr(proc_output, 'route complete', info[0])

    def test_bag_is_a_complete_trial_the_learner_accepts(self):
        trial = read_trial(BAG)
        self.assertEqual(trial.t[0], 0.0)  # the simulator held t = 0 until all were up
        self.assertGreater(trial.t[-1], 59.9)
        self.assertLess(abs(trial.path_error).max(), 2.0)
        learn(BAG, WORK / 'k1.profile.csv', previous_path=None,
              config=WORK / 'larc_guidance.yaml', gain=DEFAULT_GAIN, q_filter=QFilter('unity'),
              dt=0.01, force=False)
        self.assertTrue((WORK / 'k1.profile.csv').is_file())
