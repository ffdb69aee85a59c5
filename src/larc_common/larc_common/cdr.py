"""
CDR bytes of the stack's fixed-layout messages, packed and read without message objects.

Building a message object and serialising it costs 5-10 us per message in CPython, and
rclpy's conversion of a received ``nav_msgs/Odometry`` into one costs more (its two
36-element covariances become numpy arrays). The control-rate messages have fixed layouts,
so these encoders pack their little-endian CDR bytes directly, with the constant parts
(frame ids, sequence lengths, padding) precomputed, in about a microsecond, and the decoders
read them back with ``struct``. Three users: the embedded runner records a trial with them,
the learner reads bags with them, and the nodes publish and take their control-rate topics
serialised with them (rclpy's raw publications and subscriptions; larc_common's
``doc/wire.md``). Tests prove every encoder gives the bytes of the ``rosbags`` serialiser
for ROS 2 Jazzy, that rclpy reads them as the messages they stand for, and that the
decoders read what both serialisers write.

CDR rules used here: a 4-byte encapsulation header (``00 01 00 00``, little endian), then
fields aligned to their size relative to the end of that header; strings are a uint32
length (including the terminating NUL), the bytes and the NUL; sequences are a uint32 count
followed by their elements.
"""

from __future__ import annotations

import struct

from larc_common.errors import UserError
from larc_common.stamps import ns_from_sec_nanosec, seconds_from_sec_nanosec, stamp_sec_nanosec

_ENCAPSULATION = b'\x00\x01\x00\x00'
_D36 = struct.Struct('<36d')


class _Layout:
    """Accumulates the constant bytes of a message and tracks the CDR offset."""

    def __init__(self, offset: int = 0) -> None:
        self.data = bytearray()
        self.offset = offset

    def align(self, size: int) -> None:
        pad = (-self.offset) % size
        self.data += b'\x00' * pad
        self.offset += pad

    def uint32(self, value: int) -> None:
        self.align(4)
        self.data += struct.pack('<I', value)
        self.offset += 4

    def string(self, text: str) -> None:
        raw = text.encode('utf-8') + b'\x00'
        self.uint32(len(raw))
        self.data += raw
        self.offset += len(raw)


def _header_tail(frame_id: str, then_align: int) -> tuple[bytes, int]:
    """Return the bytes after the stamp up to the first aligned field, and the offset."""
    layout = _Layout(offset=8)
    layout.string(frame_id)
    layout.align(then_align)
    return bytes(layout.data), layout.offset


class StampedVectorsEncoder:
    """
    ``std_msgs/Header`` followed by ``n`` float64 values.

    Serves ``Vector3Stamped`` (3), ``TwistStamped``, ``AccelStamped`` and ``WrenchStamped``
    (6): their bodies are plain sequences of doubles.
    """

    def __init__(self, frame_id: str, count: int) -> None:
        tail, _ = _header_tail(frame_id, 8)
        self._struct = struct.Struct(f'<4siI{len(tail)}s{count}d')
        self._tail = tail

    def encode(self, t: float, *values: float) -> bytes:
        """Return the CDR bytes of the message stamped ``t`` [s] with ``values``."""
        sec, nanosec = stamp_sec_nanosec(t)
        return self._struct.pack(_ENCAPSULATION, sec, nanosec, self._tail, *values)

    def encode_stamp(self, sec: int, nanosec: int, *values: float) -> bytes:
        """
        Return the CDR bytes of the message stamped ``(sec, nanosec)`` with ``values``.

        For a caller that writes several messages of one stamp and splits it once
        (:func:`larc_common.stamps.stamp_sec_nanosec`); :meth:`encode` splits ``t`` itself.
        """
        return self._struct.pack(_ENCAPSULATION, sec, nanosec, self._tail, *values)


