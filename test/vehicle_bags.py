"""
Vehicle-style bags made from our own trials, for the learner's tests.

A vehicle's ``ros2 bag record`` differs from our recorders' bags: topics under a namespace,
REP-105 odometry (``odom`` / ``base_link``, ENU / FLU), odometry at 20-50 Hz, ROS time at a
wall-clock epoch, messages out of stamp order or twice. :func:`rewrite_bag` turns a bag of
the embedded runner into such a bag, one property at a time.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from larc_common import frames, topics
from larc_recording.bag import BagRecorder
from rosbags.rosbag2 import Reader

KEPT = (topics.CLOCK, topics.ODOMETRY, topics.REFERENCE, topics.FEEDFORWARD,
        topics.DIAGNOSTICS)
"""The topics a rewritten bag keeps: the learner's three and two it does not read."""
EPOCH_NS = 1_700_000_000_123_456_789
"""A wall-clock ROS time [ns] (November 2023) for trial time 0 of a shifted bag."""


def to_rep105(msg: Any) -> Any:
    """Re-express an ``odom_ned`` / ``base_link_fsd`` odometry in ``odom`` / ``base_link``."""
    pose = msg.pose.pose
    p, o = pose.position, pose.orientation
    position, q = frames.pose_ned_fsd_to_enu_flu((p.x, p.y, p.z), (o.x, o.y, o.z, o.w))
    p.x, p.y, p.z = position
    o.x, o.y, o.z, o.w = q
    twist = msg.twist.twist
    # FSD -> FLU flips y and z, as FLU -> FSD does.
    for vector in (twist.linear, twist.angular):
        vector.y, vector.z = -vector.y, -vector.z
    msg.header.frame_id, msg.child_frame_id = topics.FRAME_ODOM, topics.FRAME_BASE_LINK
    return msg


def _restamp(msg: Any, shift_ns: int) -> None:
    total = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec + shift_ns
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(total, 1_000_000_000)


def rewrite_bag(source: Path, dest: Path, *, namespace: str = '', rep105: bool = False,
                odometry_every: int = 1, odometry_phase: int = 0, shift_ns: int = 0,
                odometry_delay_ns: int = 0,
                reorder: Sequence[int] = (), duplicate: Sequence[int] = (),
                edit_odometry: Callable[[int, Any], None] | None = None) -> Path:
    """
    Write ``dest``: the messages of :data:`KEPT` in ``source``, changed as asked.

    Parameters
    ----------
    source, dest
        The embedded runner's bag, and the bag directory to write.
    namespace
        Records the topics as ``/<namespace>/auv/...``.
    rep105
        Odometry in ``odom`` / ``base_link`` (ENU / FLU).
    odometry_every, odometry_phase
        Keep odometry message ``k`` (in recorded order) when ``k % every == phase``: 5 turns
        100 Hz into 20 Hz.
    shift_ns
        Added to every header stamp and receive time [ns], as ROS time at a wall clock.
    odometry_delay_ns
        Added to the odometry's header stamps only [ns]: a driver whose clock ticks off the
        trajectory publisher's.
    reorder
        Indices (among the odometry kept) of messages recorded after their successor: the
        pair arrives swapped, receive times unchanged.
    duplicate
        Indices (among the odometry kept) of messages recorded twice in a row.
    edit_odometry
        Called with the index and each kept odometry message before it is written.

    """
    with Reader(source) as reader, BagRecorder(dest, KEPT, namespace=namespace) as bag:
        specs = {topics.absolute_name(spec): spec for spec in KEPT}
        wanted = [c for c in reader.connections if c.topic in specs]
        odometry: list[tuple[int, bytes]] = []
        count = 0
        for connection, timestamp, data in reader.messages(connections=wanted):
            spec = specs[connection.topic]
            msg = bag.typestore.deserialize_cdr(data, spec.msgtype)
            if spec is topics.TF_STATIC or not hasattr(msg, 'header'):
                bag.write(spec, msg, timestamp + shift_ns)
                continue
            if spec is topics.ODOMETRY:
                _restamp(msg, shift_ns + odometry_delay_ns)
                count += 1
                if (count - 1) % odometry_every != odometry_phase:
                    continue
                if rep105:
                    msg = to_rep105(msg)
                if edit_odometry is not None:
                    edit_odometry(len(odometry), msg)
                odometry.append((timestamp + shift_ns + odometry_delay_ns,
                                 bag.typestore.serialize_cdr(msg, spec.msgtype)))
                continue
            _restamp(msg, shift_ns)
            bag.write(spec, msg, timestamp + shift_ns)
        order = list(range(len(odometry)))
        for k in reorder:
            order[k], order[k + 1] = order[k + 1], order[k]
        times = [timestamp for timestamp, _ in odometry]
        for position, k in enumerate(order):
            for _ in range(2 if k in duplicate else 1):
                bag.write_raw(topics.ODOMETRY, odometry[k][1], times[position])
    return dest
