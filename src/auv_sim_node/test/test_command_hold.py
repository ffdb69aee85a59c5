"""The simulator's command hold."""

import math

from auv_sim_node.command_hold import CommandHold, ZERO_COMMAND
from larc_common.state import WrenchCommand
import pytest


def test_zero_before_the_first_command_then_the_last_valid_one() -> None:
    hold = CommandHold()
    assert hold.command == ZERO_COMMAND
    assert hold.offer(WrenchCommand(3.0, 0.1, -0.1))
    assert hold.command == WrenchCommand(3.0, 0.1, -0.1)


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize('channel', range(3))
def test_non_finite_commands_are_refused_and_the_last_valid_one_held(bad: float,
                                                                     channel: int) -> None:
    hold = CommandHold()
    hold.offer(WrenchCommand(3.0, 0.1, -0.1))
    values = [1.0, 1.0, 1.0]
    values[channel] = bad
    assert not hold.offer(WrenchCommand(*values))
    assert hold.command == WrenchCommand(3.0, 0.1, -0.1)
    assert (hold.accepted, hold.refused) == (1, 1)
