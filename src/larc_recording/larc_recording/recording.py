"""
The recorder of the ROS graph without ROS: which topics it records, its bag and its report.

``larc_recorder`` (:mod:`larc_recording.recorder_node`) stands in for ``ros2 bag record``, which
the ROS 2 Jazzy wheels do not provide. It records the topics of
:data:`larc_common.topics.TRIAL_TOPICS` into the same rosbag2 as the embedded runner (through
:class:`larc_recording.bag.BagRecorder`: MCAP or sqlite3, bag format 9, complete or absent), so
nothing downstream of a bag can tell which executor produced it.

A topic whose message package cannot be imported here is not recorded, and the recorder
says so once at start with the reason (:func:`plan_recording`): the TF topics need
``tf2_msgs``, which the wheels lack. They are never faked with a look-alike type.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from larc_common.files import OutputExistsError
from larc_common.params import ParameterError, ParamSpec, ParamValue
from larc_common.topics import absolute_name, TopicSpec, TRIAL_TOPICS
from larc_recording.bag import BagRecorder, COMPRESSIONS, STORAGES

NODE_NAME = 'larc_recorder'

SCHEMA: tuple[ParamSpec, ...] = (
    ParamSpec('output', '', 'bag directory to create (required; it must not exist yet)'),
    ParamSpec('storage', 'mcap', 'bag storage plugin: mcap (the Jazzy default) or sqlite3'),
    ParamSpec('compression', 'none', 'MCAP chunk compression: none or zstd (mcap storage only)'),
    ParamSpec('namespace', '',
              'namespace of the relative topic names: auv/odometry is recorded as '
              '/<namespace>/auv/odometry (as the stack was launched)'),
    ParamSpec('subscribe_last', ('auv/odometry',),
              'topics subscribed a moment after the others: those whose subscriptions a '
              "start gate counts (the simulator's odometry; a vehicle trial's reference), so "
              'a gate that sees the recorder sees it connected to everything'),
    ParamSpec('connect_first', ('',),
              'topics that must each have a matched publisher before the subscribe_last ones '
              "are subscribed (the trial's publishers); empty: none"),
    ParamSpec('custom_data', ('',),
              'key=value strings for custom_data of metadata.yaml, as ros2 bag record '
              '--custom-data takes them; empty: none'),
)
"""Every parameter of the recorder node."""

_WHEELS_LACK = frozenset({'tf2_msgs'})
"""Message packages the ROS 2 Jazzy wheels from the Python package registry do not ship."""


@dataclass(frozen=True)
class RecorderConfig:
    """
    Validated recorder settings.

    Attributes
    ----------
    output
        The bag directory to create.
    storage
        One of :data:`larc_recording.bag.STORAGES` (``'mcap'`` or ``'sqlite3'``).
    namespace
        Prefix of the relative topic names, as :class:`~larc_recording.bag.BagRecorder` takes.
    compression
        One of :data:`larc_recording.bag.COMPRESSIONS` (``'none'`` or ``'zstd'``).
    subscribe_last
        Contract names of the topics to subscribe to last.
    connect_first
        Contract names of the topics whose publishers must be matched before that.
    custom_data
        ``custom_data`` of the bag's ``metadata.yaml``.

    """

    output: Path
    storage: str
    namespace: str
    subscribe_last: tuple[str, ...] = ()
    connect_first: tuple[str, ...] = ()
    compression: str = 'none'
    custom_data: Mapping[str, str] = field(default_factory=dict)

    @classmethod
    def from_values(cls, values: Mapping[str, ParamValue]) -> RecorderConfig:
        """
        Build from resolved parameter values (see :data:`SCHEMA`).

        Raises
        ------
        ParameterError
            For an empty ``output``, an unknown ``storage`` or ``compression``, or zstd with
            sqlite3, with what to pass.

        """
        output, storage, namespace = values['output'], values['storage'], values['namespace']
        if not isinstance(output, str) or not output.strip():
            raise ParameterError('parameter output is required: the bag directory to create, '
                                 'e.g. --ros-args -p output:=bags/trial_000')
        if storage not in STORAGES:
            raise ParameterError(f'parameter storage {storage!r} is not one of '
                                 + ', '.join(sorted(STORAGES)))
        compression = values['compression']
        if compression not in COMPRESSIONS:
            raise ParameterError(f'parameter compression {compression!r} is not one of '
                                 + ', '.join(COMPRESSIONS))
        if compression != 'none' and storage != 'mcap':
            raise ParameterError(f'parameter compression {compression!r} needs storage mcap '
                                 f'(sqlite3 cannot compress); set compression:=none')
        namespace = str(namespace)
        if not _valid_namespace(namespace):
            raise ParameterError(f'parameter namespace {namespace!r} is not a ROS 2 namespace: '
                                 'names of letters, digits and single underscores, not '
                                 "starting with a digit, joined by '/', e.g. -p "
                                 'namespace:=trial_1')
        last, first = values['subscribe_last'], values['connect_first']
        assert isinstance(last, tuple) and isinstance(first, tuple)
        known = {spec.name for spec in TRIAL_TOPICS}
        for parameter, names in (('subscribe_last', last), ('connect_first', first)):
            unknown = sorted(str(name) for name in names if name and name not in known)
            if unknown:
                listed = ', '.join(unknown)
                raise ParameterError(f'parameter {parameter} names {listed}, not '
                                     'a trial topic; use the contract names of '
                                     'larc_common.topics, e.g. auv/odometry')
        both = sorted(str(name) for name in set(last) & set(first) if name)
        if both:
            listed = ', '.join(both)
            raise ParameterError(f'{listed} is in both subscribe_last and '
                                 'connect_first: a topic subscribed last cannot be waited '
                                 'for first; keep it in one of them')
        custom = values['custom_data']
        assert isinstance(custom, tuple)
        custom_data = {}
        for entry in (str(item) for item in custom if item):
            key, equals, value = entry.partition('=')
            if not equals or not key:
                raise ParameterError(f'parameter custom_data entry {entry!r} is not key=value, '
                                     "e.g. -p custom_data:=['command_delay_steps=2']")
            custom_data[key] = value
        return cls(output=Path(output), storage=str(storage), namespace=namespace,
                   subscribe_last=tuple(str(name) for name in last if name),
                   connect_first=tuple(str(name) for name in first if name),
                   compression=str(compression), custom_data=custom_data)


def _valid_namespace(namespace: str) -> bool:
    """Whether ``namespace`` (slashes at its ends allowed) is a valid ROS 2 namespace."""
    tokens = namespace.strip('/')
    if not tokens:
        return True
    return all(token and (token[0].isascii() and (token[0].isalpha() or token[0] == '_'))
               and all(c.isascii() and (c.isalnum() or c == '_') for c in token)
               and '__' not in token for token in tokens.split('/'))


def message_class_path(msgtype: str) -> tuple[str, str]:
    """
    Return the Python module and class name of a ROS message type name.

    ``'nav_msgs/msg/Odometry'`` gives ``('nav_msgs.msg', 'Odometry')``.

    Raises
    ------
    ValueError
        If ``msgtype`` is not of the form ``<package>/msg/<Name>``.

    """
    parts = msgtype.split('/')
    if len(parts) != 3 or parts[1] != 'msg' or not all(parts):
        raise ValueError(f'{msgtype!r} is not a message type name of the form '
                         '<package>/msg/<Name>')
    return f'{parts[0]}.msg', parts[2]


@dataclass(frozen=True)
class SkippedTopic:
    """A topic of the contract that is not recorded, and why."""

    spec: TopicSpec
    reason: str


@dataclass(frozen=True)
class RecordingPlan:
    """
    The topics a recorder records and the ones it skips.

    Attributes
    ----------
    recorded
        In the contract's order.
    skipped
        With the reason, for the start-up log.

    """

    recorded: tuple[TopicSpec, ...]
    skipped: tuple[SkippedTopic, ...]

    def skipped_report(self, namespace: str = '') -> str | None:
        """Return the one warning line that lists the skipped topics, or None if none is."""
        if not self.skipped:
            return None
        by_reason: dict[str, list[str]] = {}
        for skipped in self.skipped:
            by_reason.setdefault(skipped.reason, []).append(
                absolute_name(skipped.spec, namespace))
        return 'not recording ' + '; '.join(', '.join(names) + f': {reason}'
                                            for reason, names in by_reason.items())


def plan_recording(specs: Iterable[TopicSpec],
                   importable: Callable[[str], bool]) -> RecordingPlan:
    """
    Split ``specs`` into the topics to record and the ones to skip.

    Parameters
    ----------
    specs
        The topics of the contract, e.g. :data:`larc_common.topics.TRIAL_TOPICS`.
    importable
        Whether the message class of a type name (``'nav_msgs/msg/Odometry'``) can be
        imported here; a subscription needs it even for serialized messages.

    """
    recorded: list[TopicSpec] = []
    skipped: list[SkippedTopic] = []
    for spec in specs:
        if importable(spec.msgtype):
            recorded.append(spec)
            continue
        package = spec.msgtype.split('/')[0]
        debian = package.replace('_', '-')
        hint = (f'; the ROS 2 Jazzy wheels do not ship {package}, install '
                f'ros-jazzy-{debian} to record it' if package in _WHEELS_LACK else '')
        skipped.append(SkippedTopic(spec, f'{spec.msgtype} cannot be imported{hint}'))
    return RecordingPlan(tuple(recorded), tuple(skipped))


class ConnectionWatch:
    """
    Tell once when every recorded topic has a matched publisher.

    Parameters
    ----------
    names
        The topic names to watch.

    """

    def __init__(self, names: Sequence[str]) -> None:
        self._names = tuple(names)
        self.connected = False

    def update(self, publisher_counts: Mapping[str, int]) -> str | None:
        """Return the log line the first time every topic has a publisher, else None."""
        if self.connected or not self._names:
            return None
        if all(publisher_counts.get(name, 0) > 0 for name in self._names):
            self.connected = True
            return f'all {len(self._names)} topics connected'
        return None


class Recording:
    """
    A :class:`~larc_recording.bag.BagRecorder` of serialized messages that counts per topic.

    Parameters
    ----------
    path
        The bag directory to create; it must not exist.
    topics
        The topics to record.
    storage, namespace, compression, custom_data
        As :class:`~larc_recording.bag.BagRecorder` takes them.

    Raises
    ------
    larc_common.files.OutputExistsError
        If ``path`` exists (nothing is written then).

    """

    def __init__(self, path: str | Path, topics: Sequence[TopicSpec], *, storage: str = 'mcap',
                 namespace: str = '', compression: str = 'none',
                 custom_data: Mapping[str, str] | None = None) -> None:
        try:
            self._bag = BagRecorder(path, topics, storage=storage, namespace=namespace,
                                    compression=compression, custom_data=custom_data)
        except OutputExistsError as exc:
            # The recorder has no --force: it never overwrites a bag.
            raise OutputExistsError(f'{path} exists; choose another output directory (the '
                                    'recorder never overwrites a bag)') from exc
        self.path = self._bag.path
        self.names = {spec.name: absolute_name(spec, namespace) for spec in topics}
        self.counts = dict.fromkeys(self.names, 0)
        self.lost: dict[str, int] = {}
        """Messages DDS reported lost before they reached the recorder, by absolute name."""
        self.drain_cut_after: float | None = None
        """Set when the drain after the stop ended at its limit [s], messages still coming."""

    def write(self, spec: TopicSpec, data: bytes, timestamp_ns: int) -> None:
        """Record the CDR ``data`` of one message on ``spec`` received at ``timestamp_ns``."""
        self._bag.write_raw(spec, data, timestamp_ns)
        self.counts[spec.name] += 1

    @property
    def total(self) -> int:
        """Messages written so far."""
        return sum(self.counts.values())

    def close(self) -> str:
        """Finish the bag, move it into place and return the summary line."""
        self._bag.close()
        return self.summary()

    def abort(self) -> None:
        """Discard the bag: nothing is left at ``path`` or beside it."""
        self._bag.abort()

    def summary(self) -> str:
        """Return one line: messages per topic, the total, the bag path and what DDS lost."""
        written = ', '.join(f'{self.names[name]} {count}'
                            for name, count in self.counts.items() if count)
        silent = [self.names[name] for name, count in self.counts.items() if not count]
        line = f'{self.total} messages in {self.path}'
        if written:
            line += f': {written}'
        if silent:
            line += '; none on ' + ', '.join(silent)
        if self.lost:
            line += LOST_CLAUSE + ', '.join(f'{count} on {name}'
                                            for name, count in self.lost.items())
        if self.drain_cut_after is not None:
            line += (f'{DRAIN_CUT_CLAUSE}{self.drain_cut_after:g} s with messages still '
                     'arriving: the bag may end before the trial did')
        return line


LOST_CLAUSE = '; DDS lost '
"""Opens the clause of :meth:`Recording.summary` that names messages DDS lost."""
DRAIN_CUT_CLAUSE = '; the drain stopped after '
"""Opens its clause saying the drain after the stop reached its limit."""


def summary_says_incomplete(summary: str) -> bool:
    """Return whether a :meth:`Recording.summary` line says the bag lacks messages."""
    return LOST_CLAUSE in summary or DRAIN_CUT_CLAUSE in summary


class Drain:
    """
    When the recorder stops taking, after a stop signal, the messages DDS received before it.

    It takes them until none was written for ``idle_s`` or, at the latest, ``limit_s`` after
    the stop [s, steady clock]; :attr:`cut` says the limit ended it with messages still being
    written, which the recorder reports rather than end the bag silently short.
    """

    def __init__(self, total: int, now: float, idle_s: float, limit_s: float) -> None:
        self._total, self._idle_since = total, now
        self._deadline = now + limit_s
        self.idle_s, self.limit_s = idle_s, limit_s
        self.cut = False

    def done(self, total: int, now: float) -> bool:
        """Take the messages written so far at ``now``; return whether the drain is over."""
        if total != self._total:
            self._total, self._idle_since = total, now
        elif now - self._idle_since >= self.idle_s:
            return True
        if now >= self._deadline:
            self.cut = True
            return True
        return False
