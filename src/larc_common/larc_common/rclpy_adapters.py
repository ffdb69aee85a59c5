"""
rclpy glue shared by the nodes: parameters from a schema, QoS profiles, the main loop.

This is the only module of larc_common that imports rclpy; it is used by the node files and
never by the cores.
"""

from __future__ import annotations

import array
from collections.abc import Callable, Iterable
from dataclasses import dataclass
import math
import os
import signal
import sys
import time
from typing import Any

from larc_common.errors import UserError
from larc_common.params import (
    MissingParametersError,
    ParameterError,
    ParamSpec,
    ParamValue,
)
from larc_common.topics import QosSpec
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
import rclpy
from rclpy.duration import Duration
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """Build the ParameterDescriptor of ``spec``: description and, for scalars, its range."""
    desc = ParameterDescriptor(description=spec.description)
    if spec.kind == 'double' and (spec.minimum is not None or spec.maximum is not None):
        desc.floating_point_range = [FloatingPointRange(
            from_value=-math.inf if spec.minimum is None else float(spec.minimum),
            to_value=math.inf if spec.maximum is None else float(spec.maximum),
            step=0.0)]
    elif spec.kind == 'integer' and spec.minimum is not None and spec.maximum is not None:
        desc.integer_range = [IntegerRange(from_value=int(spec.minimum),
                                           to_value=int(spec.maximum), step=1)]
    return desc


_TYPES = {
    'bool': Parameter.Type.BOOL, 'integer': Parameter.Type.INTEGER,
    'double': Parameter.Type.DOUBLE, 'string': Parameter.Type.STRING,
    'bool_array': Parameter.Type.BOOL_ARRAY, 'integer_array': Parameter.Type.INTEGER_ARRAY,
    'double_array': Parameter.Type.DOUBLE_ARRAY, 'string_array': Parameter.Type.STRING_ARRAY,
}


@dataclass(frozen=True)
class DeclaredParameters:
    """A node's validated parameter values, and which of them took their defaults."""

    values: dict[str, ParamValue]
    defaulted: tuple[str, ...]

    def log_defaults(self, node: Node) -> None:
        """Log once which parameters took their defaults (a node's last word at start)."""
        names = ', '.join(self.defaulted) if self.defaulted else 'none'
        node.get_logger().info(f'{len(self.defaulted)} of {len(self.values)} parameters '
                               f'took their defaults: {names}')


def declare_parameters(node: Node, schema: Iterable[ParamSpec]) -> DeclaredParameters:
    """
    Declare every parameter of ``schema`` on ``node``; return the values and their sources.

    Each is declared statically typed without a value, so that what the node was given
    (``--params-file``, ``-p``, a launch file) is known exactly; a parameter left unset then
    takes its default (the node logs which, once it has started:
    :meth:`DeclaredParameters.log_defaults`). A parameter without a default that is needed
    and unset ends the node, naming every such parameter. rclpy enforces types and scalar
    ranges; array elements are checked here with the same rules as the ROS-free loader, so
    both executors accept the same files.

    Raises
    ------
    larc_common.params.ParameterError
        For a value the schema refuses, or for needed parameters left unset.

    """
    values: dict[str, ParamValue] = {}
    specs = list(schema)
    unset: list[ParamSpec] = []
    where = f'parameter of node {node.get_name()}'
    for spec in specs:
        try:
            parameter = node.declare_parameter(spec.name, _TYPES[spec.kind], descriptor(spec))
        except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
            hint = (' (ROS 2 rejects an integer for a double: write 1.0, not 1)'
                    if isinstance(exc, InvalidParameterTypeException)
                    and spec.kind in ('double', 'double_array') else '')
            raise ParameterError(f'parameter {spec.name} of node {node.get_name()}: {exc}'
                                 f'{hint}; expected {spec.kind}: {spec.description}') from exc
        if parameter.type_ == Parameter.Type.NOT_SET:
            unset.append(spec)
            continue
        value: Any = parameter.value
        if isinstance(value, (list, array.array)):
            value = tuple(value)
        values[spec.name] = spec.check(value, source=where)
    defaults = [spec for spec in unset if spec.default is not None]
    for spec in defaults:
        values[spec.name] = spec.default
    if defaults:
        node.set_parameters([Parameter(spec.name, value=spec.default) for spec in defaults])
    missing = [spec.name for spec in unset if spec.default is None and spec.needed(values)]
    if missing:
        raise MissingParametersError({f'node {node.get_name()}': missing})
    return DeclaredParameters(values, tuple(spec.name for spec in defaults))


WARN_PERIOD_S = 5.0
"""Throttle period of the nodes' repeated warnings [s]."""


def convert_or_warn(node: Node, what: str, convert: Callable[[Any], Any], msg: Any,
                    errors: tuple[type[Exception], ...]) -> Any:
    """Return ``convert(msg)``, or None after a throttled "ignoring <what>" warning."""
    try:
        return convert(msg)
    except errors as exc:
        node.get_logger().warning(f'ignoring {what}: {exc}', throttle_duration_sec=WARN_PERIOD_S)
        return None


def qos_profile(spec: QosSpec) -> QoSProfile:
    """Build the rclpy QoSProfile of a contract QoS."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=spec.depth,
        reliability=ReliabilityPolicy.RELIABLE if spec.reliable
        else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if spec.transient_local
        else DurabilityPolicy.VOLATILE)


EXECUTOR_VARIABLE = 'LARC_RCLPY_EXECUTOR'
"""Environment variable choosing the nodes' executor: ``events`` (default) or ``single``."""