class ClockEncoder:
    """``rosgraph_msgs/Clock``."""

    _struct = struct.Struct('<4siI')

    def encode(self, t: float) -> bytes:
        """Return the CDR bytes of the clock at ``t`` [s]."""
        sec, nanosec = stamp_sec_nanosec(t)
        return self._struct.pack(_ENCAPSULATION, sec, nanosec)

    def encode_stamp(self, sec: int, nanosec: int) -> bytes:
        """Return the CDR bytes of the clock at ``(sec, nanosec)``."""
        return self._struct.pack(_ENCAPSULATION, sec, nanosec)


class OdometryEncoder:
    """
    ``nav_msgs/Odometry``: header, child frame, pose + 36 covariance, twist + 36.

    The covariances are packed once per tuple given (kept while the caller passes the
    same tuple object, as a recorder does at every step): 72 doubles are most of the
    message, and packing them each time cost more than the rest of it.
    """

    def __init__(self, frame_id: str, child_frame_id: str) -> None:
        layout = _Layout(offset=8)
        layout.string(frame_id)
        layout.string(child_frame_id)
        layout.align(8)
        self._tail = bytes(layout.data)
        self._struct = struct.Struct(f'<4siI{len(self._tail)}s7d{_D36.size}s6d{_D36.size}s')
        self._pose_key: tuple[float, ...] | None = None
        self._pose_bytes = b''
        self._twist_key: tuple[float, ...] | None = None
        self._twist_bytes = b''

    def encode(self, t: float, position: tuple[float, float, float],
               orientation: tuple[float, float, float, float],
               pose_covariance: tuple[float, ...], linear: tuple[float, float, float],
               angular: tuple[float, float, float],
               twist_covariance: tuple[float, ...]) -> bytes:
        """Return the CDR bytes; covariances are the 36 row-major values each."""
        sec, nanosec = stamp_sec_nanosec(t)
        return self.encode_stamp(sec, nanosec, position, orientation, pose_covariance, linear,
                                 angular, twist_covariance)

    def encode_stamp(self, sec: int, nanosec: int, position: tuple[float, float, float],
                     orientation: tuple[float, float, float, float],
                     pose_covariance: tuple[float, ...], linear: tuple[float, float, float],
                     angular: tuple[float, float, float],
                     twist_covariance: tuple[float, ...]) -> bytes:
        """Return the CDR bytes of :meth:`encode` for the stamp ``(sec, nanosec)``."""
        # Identity, not equality: a tuple cannot change, and comparing 36 floats per step
        # would cost what the cache saves. struct.error if a covariance is not 36 numbers.
        if pose_covariance is not self._pose_key:
            self._pose_bytes = _D36.pack(*pose_covariance)
            self._pose_key = pose_covariance if type(pose_covariance) is tuple else None
        if twist_covariance is not self._twist_key:
            self._twist_bytes = _D36.pack(*twist_covariance)
            self._twist_key = twist_covariance if type(twist_covariance) is tuple else None
        return self._struct.pack(_ENCAPSULATION, sec, nanosec, self._tail, *position,
                                 *orientation, self._pose_bytes, *linear, *angular,
                                 self._twist_bytes)


class TransformEncoder:
    """``tf2_msgs/TFMessage`` holding one ``TransformStamped``."""

    def __init__(self, frame_id: str, child_frame_id: str) -> None:
        layout = _Layout(offset=12)  # count (4) + stamp (8)
        layout.string(frame_id)
        layout.string(child_frame_id)
        layout.align(8)
        self._tail = bytes(layout.data)
        # The encapsulation and the transform count (1) lead as one constant.
        self._head = _ENCAPSULATION + struct.pack('<I', 1)
        self._struct = struct.Struct(f'<8siI{len(self._tail)}s7d')

    def encode(self, t: float, translation: tuple[float, float, float],
               rotation: tuple[float, float, float, float]) -> bytes:
        """Return the CDR bytes of the transform stamped ``t`` [s]."""
        sec, nanosec = stamp_sec_nanosec(t)
        return self._struct.pack(self._head, sec, nanosec, self._tail, *translation,
                                 *rotation)

    def encode_stamp(self, sec: int, nanosec: int, translation: tuple[float, float, float],
                     rotation: tuple[float, float, float, float]) -> bytes:
        """Return the CDR bytes of the transform stamped ``(sec, nanosec)``."""
        return self._struct.pack(self._head, sec, nanosec, self._tail, *translation,
                                 *rotation)


