"""
A recorded trial, read from a rosbag2 and aligned on the trial timebase.

Any Jazzy bag with ``auv/odometry`` and ``auv/reference`` (the vehicle's, the graph's, the
embedded runner's); the feedforward when recorded. The pairing rules and why are in
``doc/learner.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any

from larc_common import cdr, topics
from larc_common import conversions as cv
from larc_common.errors import UserError
from larc_common.lanes import LANES
from larc_common.state import VehicleState
from larc_guidance.ffc_los import attitude_errors, serret_frenet_error
from larc_guidance.messages import sample_from_reference_fields
from larc_guidance.trajectory import (
    extrapolate,
    ReferenceSample,
    stack_samples,
    take_samples,
)
import numpy as np
from rosbags.rosbag2 import Reader, ReaderError


class BagError(UserError, ValueError):
    """A bag cannot serve as a trial record; the message says what was found."""


@dataclass(frozen=True)
class Trial:
    """
    A trial on its trial timebase; arrays have one row per odometry message.

    Attributes
    ----------
    t
        Trial time [s], strictly increasing.
    position, reference_position
        Vehicle and desired NED positions [m], shape (N, 3).
    path_error
        Raw Serret-Frenet error (along, cross, normal) [m], shape (N, 3).
    attitude_error
        ``(theta_e, psi_e)`` [rad], shape (N, 2): flight-path and course angles against the
        path angles (:func:`~larc_guidance.ffc_los.attitude_errors`).
    feedforward
        ``eta_ILC`` applied by guidance [m], shape (N, 3); zeros if not recorded.
    has_feedforward
        Whether the bag recorded the feedforward topic.
    source
        The bag path.

    """

    t: np.ndarray
    position: np.ndarray
    reference_position: np.ndarray
    path_error: np.ndarray
    attitude_error: np.ndarray
    feedforward: np.ndarray
    has_feedforward: bool
    source: str

    @property
    def inertial_error(self) -> np.ndarray:
        """Return ``p - p_d`` in NED [m], shape (N, 3)."""
        error: np.ndarray = self.position - self.reference_position
        return error


@dataclass(frozen=True)
class TrialTopics:
    """
    Where a bag holds the trial's topics.

    ``namespace`` qualifies the contract's names (``NS`` gives ``/NS/auv/odometry``,
    ``/NS/auv/reference``, ``/NS/auv/guidance/feedforward``); ``odometry`` and ``reference``
    name a topic outright (a driver's own odometry topic), before the namespace. With
    neither, each topic is the one whose name ends in the contract's (``/auv/odometry``
    under any namespace), as long as the bag holds one.
    """

    namespace: str = ''
    odometry: str | None = None
    reference: str | None = None

    def name(self, spec: topics.TopicSpec) -> str | None:
        """Return the exact topic name for ``spec``, or None to match by suffix."""
        explicit = {topics.ODOMETRY.name: self.odometry,
                    topics.REFERENCE.name: self.reference}.get(spec.name)
        if explicit:
            return '/' + explicit.lstrip('/')
        if self.namespace.strip('/'):
            return topics.absolute_name(spec, self.namespace)
        return None


CONTRACT_TOPICS = TrialTopics()
"""The contract's topic names under any namespace: what our recorders write."""


def _holdings(reader: Reader) -> str:
    found = ', '.join(sorted({f'{c.topic} ({c.msgtype})' for c in reader.connections}))
    return found or 'no topics'


def _find_topic(reader: Reader, spec: topics.TopicSpec, path: Path, *, name: str | None,
                required: bool) -> Any:
    if name is not None:
        matches = [c for c in reader.connections if c.topic == name]
        wanted = name
    else:
        wanted = '/' + spec.name.lstrip('/')
        matches = [c for c in reader.connections if c.topic.endswith(wanted)]
    if not matches:
        if not required:
            return None
        hint = ('' if name is None else
                '; pass --namespace, --odometry-topic or --reference-topic to name the ones '
                'recorded')
        raise BagError(f'{path} has no {wanted} topic; it holds: {_holdings(reader)}{hint}')
    if {c.topic for c in matches} != {matches[0].topic}:
        names = ', '.join(sorted({c.topic for c in matches}))
        raise BagError(f'{path} has several {wanted} topics ({names}); record one '
                       'vehicle per bag, or pick one with --namespace')
    if matches[0].msgtype != spec.msgtype:
        raise BagError(f'{path}: {matches[0].topic} is {matches[0].msgtype}, expected '
                       f'{spec.msgtype}; it holds: {_holdings(reader)}')
    return matches


