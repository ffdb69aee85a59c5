"""
Frames NED/FSD (cores, ``odom_ned``, ``base_link_fsd``) and ENU/FLU (``odom``, ``base_link``).

Radians, metres, m/s, rad/s. Quaternions ``(x, y, z, w)``; ``q_a_b`` rotates ``b`` vectors
into ``a``. Euler angles ZYX, ``R = Rz(yaw) Ry(pitch) Rx(roll)``. Returned quaternions are
unit, with ``w > 0`` (or the first non-zero of ``x, y, z`` positive) and no ``-0.0``;
wrapped angles lie in ``(-pi, pi]``. Plain ``math`` for the control loop; the conversions
that a route's table computes for all its samples at once take ``xp``
(:mod:`larc_common.lanes`). The conventions in full: ``src/larc_common/doc/frames.md``.
"""

import math
from typing import Any, NoReturn, TypeAlias

from larc_common import kernels
from larc_common.lanes import SCALAR, wrap_to_pi

__all__ = [
    'Q_ENU_FROM_NED',
    'Q_FLU_FROM_FSD',
    'Quaternion',
    'Vector3',
    'euler_zyx_to_quaternion',
    'normalize_quaternion',
    'pose_enu_flu_to_ned_fsd',
    'pose_ned_fsd_to_enu_flu',
    'quaternion_to_euler_zyx',
    'twist_flu_to_fsd',
    'wrap_to_pi',
]

Vector3: TypeAlias = tuple[float, float, float]
"""Three floats: a vector ``(x, y, z)``, or one value per channel."""

Quaternion: TypeAlias = tuple[float, float, float, float]
"""A quaternion in ROS order ``(x, y, z, w)``."""

_TWO_PI = 2.0 * math.pi
_SQRT_HALF = math.sqrt(0.5)

# Quaternions with a norm below this are rejected as degenerate by normalize_quaternion.
_MIN_QUATERNION_NORM = 1e-12

# Below this cos(pitch) quaternion_to_euler_zyx treats the attitude as gimbal lock.
_GIMBAL_LOCK_COS_PITCH = 1e-10

Q_ENU_FROM_NED: Quaternion = (_SQRT_HALF, _SQRT_HALF, 0.0, 0.0)
"""Static transform ``odom`` (ENU) -> ``odom_ned`` (NED): ``v_enu = (e, n, -d)``."""

Q_FLU_FROM_FSD: Quaternion = (1.0, 0.0, 0.0, 0.0)
"""Static transform ``base_link`` (FLU) -> ``base_link_fsd`` (FSD): ``v_flu = (x, -y, -z)``."""

_Q_NED_FROM_ENU: Quaternion = (-_SQRT_HALF, -_SQRT_HALF, 0.0, 0.0)
# conj(Q_FLU_FROM_FSD): the same half turn.
_Q_FSD_FROM_FLU: Quaternion = (-1.0, 0.0, 0.0, 0.0)


@kernels.helper
def _normalized(x: float, y: float, z: float, w: float, xp: Any = SCALAR) -> Quaternion:
    """
    Return the unit, canonical quaternion; ValueError if non-finite or of zero norm.

    Canonical: ``q`` or ``-q``, whichever has ``w > 0`` (or the first non-zero of ``x, y, z``
    positive), with ``-0.0`` made ``+0.0``. Written in one function: it runs several times
    per control step. ``xp``: floats (:data:`~larc_common.lanes.SCALAR`) or arrays of lanes
    (:data:`~larc_common.lanes.LANES`), the same bits in each.
    """
    norm = xp.hypot(x, y, z, w)
    # NaN fails both comparisons too.
    if not xp.all((norm >= _MIN_QUATERNION_NORM) & (norm < math.inf)):
        _refuse_lanes(x, y, z, w, norm, xp)
    inv = 1.0 / norm
    x, y, z, w = x * inv, y * inv, z * inv, w * inv
    flip = w < 0.0
    if xp.any(w == 0.0):  # rare: the first non-zero of x, y, z decides
        flip = flip | ((w == 0.0) & ((x < 0.0) | ((x == 0.0) & (
            (y < 0.0) | ((y == 0.0) & (z < 0.0))))))
    # 1 or -1: multiplying by it is exact, as negation is. Adding +0.0 turns -0.0 into +0.0
    # and leaves every other value unchanged.
    sign = 1.0 - 2.0 * flip
    return (x * sign + 0.0, y * sign + 0.0, z * sign + 0.0, w * sign + 0.0)


