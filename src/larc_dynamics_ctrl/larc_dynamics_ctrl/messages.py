"""
The controller's diagnostics and parameter-estimate messages (duck-typed, see larc_common).

``/diagnostics``: a ``diagnostic_msgs/DiagnosticArray`` with one status,
``larc_controller: velocity control``, carrying the level and message of the last
:class:`~larc_dynamics_ctrl.controller.ControlOutput` and the key values of
:meth:`~larc_dynamics_ctrl.controller.DynamicController.diagnostic_values`.
``auv/controller/parameter_estimates``: a ``std_msgs/Float64MultiArray`` whose one dimension
is labelled with the estimate names, comma-separated, in the order of ``data``. The level
constants come from the message class (``bytes`` in rclpy, ``int`` in rosbags) and the data
from ``types.float64_sequence`` (rclpy refuses a numpy array): each class takes only its own.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from larc_common import conversions as cv
from larc_dynamics_ctrl.controller import ControllerStatus, ControlOutput, LEVEL_NAMES

STATUS_NAME = 'larc_controller: velocity control'
"""Name of the controller's diagnostic status (``node: task``, as diagnostic_updater does)."""

HARDWARE_ID = 'auv'


def diagnostic_level(types: cv.MessageTypes, level: int) -> Any:
    """Return the ``DiagnosticStatus`` constant for ``level`` (0 OK, 1 WARN, 2 ERROR)."""
    return getattr(types.DiagnosticStatus, LEVEL_NAMES[level])


def diagnostics_msg(types: cv.MessageTypes, t: float, controller: ControllerStatus,
                    output: ControlOutput) -> Any:
    """Build the ``DiagnosticArray`` reporting ``output`` of ``controller`` at ``t`` [s]."""
    values = [types.KeyValue(key=key, value=value)
              for key, value in controller.diagnostic_values(t)]
    status = types.DiagnosticStatus(level=diagnostic_level(types, output.level),
                                    name=STATUS_NAME, message=output.message,
                                    hardware_id=HARDWARE_ID, values=values)
    return types.DiagnosticArray(header=cv.header(types, t, ''), status=[status])


def estimates_msg(types: cv.MessageTypes, names: Sequence[str],
                  values: Sequence[float]) -> Any:
    """
    Build the ``Float64MultiArray`` of the estimates ``values`` named ``names``.

    Raises
    ------
    ValueError
        If the two have different lengths, or a name contains a comma.

    """
    if len(names) != len(values):
        raise ValueError(f'{len(names)} names for {len(values)} estimates')
    if any(',' in name for name in names):
        raise ValueError(f'estimate names must not contain commas: {names!r}')
    n = len(values)
    layout = types.MultiArrayLayout(
        dim=[types.MultiArrayDimension(label=','.join(names), size=n, stride=n)],
        data_offset=0)
    return types.Float64MultiArray(layout=layout, data=types.float64_sequence(values))


def estimates_from_msg(msg: Any) -> dict[str, float]:
    """
    Return the estimates of a parameter-estimate message by name.

    Raises
    ------
    ValueError
        If the label does not name every value.

    """
    dims = msg.layout.dim
    names = dims[0].label.split(',') if dims and dims[0].label else []
    data = [float(x) for x in msg.data]
    if len(names) != len(data):
        raise ValueError(f'parameter estimates label names {len(names)} values, the message '
                         f'carries {len(data)}')
    return dict(zip(names, data, strict=True))