def _ros_time(stamp_ns: int) -> str:
    seconds, nanoseconds = divmod(stamp_ns, 1_000_000_000)
    return f'{seconds}.{nanoseconds:09d} s'


def read_trial(path: str | Path, *, max_reference_age: float = 0.2,
               max_gap: float = 0.5, duration: float | None = None,
               names: TrialTopics = CONTRACT_TOPICS) -> Trial:
    """
    Read a trial from a bag directory.

    Each odometry message is paired with the newest reference, advanced to its stamp as
    guidance does; odometry before the first reference or past the route's end is left out,
    and odometry repeated at one stamp counts once (the rules: ``doc/learner.md``).

    Parameters
    ----------
    path
        The rosbag2 directory (with its ``metadata.yaml``) that ``ros2 bag record`` or the
        embedded runner wrote.
    max_reference_age
        Largest time between an odometry stamp and the newest reference [s] for a pair;
        odometry beyond it is left out.
    max_gap
        Largest gap between paired odometry messages [s] before the bag is refused.
    duration
        Length of the route [s]: odometry after the last reference is paired up to this
        trial time. None ends the trial at the last reference.
    names
        Where the bag holds the topics (a namespace, a driver's odometry topic).

    Raises
    ------
    BagError
        If ``path`` is not a bag, is corrupt or truncated, lacks the topics, has odometry in
        an unknown frame or with NaN or inf inside the trial, or has gaps (in the odometry,
        or in the references for the odometry inside the trial).

    """
    path = Path(path)
    if not (path / 'metadata.yaml').is_file():
        raise BagError(f'{path} is not a rosbag2 directory (no metadata.yaml); give the '
                       'directory that ros2 bag record or the runner wrote')
    # Stamps stay integer nanoseconds until they are taken relative to the first reference:
    # float seconds at a wall-clock epoch (1.7e9 s) resolve only 238 ns.
    odometry: list[tuple[int, VehicleState | None]] = []
    references: list[tuple[int, ReferenceSample]] = []
    feedforward: list[tuple[int, tuple[float, ...]]] = []
    odom_topic = names.name(topics.ODOMETRY) or topics.ODOMETRY.name
    try:
        with Reader(path) as reader:
            odom_c = _find_topic(reader, topics.ODOMETRY, path, required=True,
                                 name=names.name(topics.ODOMETRY))
            ref_c = _find_topic(reader, topics.REFERENCE, path, required=True,
                                name=names.name(topics.REFERENCE))
            ff_c = _find_topic(reader, topics.FEEDFORWARD, path, required=False,
                               name=names.name(topics.FEEDFORWARD))
            odom_topic = odom_c[0].topic
            wanted = odom_c + ref_c + (ff_c or [])
            kinds = {c.id: c.msgtype for c in wanted}
            odom_type, ref_type = topics.ODOMETRY.msgtype, topics.REFERENCE.msgtype
            # The fast CDR decoders: message objects would cost most of the time. They read
            # both frame pairs; the conversion is state_from_pose_twist's.
            for connection, _, data in reader.messages(connections=wanted):
                msgtype = kinds[connection.id]
                if msgtype == odom_type:
                    stamp, frame, child, v = cdr.decode_odometry(data)
                    fields = (v[0:3], v[3:7], v[43:46], v[46:49])
                    if not all(math.isfinite(x) for part in fields for x in part):
                        odometry.append((stamp, None))
                        continue
                    try:
                        odometry.append((stamp, cv.state_from_pose_twist(
                            stamp * 1e-9, frame, child, (v[0], v[1], v[2]),
                            (v[3], v[4], v[5], v[6]), (v[43], v[44], v[45]),
                            (v[46], v[47], v[48]))))
                    except cv.FrameError as exc:
                        raise BagError(f'{path}: {odom_topic} at {_ros_time(stamp)}: {exc}') \
                            from exc
                elif msgtype == ref_type:
                    stamp, frame, transform, vel, acc, t = cdr.decode_reference(data)
                    if frame != topics.FRAME_ODOM_NED:
                        raise BagError(f'{path}: {ref_c[0].topic} at {_ros_time(stamp)} is in '
                                       f'frame {frame!r}, expected {topics.FRAME_ODOM_NED!r}; '
                                       "record the stack's own trajectory publisher")
                    references.append((stamp,
                                       sample_from_reference_fields(t, transform, vel, acc)))
                else:
                    stamp, _, vector = cdr.decode_stamped_vectors(data, 3)
                    feedforward.append((stamp, vector))
    except BagError:
        raise
    except (ReaderError, cdr.CdrLayoutError, cv.FrameError, ValueError, KeyError, IndexError,
            AssertionError, EOFError, OSError) as exc:
        raise BagError(f'{path} is corrupt or truncated ({type(exc).__name__}: {exc})') \
            from exc
    return trial_from_messages(odometry, references, feedforward, source=str(path),
                               odometry_topic=odom_topic, max_reference_age=max_reference_age,
                               max_gap=max_gap, duration=duration)