def _refuse_lanes(x: Any, y: Any, z: Any, w: Any, norm: Any, xp: Any) -> NoReturn:
    """Raise :func:`_refuse`'s error for the first lane whose norm is refused."""
    refused = (norm < _MIN_QUATERNION_NORM) | (norm >= math.inf) | (norm != norm)
    _refuse(*xp.first(refused, x, y, z, w, norm))


@kernels.when_compiled
def _compiled_refusal() -> None:
    """Give numba :func:`_refuse_lanes` with a constant message (it formats no values)."""
    from numba.extending import overload

    # numba compares the signatures, annotations included: neither is annotated.
    @overload(_refuse_lanes)
    def refuse(x, y, z, w, norm, xp):  # type: ignore[no-untyped-def]
        def impl(x, y, z, w, norm, xp):  # type: ignore[no-untyped-def]
            raise ValueError('cannot normalize quaternion: components must be finite and its '
                             'norm at least 1e-12 (the compiled kernels name no values)')
        return impl


def _refuse(x: float, y: float, z: float, w: float, norm: float) -> NoReturn:
    """Raise the ValueError of a quaternion :func:`_normalized` cannot normalize."""
    if not math.isfinite(norm):
        raise ValueError(
            f'cannot normalize quaternion (x, y, z, w) = ({x}, {y}, {z}, {w}): '
            'components must be finite'
        )
    raise ValueError(
        f'cannot normalize quaternion (x, y, z, w) = ({x}, {y}, {z}, {w}): '
        f'norm {norm} is zero or below {_MIN_QUATERNION_NORM}'
    )


