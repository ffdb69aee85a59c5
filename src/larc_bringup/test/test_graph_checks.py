"""What the graph runner checks of a finished trial's bag, on bags written here."""

from pathlib import Path

from larc_bringup.graph import bag_message_count, check_odometry_recorded, GraphError
from larc_common import conversions as cv
from larc_common import topics
from larc_common.state import VehicleState
from larc_recording.bag import jazzy_typestore
from larc_recording.recording import Recording
import pytest


def _bag(path: Path, count: int) -> Path:
    typestore = jazzy_typestore()
    types = cv.message_types_from_typestore(typestore)
    recording = Recording(path, (topics.ODOMETRY, topics.WRENCH_COMMAND))
    for k in range(count):
        msg = cv.odometry_msg(types, VehicleState(t=0.01 * k, eta=(0.0,) * 5,
                                                  nu=(1.0,) + (0.0,) * 4))
        recording.write(topics.ODOMETRY, bytes(typestore.serialize_cdr(
            msg, topics.ODOMETRY.msgtype)), k)
    recording.close()
    return path


def test_counts_come_from_the_bags_metadata(tmp_path: Path) -> None:
    bag = _bag(tmp_path / 'bag', 7)
    assert bag_message_count(bag, topics.ODOMETRY.name) == 7
    assert bag_message_count(bag, '/auv/odometry') == 7
    assert bag_message_count(bag, topics.WRENCH_COMMAND.name) == 0  # recorded, none came
    assert bag_message_count(bag, topics.CLOCK.name) == 0  # not in the bag


def test_a_bag_short_of_what_the_simulator_published_fails_the_trial(tmp_path: Path) -> None:
    bag = _bag(tmp_path / 'bag', 5999)
    check_odometry_recorded(bag, 5999, tmp_path / 'logs')  # complete: no error
    with pytest.raises(GraphError, match=r'holds 5999 of the 6001 odometry messages the '
                                         r'simulator published: the recorder lost 2 \(see '
                                         r'.*larc_recorder\.log\)'):
        check_odometry_recorded(bag, 6001, tmp_path / 'logs')