def trial_from_messages(odometry: Sequence[tuple[int, VehicleState | None]],
                        reference_samples: Sequence[tuple[int, ReferenceSample]],
                        feedforward: Sequence[tuple[int, tuple[float, ...]]], *, source: str,
                        odometry_topic: str = topics.ODOMETRY.name,
                        max_reference_age: float = 0.2, max_gap: float = 0.5,
                        duration: float | None = None) -> Trial:
    """
    Pair a trial's decoded messages by :func:`read_trial`'s rules and return the trial.

    :func:`read_trial` calls it on what it decodes from a bag. It hands the messages to
    :func:`trial_from_arrays`, which the embedded runner calls on the same messages kept in
    memory (``run_trial(..., collect=True)``), so both trials are one computation and equal
    bit for bit.

    Parameters
    ----------
    odometry
        ``(header stamp [ns], state)`` of every ``auv/odometry`` message in recording order;
        None for a message holding NaN or inf.
    reference_samples
        ``(header stamp [ns], sample)`` of every ``auv/reference`` message; the sample's
        ``t`` is its trial time [s].
    feedforward
        ``(header stamp [ns], eta_ILC [m])`` of every ``auv/guidance/feedforward`` message.
    source
        What the messages came from (a bag path), for the trial and its errors.
    odometry_topic
        The odometry's topic, for the errors.
    max_reference_age, max_gap, duration
        As for :func:`read_trial` [s].

    Raises
    ------
    BagError
        As :func:`read_trial`, for the messages rather than the bag.

    """
    if len(odometry) < 2 or not reference_samples:
        raise BagError(f'{source} holds {len(odometry)} odometry and {len(reference_samples)} '
                       'reference messages; a trial needs both throughout')
    nan_state = (math.nan,) * 10
    states = np.array([nan_state if state is None else (*state.eta, *state.nu)
                       for _, state in odometry], dtype=float).reshape(-1, 10)
    return trial_from_arrays(
        np.array([stamp for stamp, _ in odometry], dtype=np.int64), states,
        np.array([stamp for stamp, _ in reference_samples], dtype=np.int64),
        stack_samples([sample for _, sample in reference_samples]), feedforward,
        source=source, odometry_topic=odometry_topic, max_reference_age=max_reference_age,
        max_gap=max_gap, duration=duration)


