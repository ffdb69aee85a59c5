"""
A recorded trial, read from a rosbag2 and aligned on the trial timebase.

Any Jazzy bag with ``auv/odometry`` and ``auv/reference`` (the vehicle's, the graph's, the
embedded runner's); the feedforward when recorded. The pairing rules and why are in
``doc/learner.md``.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from larc_common import conversions as cv
from larc_common import topics
from larc_common.errors import UserError
from larc_common.state import VehicleState
from larc_guidance.ffc_los import attitude_errors, serret_frenet_error
from larc_guidance.messages import sample_from_reference_fields
from larc_guidance.trajectory import reference_for, ReferenceSample
from larc_recording import cdr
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


def _find_topic(reader: Reader, spec: topics.TopicSpec, path: Path, *,
                required: bool) -> Any:
    suffix = '/' + spec.name.lstrip('/')
    matches = [c for c in reader.connections if c.topic.endswith(suffix)]
    if not matches:
        if not required:
            return None
        found = ', '.join(sorted({f'{c.topic} ({c.msgtype})' for c in reader.connections}))
        raise BagError(f'{path} has no {suffix} topic; it holds: ' + (found or 'no topics'))
    if {c.topic for c in matches} != {matches[0].topic}:
        names = ', '.join(sorted({c.topic for c in matches}))
        raise BagError(f'{path} has several {suffix} topics ({names}); record one '
                       'vehicle per bag')
    if matches[0].msgtype != spec.msgtype:
        raise BagError(f'{path}: {matches[0].topic} is {matches[0].msgtype}, expected '
                       f'{spec.msgtype}')
    return matches


def read_trial(path: str | Path, *, max_reference_age: float = 0.2,
               max_gap: float = 0.5, duration: float | None = None) -> Trial:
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

    Raises
    ------
    BagError
        If ``path`` is not a bag, is corrupt or truncated, lacks the topics, or has gaps
        (in the odometry, or in the references for the odometry inside the trial).

    """
    path = Path(path)
    if not (path / 'metadata.yaml').is_file():
        raise BagError(f'{path} is not a rosbag2 directory (no metadata.yaml); give the '
                       'directory that ros2 bag record or the runner wrote')
    odometry: list[VehicleState] = []
    references: list[tuple[float, ReferenceSample]] = []
    feedforward: list[tuple[float, tuple[float, ...]]] = []
    try:
        with Reader(path) as reader:
            odom_c = _find_topic(reader, topics.ODOMETRY, path, required=True)
            ref_c = _find_topic(reader, topics.REFERENCE, path, required=True)
            ff_c = _find_topic(reader, topics.FEEDFORWARD, path, required=False)
            wanted = odom_c + ref_c + (ff_c or [])
            kinds = {c.id: c.msgtype for c in wanted}
            odom_type, ref_type = topics.ODOMETRY.msgtype, topics.REFERENCE.msgtype
            # The fast CDR decoders: message objects would cost most of the time.
            for connection, _, data in reader.messages(connections=wanted):
                msgtype = kinds[connection.id]
                if msgtype == odom_type:
                    stamp, frame, child, v = cdr.decode_odometry(data)
                    odometry.append(cv.state_from_pose_twist(
                        stamp * 1e-9, frame, child, (v[0], v[1], v[2]), (v[3], v[4], v[5], v[6]),
                        (v[43], v[44], v[45]), (v[46], v[47], v[48])))
                elif msgtype == ref_type:
                    stamp, frame, transform, vel, acc, t = cdr.decode_reference(data)
                    if frame != topics.FRAME_ODOM_NED:
                        raise cv.FrameError(f'reference in frame {frame!r}: expected '
                                            f'{topics.FRAME_ODOM_NED!r}')
                    references.append((stamp * 1e-9,
                                       sample_from_reference_fields(t, transform, vel, acc)))
                else:
                    stamp, _, vector = cdr.decode_vector3_stamped(data)
                    feedforward.append((stamp * 1e-9, vector))
    except BagError:
        raise
    except (ReaderError, cdr.CdrLayoutError, cv.FrameError, ValueError, KeyError, IndexError,
            AssertionError, EOFError, OSError) as exc:
        raise BagError(f'{path} is corrupt or truncated ({type(exc).__name__}: {exc})') \
            from exc
    if len(odometry) < 2 or not references:
        raise BagError(f'{path} holds {len(odometry)} odometry and {len(references)} '
                       'reference messages; a trial needs both throughout')
    # Sorting is stable and the dict keeps the last value of a key: one message per stamp,
    # the last recorded.
    odometry = list({state.t: state
                     for state in sorted(odometry, key=lambda state: state.t)}.values())
    references.sort(key=lambda item: item[0])
    ref_stamps = [stamp for stamp, _ in references]
    last = len(references) - 1
    rows: list[tuple[float, ...]] = []
    unpaired: list[float] = []
    for state in odometry:
        index = bisect_right(ref_stamps, state.t + 1e-9) - 1
        if index < 0:
            continue
        ref_stamp, sample = references[index]
        reference = reference_for(state.t, ref_stamp, sample, max_reference_age)
        if index == last and state.t > ref_stamp + 1e-9:
            # Past the last reference: the tail of a route whose last reference fell a
            # fraction of a step short of its end, or the recording after the route.
            if reference is None or duration is None or reference.t > duration:
                continue
        elif reference is None:
            unpaired.append(state.t)
            continue
        error = serret_frenet_error(state.eta[:3], reference)
        theta_e, psi_e = attitude_errors(state.eta, state.nu, reference)
        rows.append((reference.t, *state.eta[:3], *reference.position, *error, theta_e,
                     psi_e, state.t))
    if len(rows) < 2:
        raise BagError(f'{path}: no odometry message has a reference within '
                       f'{max_reference_age} s; were both recorded in the same run?')
    table = np.array(rows)
    gaps = np.diff(table[:, 12])
    if np.max(gaps) > max_gap:
        at = int(np.argmax(gaps))
        begin, end = table[at, 12], table[at + 1, 12]
        missing = sum(1 for stamp in unpaired if begin < stamp < end)
        cause = (f'{missing} odometry messages there have no {topics.REFERENCE.name} within '
                 f'{max_reference_age} s' if missing else 'no odometry was recorded there')
        raise BagError(f'{path} has a {gaps[at]:.2f} s gap in the paired odometry at trial '
                       f'time {table[at, 0]:.2f} s (limit {max_gap} s; {cause}); the trial '
                       'cannot be learned from')
    if np.any(np.diff(table[:, 0]) <= 0.0):
        raise BagError(f'{path}: the trial time of the reference does not increase; the bag '
                       'mixes several trials')
    ff = np.zeros((table.shape[0], 3))
    if feedforward:
        feedforward.sort(key=lambda item: item[0])
        ff_t = np.array([t for t, _ in feedforward])
        ff_v = np.array([v for _, v in feedforward])
        for k in range(3):
            ff[:, k] = np.interp(table[:, 12], ff_t, ff_v[:, k])
    return Trial(t=table[:, 0], position=table[:, 1:4], reference_position=table[:, 4:7],
                 path_error=table[:, 7:10], attitude_error=table[:, 10:12], feedforward=ff,
                 has_feedforward=bool(feedforward), source=str(path))