class ReferenceEncoder:
    """
    ``trajectory_msgs/MultiDOFJointTrajectory`` with one joint and one point.

    The point holds one transform, one velocity twist, one acceleration twist and
    ``time_from_start`` (see :mod:`larc_guidance.messages` for the meaning of the fields).
    """

    def __init__(self, frame_id: str, joint_name: str) -> None:
        layout = _Layout(offset=8)
        layout.string(frame_id)
        layout.uint32(1)  # joint_names
        layout.string(joint_name)
        layout.uint32(1)  # points
        layout.uint32(1)  # transforms
        layout.align(8)
        self._tail = bytes(layout.data)
        # transform (7 d), velocities: count, pad, twist (6 d), accelerations: count, pad,
        # twist (6 d), time_from_start (int32, uint32); the offsets stay 8-aligned.
        self._struct = struct.Struct(f'<4siI{len(self._tail)}s7dI4x6dI4x6diI')

    def encode(self, t: float, transform: tuple[float, ...], velocity: tuple[float, ...],
               acceleration: tuple[float, ...], time_from_start: float) -> bytes:
        """Return the CDR bytes; ``transform`` is translation + quaternion (x, y, z, w)."""
        sec, nanosec = stamp_sec_nanosec(t)
        return self.encode_stamp(sec, nanosec, transform, velocity, acceleration,
                                 time_from_start)

    def encode_stamp(self, sec: int, nanosec: int, transform: tuple[float, ...],
                     velocity: tuple[float, ...], acceleration: tuple[float, ...],
                     time_from_start: float) -> bytes:
        """Return the CDR bytes of :meth:`encode` for the stamp ``(sec, nanosec)``."""
        d_sec, d_nanosec = stamp_sec_nanosec(time_from_start)
        return self._struct.pack(
            _ENCAPSULATION, sec, nanosec, self._tail, *transform, 1, *velocity, 1,
            *acceleration, d_sec, d_nanosec)


class Float64ArrayEncoder:
    """``std_msgs/Float64MultiArray`` with one labelled dimension of fixed size."""

    def __init__(self, label: str, size: int) -> None:
        layout = _Layout()
        layout.uint32(1)  # dim
        layout.string(label)
        layout.uint32(size)
        layout.uint32(size)  # stride of the only dimension: the whole array
        layout.uint32(0)  # data_offset
        layout.uint32(size)
        layout.align(8)
        self._struct = struct.Struct(f'<{4 + len(layout.data)}s{size}d')
        self._head = _ENCAPSULATION + bytes(layout.data)

    def encode(self, values: tuple[float, ...]) -> bytes:
        """Return the CDR bytes of ``values``."""
        return self._struct.pack(self._head, *values)


class CdrLayoutError(UserError, ValueError):
    """Serialised data does not have the layout the fast decoder reads."""


class _Cursor:
    """Reads little-endian CDR fields from ``data`` (alignment relative to the body)."""

    def __init__(self, data: bytes | memoryview) -> None:
        if bytes(data[:4]) != _ENCAPSULATION:
            raise CdrLayoutError('not little-endian CDR (encapsulation header '
                                 f'{bytes(data[:4]).hex()})')
        self.data = data
        self.offset = 0

    def align(self, size: int) -> None:
        self.offset += (-self.offset) % size

    def unpack(self, fmt: struct.Struct) -> tuple[object, ...]:
        values = fmt.unpack_from(self.data, 4 + self.offset)
        self.offset += fmt.size
        return values

    def uint32(self) -> int:
        self.align(4)
        (value,) = _U32.unpack_from(self.data, 4 + self.offset)
        self.offset += 4
        return int(value)

    def string(self) -> str:
        size = self.uint32()
        start = 4 + self.offset
        if size == 0 or start + size > len(self.data):
            raise CdrLayoutError('string runs past the end of the message')
        text = bytes(self.data[start:start + size - 1]).decode('utf-8')
        self.offset += size
        return text

    def doubles(self, fmt: struct.Struct) -> tuple[float, ...]:
        self.align(8)
        return self.unpack(fmt)  # type: ignore[return-value]