def _mul(a: Quaternion, b: Quaternion) -> Quaternion:
    """Return the raw Hamilton product ``a * b``, ``R(a * b) = R(a) R(b)``."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


@kernels.helper
def normalize_quaternion(q: Quaternion, xp: Any = SCALAR) -> Quaternion:
    """
    Return ``q`` as a unit quaternion with canonical sign.

    ``xp``: floats or arrays of lanes (:mod:`larc_common.lanes`).

    Raises
    ------
    ValueError
        If a component is NaN or inf, or the norm is below ``1e-12``.

    """
    return _normalized(q[0], q[1], q[2], q[3], xp)


@kernels.helper
def euler_zyx_to_quaternion(roll: float, pitch: float, yaw: float, xp: Any = SCALAR
                            ) -> Quaternion:
    """
    Return the quaternion of ``Rz(yaw) Ry(pitch) Rx(roll)`` [rad], body to world.

    ``xp``: floats or arrays of lanes (:mod:`larc_common.lanes`).

    Raises
    ------
    ValueError
        If an angle is not finite.

    """
    cr = xp.cos(0.5 * roll)
    sr = xp.sin(0.5 * roll)
    cp = xp.cos(0.5 * pitch)
    sp = xp.sin(0.5 * pitch)
    cy = xp.cos(0.5 * yaw)
    sy = xp.sin(0.5 * yaw)
    return _normalized(
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
        xp,
    )


@kernels.helper
def quaternion_to_euler_zyx(q: Quaternion, xp: Any = SCALAR) -> tuple[float, float, float]:
    """
    Return ``(roll, pitch, yaw)`` [rad] of ``q`` (normalized first).

    Roll and yaw in ``(-pi, pi]``, pitch in ``[-pi/2, pi/2]``, with no domain error near
    the poles; in gimbal lock (``cos(pitch) < 1e-10``) roll is 0 and yaw carries the whole
    rotation about the vertical (``doc/frames.md``). ``xp``: floats or arrays of lanes
    (:mod:`larc_common.lanes`).

    Raises
    ------
    ValueError
        If ``q`` is zero or not finite.

    """
    x, y, z, w = _normalized(q[0], q[1], q[2], q[3], xp)
    r00 = 1.0 - 2.0 * (y * y + z * z)
    r10 = 2.0 * (x * y + w * z)
    # Rounding can carry it just past 1 in magnitude.
    sin_pitch = xp.clip(2.0 * (w * y - x * z), -1.0, 1.0)
    cos_pitch = xp.hypot(r00, r10)
    pitch = xp.atan2(sin_pitch, cos_pitch)
    r01 = 2.0 * (x * y - w * z)
    r11 = 1.0 - 2.0 * (x * x + z * z)
    yaw = xp.atan2(r10, r00)
    sy = xp.sin(yaw)
    cy = xp.cos(yaw)
    r02 = 2.0 * (x * z + w * y)
    r12 = 2.0 * (y * z - w * x)
    # Row 1 of Rz(yaw)^T R is (0, cos(roll), -sin(roll)): roll from the yaw returned.
    roll = xp.atan2(sy * r02 - cy * r12, cy * r11 - sy * r01)
    # wrap_to_pi of an atan2 of finite numbers, which lies in [-pi, pi] and which
    # remainder(., 2 pi) returns unchanged: only -pi (adding exactly 2 pi) and -0.0 change.
    roll = roll + 0.0 + _TWO_PI * (roll <= -math.pi)
    yaw = yaw + 0.0 + _TWO_PI * (yaw <= -math.pi)
    locked = cos_pitch < _GIMBAL_LOCK_COS_PITCH
    if xp.any(locked):
        # With roll = 0: R01 = -sin(yaw), R11 = cos(yaw) for any pitch.
        about_vertical = xp.atan2(-r01, r11)
        roll = xp.where(locked, 0.0, roll)
        yaw = xp.where(locked, about_vertical + 0.0 + _TWO_PI * (about_vertical <= -math.pi),
                       yaw)
    return (roll, pitch, yaw)


def pose_ned_fsd_to_enu_flu(position_ned: Vector3,
                            q_ned_fsd: Quaternion) -> tuple[Vector3, Quaternion]:
    """
    Return the pose of ``base_link`` in ``odom`` of a body pose in NED/FSD [m].

    ``q_enu_flu = Q_ENU_FROM_NED q_ned_fsd conj(Q_FLU_FROM_FSD)``; the static transforms
    have no translation, so the position is only re-expressed.

    Raises
    ------
    ValueError
        If ``q_ned_fsd`` is zero or not finite.

    """
    return ((position_ned[1], position_ned[0], -position_ned[2]),
            _normalized(*_mul(_mul(Q_ENU_FROM_NED, q_ned_fsd), _Q_FSD_FROM_FLU)))


def pose_enu_flu_to_ned_fsd(position_enu: Vector3,
                            q_enu_flu: Quaternion) -> tuple[Vector3, Quaternion]:
    """
    Return the body pose in NED/FSD of a pose of ``base_link`` in ``odom`` [m].

    The inverse of :func:`pose_ned_fsd_to_enu_flu`.

    Raises
    ------
    ValueError
        If ``q_enu_flu`` is zero or not finite.

    """
    return ((position_enu[1], position_enu[0], -position_enu[2]),
            _normalized(*_mul(_mul(_Q_NED_FROM_ENU, q_enu_flu), Q_FLU_FROM_FSD)))


def twist_flu_to_fsd(linear: Vector3, angular: Vector3) -> tuple[Vector3, Vector3]:
    """Return a body twist [m/s, rad/s] in FSD axes from FLU: both parts ``(x, -y, -z)``."""
    return ((linear[0], -linear[1], -linear[2]), (angular[0], -angular[1], -angular[2]))