def trial_from_arrays(odometry_stamps: np.ndarray, states: np.ndarray,
                      reference_stamps: np.ndarray, references: ReferenceSample,
                      feedforward: Sequence[tuple[int, tuple[float, ...]]], *, source: str,
                      odometry_topic: str = topics.ODOMETRY.name,
                      max_reference_age: float = 0.2, max_gap: float = 0.5,
                      duration: float | None = None) -> Trial:
    """
    Pair a trial's messages given as arrays and return the trial (:func:`read_trial`'s rules).

    Every odometry message is paired with the newest reference stamped at most 1 ns after
    it, advanced to the odometry's stamp (:func:`~larc_guidance.trajectory.reference_for`),
    all rows at once on lanes (:mod:`larc_common.lanes`): each row's numbers are those the
    float functions give it.

    Parameters
    ----------
    odometry_stamps, states
        Header stamps [ns] of the ``auv/odometry`` messages in recording order, shape (N,),
        and their ``eta + nu`` (NED/FSD, SI), shape (N, 10); a row of NaN for a message
        holding NaN or inf.
    reference_stamps, references
        Header stamps [ns] of the ``auv/reference`` messages, shape (M,), and their samples
        as lanes whose every field is an array (:func:`~larc_guidance.trajectory.stack_samples`,
        :func:`~larc_guidance.trajectory.full_samples`).
    feedforward, source, odometry_topic, max_reference_age, max_gap, duration
        As for :func:`trial_from_messages`.

    Raises
    ------
    BagError
        As :func:`read_trial`, for the messages rather than the bag.

    """
    if len(odometry_stamps) < 2 or not len(reference_stamps):
        raise BagError(f'{source} holds {len(odometry_stamps)} odometry and '
                       f'{len(reference_stamps)} reference messages; a trial needs both '
                       'throughout')
    # Out of order or twice: one message per stamp, the last recorded, in stamp order.
    # Strictly increasing stamps (a bag without faults, a trial kept in memory) are that
    # order already.
    if not np.all(odometry_stamps[1:] > odometry_stamps[:-1]):
        order = np.argsort(odometry_stamps, kind='stable')
        ordered = odometry_stamps[order]
        last = np.append(ordered[1:] != ordered[:-1], True)
        odometry_stamps, states = ordered[last], states[order][last]
    if not np.all(reference_stamps[1:] >= reference_stamps[:-1]):
        order = np.argsort(reference_stamps, kind='stable')
        reference_stamps = reference_stamps[order]
        references = take_samples(references, order)
    origin = int(reference_stamps[0])
    # bisect_right(ref_stamps, stamp + 1) - 1: the newest reference at most 1 ns later.
    index = np.searchsorted(reference_stamps, odometry_stamps + 1, side='right') - 1
    after_first = index >= 0
    index = np.maximum(index, 0)
    ref_stamp = reference_stamps[index]
    # The age from the integer stamps, exact at any epoch.
    age = (odometry_stamps - ref_stamp) * 1e-9
    # reference_for() gives None where abs(age) > max_age (so a NaN limit refuses nothing).
    fresh = np.logical_not(np.abs(age) > max_reference_age)
    reference: Any = extrapolate(take_samples(references, index), age, LANES)
    # Past the last reference: the tail of a route whose last reference fell a fraction of
    # a step short of its end, or the recording after the route.
    tail = (index == len(reference_stamps) - 1) & (odometry_stamps > ref_stamp + 1)
    if duration is None:
        beyond = tail
    else:
        beyond = tail & (np.logical_not(fresh) | (reference.t > duration))
    kept = after_first & np.logical_not(beyond)
    broken = kept & np.logical_not(np.all(np.isfinite(states), axis=1))
    if np.any(broken):
        stamp = int(odometry_stamps[int(np.argmax(broken))])
        raise BagError(f'{source}: {odometry_topic} holds NaN or inf in the message stamped '
                       f'{_ros_time(stamp)} ({(stamp - origin) * 1e-9:.2f} s after the first '
                       f'{topics.REFERENCE.name}), inside the trial; the trial cannot be '
                       'learned from: fix the odometry the driver publishes and fly the '
                       'trial again')
    paired = kept & fresh
    if np.count_nonzero(paired) < 2:
        raise BagError(f'{source}: no odometry message has a reference within '
                       f'{max_reference_age} s; were both recorded in the same run?')
    rows = np.flatnonzero(paired)
    reference = take_samples(reference, rows)
    state = states[rows]
    eta: Any = tuple(state[:, k] for k in range(5))
    nu: Any = tuple(state[:, k] for k in range(5, 10))
    error = serret_frenet_error(eta[:3], reference, LANES)
    theta_e, psi_e = attitude_errors(eta, nu, reference, xp=LANES)
    since_origin = (odometry_stamps[rows] - origin) * 1e-9
    gaps = np.diff(since_origin)
    if np.max(gaps) > max_gap:
        at = int(np.argmax(gaps))
        begin, end = since_origin[at], since_origin[at + 1]
        unpaired = (odometry_stamps[kept & np.logical_not(fresh)] - origin) * 1e-9
        missing = int(np.count_nonzero((begin < unpaired) & (unpaired < end)))
        cause = (f'{missing} odometry messages there have no {topics.REFERENCE.name} within '
                 f'{max_reference_age} s' if missing else 'no odometry was recorded there')
        raise BagError(f'{source} has a {gaps[at]:.2f} s gap in the paired odometry at trial '
                       f'time {reference.t[at]:.2f} s (limit {max_gap} s; {cause}), up to '
                       f'{reference.t[at + 1]:.2f} s; the trial cannot be learned from')
    t = np.asarray(reference.t, dtype=float)
    if np.any(np.diff(t) <= 0.0):
        raise BagError(f'{source}: the trial time of the reference does not increase; the bag '
                       'mixes several trials')
    ff = np.zeros((rows.size, 3))
    if feedforward:
        once = dict(sorted(feedforward, key=lambda item: item[0]))
        ff_t = np.array([(stamp - origin) * 1e-9 for stamp in once])
        ff_v = np.array(list(once.values()))
        for k in range(3):
            ff[:, k] = np.interp(since_origin, ff_t, ff_v[:, k])
    return Trial(t=t, position=state[:, 0:3].copy(),
                 reference_position=np.column_stack(reference.position),
                 path_error=np.column_stack(error),
                 attitude_error=np.column_stack((theta_e, psi_e)), feedforward=ff,
                 has_feedforward=bool(feedforward), source=source)