_U32 = struct.Struct('<I')
_STAMP = struct.Struct('<iI')
_D3 = struct.Struct('<3d')
_D6 = struct.Struct('<6d')
_D7 = struct.Struct('<7d')
_D85 = struct.Struct('<85d')


def _header(cursor: _Cursor) -> tuple[int, str]:
    sec, nanosec = cursor.unpack(_STAMP)
    return ns_from_sec_nanosec(sec, nanosec), cursor.string()  # type: ignore[arg-type]


def decode_odometry(data: bytes | memoryview) -> tuple[int, str, str, tuple[float, ...]]:
    """
    Return ``(stamp_ns, frame_id, child_frame_id, values)`` of a ``nav_msgs/Odometry``.

    ``values`` holds position (3), orientation (4), pose covariance (36), linear (3),
    angular (3) and twist covariance (36).

    Raises
    ------
    CdrLayoutError
        If the bytes are not an odometry message in little-endian CDR.

    """
    try:
        cursor = _Cursor(data)
        stamp, frame = _header(cursor)
        child = cursor.string()
        return stamp, frame, child, cursor.doubles(_D85)
    except (struct.error, UnicodeDecodeError) as exc:
        raise CdrLayoutError(f'truncated or malformed odometry: {exc}') from exc


def decode_reference(data: bytes | memoryview
                     ) -> tuple[int, str, tuple[float, ...], tuple[float, ...],
                                tuple[float, ...], float]:
    """
    Return ``(stamp_ns, frame_id, transform, velocity, acceleration, time_from_start)``.

    For a ``trajectory_msgs/MultiDOFJointTrajectory`` with one point holding one transform
    (translation + quaternion), one velocity and one acceleration twist.

    Raises
    ------
    CdrLayoutError
        If the bytes are malformed or the message is not one point of one of each.

    """
    try:
        cursor = _Cursor(data)
        stamp, frame = _header(cursor)
        for _ in range(cursor.uint32()):
            cursor.string()
        fields = []
        for name, fmt in (('points', None), ('transforms', _D7), ('velocities', _D6),
                          ('accelerations', _D6)):
            count = cursor.uint32()
            if count != 1:
                raise CdrLayoutError(f'reference with {count} {name}; expected one point '
                                     'with one of each of transforms, velocities, '
                                     'accelerations')
            if fmt is not None:
                fields.append(cursor.doubles(fmt))
        sec, nanosec = cursor.unpack(_STAMP)
    except (struct.error, UnicodeDecodeError) as exc:
        raise CdrLayoutError(f'truncated or malformed reference: {exc}') from exc
    transform, velocity, acceleration = fields
    return (stamp, frame, transform, velocity, acceleration,
            seconds_from_sec_nanosec(sec, nanosec))  # type: ignore[arg-type]


_STAMPED = {3: _D3, 6: _D6}


def decode_stamped_vectors(data: bytes | memoryview, count: int
                           ) -> tuple[int, str, tuple[float, ...]]:
    """
    Return ``(stamp_ns, frame_id, values)`` of a header followed by ``count`` float64.

    What :class:`StampedVectorsEncoder` writes: ``Vector3Stamped`` (3), ``TwistStamped``,
    ``AccelStamped`` and ``WrenchStamped`` (6, linear or force first).

    Raises
    ------
    CdrLayoutError
        If the bytes are not such a message in little-endian CDR.

    """
    try:
        cursor = _Cursor(data)
        stamp, frame = _header(cursor)
        return stamp, frame, cursor.doubles(_STAMPED[count])
    except (struct.error, UnicodeDecodeError) as exc:
        raise CdrLayoutError(f'truncated or malformed message of a header and {count} '
                             f'float64: {exc}') from exc