def make_executor(node: Node) -> Executor:
    """
    Return the executor a node spins in: rclpy's EventsExecutor unless told otherwise.

    The EventsExecutor (``rclpy.experimental``, C++) halves the nodes' CPU per message
    against the SingleThreadedExecutor, which rebuilds its wait set in Python at every
    callback: a lockstep step went from 7.3 to 4.3 ms (doc/graph.md in larc_bringup).
    ``LARC_RCLPY_EXECUTOR=single`` chooses the SingleThreadedExecutor; an rclpy without the
    EventsExecutor gets it too, and the node says so.

    Raises
    ------
    larc_common.errors.UserError
        For another value of ``LARC_RCLPY_EXECUTOR``.

    """
    choice = os.environ.get(EXECUTOR_VARIABLE, 'events')
    if choice == 'single':
        return SingleThreadedExecutor(context=node.context)
    if choice != 'events':
        raise UserError(f'{EXECUTOR_VARIABLE}={choice!r} is unknown; set it to events (the '
                        'default) or single')
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        node.get_logger().info('this rclpy has no rclpy.experimental.EventsExecutor: '
                               'spinning in the SingleThreadedExecutor')
        return SingleThreadedExecutor(context=node.context)
    return EventsExecutor(context=node.context)


ACK_WAIT_S = 3.5
"""On a stop signal (or a node ending itself that asks to), the longest a node waits [s] for
its readers to acknowledge what it published. A reliable sample that DDS still has to
repair (a shared-memory port that was full on a loaded machine) is lost once its writer is
destroyed: without the wait, a lagging recorder's bag could miss the trial's last messages.
Readers acknowledge on the writer's heartbeat, every 3 s in Fast DDS by default, so the
wait covers one period; it stays inside the graph's 5 s between SIGINT and SIGTERM."""


class StopRequest:
    """
    SIGINT and SIGTERM as a request to stop, taken between callbacks.

    rclpy 7.1 (Jazzy) would install handlers that shut the context down at once, which
    destroys what DDS has not delivered yet and fails a message being taken. These only
    note the signal; :func:`run_node` then finishes the callback, waits for its readers'
    acknowledgements and shuts down itself. The previous handlers come back on exit.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self._previous: dict[int, Any] = {}

    def __enter__(self) -> StopRequest:
        for signum in (signal.SIGINT, signal.SIGTERM):
            self._previous[signum] = signal.signal(signum, self._note)
        return self

    def __exit__(self, *exc: object) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)

    def _note(self, signum: int, frame: Any) -> None:
        if self.signum is None:
            self.signum = signum


def await_acknowledgements(node: Node, limit_s: float) -> list[str]:
    """
    Wait at most ``limit_s`` [s] in all for every reader to acknowledge the node's samples.

    Return the topics whose samples were not all acknowledged in time (best-effort
    publishers have nothing to wait for). rclpy's ``Publisher.wait_for_all_acked``.
    """
    deadline = time.monotonic() + limit_s
    late = []
    for publisher in list(node.publishers):
        left = max(0.0, deadline - time.monotonic())
        if not publisher.wait_for_all_acked(Duration(nanoseconds=round(left * 1e9))):
            late.append(publisher.topic_name)
    return late


def run_node(name: str, make_node: Callable[[], Node], *, args: list[str] | None = None,
             until: Callable[[Any], bool] | None = None,
             await_readers: Callable[[Any], bool] | None = None) -> None:
    """
    Run a node the Jazzy way until a stop signal (or until ``until(node)`` holds).

    It spins in the executor of :func:`make_executor`. SIGINT and SIGTERM (a
    :class:`StopRequest`) end it with status 0 once the callback running has returned and
    its readers have acknowledged what it published (:data:`ACK_WAIT_S`; a warning names
    the topics they did not); ``until`` ends it so too if ``await_readers(node)`` holds,
    else at once. A message that fails to take while the
    context is up ("Unable to convert call argument '0'", ros2/rclpy#848) ends the node: in
    the SingleThreadedExecutor it is raised between the callback group's
    ``beginning_execution`` and ``ending_execution``, which leaves the group held, and a
    node that spun on would never run a callback again; once something else shut the
    context down, it is that shutdown. A :class:`~larc_common.errors.UserError` (a bad
    parameter, a broken input file) ends the process with a one-line message and exit
    status 1 instead of a traceback.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    failure: Exception | None = None
    with StopRequest() as stop:
        try:
            node = make_node()
            # One executor for the whole run: rclpy.spin_once would add and remove the node
            # on the global executor at every call.
            executor = make_executor(node)
            executor.add_node(node)
            ended = False
            try:
                while rclpy.ok() and stop.signum is None:
                    if until is not None and until(node):
                        ended = True
                        break
                    executor.spin_once(timeout_sec=0.1)
            finally:
                executor.shutdown(timeout_sec=0.0)
            # On a signal, and when a node ends itself and asks for it (the trajectory
            # publisher at the route's end, in lockstep: a lagging recorder would otherwise
            # lose the route's last references, and the plant waits meanwhile). Otherwise a
            # node that ends itself exits at once: it tells the graph the trial is over, and
            # on the wall clock the plant flies on until it has.
            asked = ended and await_readers is not None and await_readers(node)
            if (stop.signum is not None or asked) and rclpy.ok(context=node.context):
                late = await_acknowledgements(node, ACK_WAIT_S)
                if late:
                    node.get_logger().warning(
                        f'readers did not acknowledge within {ACK_WAIT_S:g} s what was '
                        'published on ' + ', '.join(late) + ': a reader that stopped or '
                        'fell behind (the recorder) may lack their last messages')
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        except RuntimeError:  # RCLError, and rclpy's take failing on a shut-down context
            if rclpy.ok(context=None if node is None else node.context):
                raise
        except UserError as exc:
            failure = exc
        finally:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
    if failure is not None:
        print(f'{name}: {failure}', file=sys.stderr)
        sys.exit(1)
