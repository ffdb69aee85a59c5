"""
Zero-order hold of the wrench command between control messages.

The simulator applies the last valid command at every step: zero before the first one, and
the previous valid one when a command carrying NaN or inf arrives (a broken controller must
not poison the plant state). What the node does with a refusal, a throttled warning, is the
node's business; this class only decides and counts.
"""

from __future__ import annotations

import math

from larc_common.state import WrenchCommand

ZERO_COMMAND = WrenchCommand(0.0, 0.0, 0.0)


class CommandHold:
    """The command in force, with the count of refused commands."""

    def __init__(self) -> None:
        self.command = ZERO_COMMAND
        self.refused = 0
        self.accepted = 0

    def offer(self, command: WrenchCommand) -> bool:
        """Take ``command`` if all its values are finite; return whether it was taken."""
        if math.isfinite(command.tau1) and math.isfinite(command.tau2) and math.isfinite(
                command.tau3):
            self.command = command
            self.accepted += 1
            return True
        self.refused += 1
        return False
