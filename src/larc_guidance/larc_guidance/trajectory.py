"""
Desired trajectories of the net-cage inspection and their Serret-Frenet frames.

A trajectory is a twice (here: three times) differentiable curve ``p_d(t)`` in NED [m] over
the trial time ``t`` in ``[0, duration]`` [s]. From its derivatives follow the path angles
and the desired speed (seed Sec. 3.1.2)::

    U_d     = |p_d'|
    psi_d   = atan2(y_d', x_d')                  (unwrapped: continuous over every turn)
    theta_d = atan2(-z_d', sqrt(x_d'^2 + y_d'^2)) (NED z is down; positive pitch is nose up)

and the Serret-Frenet (path-tangential) frame ``R_F^I = Rz(psi_d) Ry(theta_d)``
(:mod:`larc_common.kinematics`), whose x axis is the unit tangent ``p_d' / U_d``.

Two kinds are provided: :class:`NetCageSpiral`, the seed's two-stage route of eqs. (21)-(22)
with its geometry as parameters, and :class:`WaypointRoute`, a user route given as timed
waypoints and smoothed by a cubic spline. Each carries a ``trajectory_id``, a hash of its
definition, which every product derived from it (feedforward profiles, bags) records.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
import hashlib
import json
import math
from pathlib import Path
from typing import Any, Protocol

from larc_common.errors import UserError
from larc_common.frames import Vector3
from larc_common.lanes import SCALAR
from larc_common.records import slot_init
import numpy as np


class TrajectoryError(UserError, ValueError):
    """A trajectory definition or a route file is unusable; the message says why."""


@slot_init
@dataclass(frozen=True, slots=True)
class ReferenceSample:
    """
    The desired state at trial time ``t`` [s].

    Attributes
    ----------
    position, velocity, acceleration
        ``p_d`` [m], ``p_d'`` [m/s], ``p_d''`` [m/s^2] in NED.
    speed, speed_rate
        ``U_d = |p_d'|`` [m/s] and its time derivative [m/s^2].
    theta_d, psi_d
        Path pitch and (unwrapped) path yaw [rad].
    theta_d_rate, psi_d_rate
        Their time derivatives [rad/s].
    theta_d_accel, psi_d_accel
        Their second time derivatives [rad/s^2].

    """

    t: float
    position: Vector3
    velocity: Vector3
    acceleration: Vector3
    speed: float
    speed_rate: float
    theta_d: float
    psi_d: float
    theta_d_rate: float
    psi_d_rate: float
    theta_d_accel: float
    psi_d_accel: float


class Trajectory(Protocol):
    """What guidance and the trajectory publisher need from a trajectory."""

    @property
    def duration(self) -> float:
        """Length of the trial [s]."""
        ...

    @property
    def trajectory_id(self) -> str:
        """Hash of the definition, to tie derived products to the trajectory."""
        ...

    def sample(self, t: float, xp: Any = SCALAR) -> ReferenceSample:
        """
        Return the desired state at trial time ``t`` in ``[0, duration]``.

        ``xp``: one time, or an array of them, for a sample of arrays
        (:mod:`larc_common.lanes`); each lane as the one time gives it, bit for bit.
        """
        ...


def definition_id(kind: str, definition: dict[str, object]) -> str:
    """Return a short stable hash of a trajectory definition (16 hex digits of SHA-256)."""
    text = json.dumps({'kind': kind, **definition}, sort_keys=True, separators=(',', ':'))
    return hashlib.sha256(text.encode('utf-8')).hexdigest()[:16]


_NO_POSITION: Vector3 = (math.nan, math.nan, math.nan)


def path_angles(t: float, velocity: Vector3, acceleration: Vector3, jerk: Vector3,
                psi_hint: float, position: Vector3 = _NO_POSITION,
                xp: Any = SCALAR) -> ReferenceSample:
    """
    Build the reference sample at ``position`` [m] from the position derivatives at ``t``.

    ``psi_hint`` is a nearby value of the unwrapped path yaw; the result is the branch of
    ``atan2(y', x')`` closest to it. Raises TrajectoryError where the path stands still.
    ``xp``: floats or arrays of samples (:mod:`larc_common.lanes`).
    """
    vx, vy, vz = velocity
    ax, ay, az = acceleration
    jx, jy, jz = jerk
    h2 = vx * vx + vy * vy
    h = xp.sqrt(h2)
    speed2 = h2 + vz * vz
    speed = xp.sqrt(speed2)
    if xp.any(h < 1e-9):
        (at,) = xp.first(h < 1e-9, t)
        raise TrajectoryError(f'the route has no horizontal motion at t = {at:.3f} s, so its '
                              'path yaw is undefined; give every waypoint leg some travel')
    raw = xp.atan2(vy, vx)
    psi = raw + 2.0 * math.pi * xp.round((psi_hint - raw) / (2.0 * math.pi))
    # psi' = (x' y'' - y' x'') / h^2 and its derivative by the quotient rule.
    cross = vx * ay - vy * ax
    cross_dot = vx * jy - vy * jx
    h2_dot = 2.0 * (vx * ax + vy * ay)
    psi_rate = cross / h2
    psi_accel = (cross_dot * h2 - cross * h2_dot) / (h2 * h2)
    # theta = atan2(-z', h): theta' = (-z'' h + z' h') / U^2.
    h_dot = (vx * ax + vy * ay) / h
    h_ddot = (ax * ax + ay * ay + vx * jx + vy * jy - h_dot * h_dot) / h
    num = -az * h + vz * h_dot
    num_dot = -jz * h + vz * h_ddot
    speed2_dot = h2_dot + 2.0 * vz * az
    theta_rate = num / speed2
    theta_accel = (num_dot * speed2 - num * speed2_dot) / (speed2 * speed2)
    return ReferenceSample(
        t=t, position=position, velocity=velocity,
        acceleration=acceleration, speed=speed,
        speed_rate=(vx * ax + vy * ay + vz * az) / speed,
        theta_d=xp.atan2(-vz, h), psi_d=psi, theta_d_rate=theta_rate, psi_d_rate=psi_rate,
        theta_d_accel=theta_accel, psi_d_accel=psi_accel)


@dataclass(frozen=True)
class NetCageSpiral:
    """
    The seed's two-stage net-cage route, eqs. (21)-(22), with its geometry as parameters.

    Stage I, ``0 <= t <= T1``: a planar spiral at depth ``z0`` whose radius grows linearly
    to the cage radius ``R`` while the polar angle turns at ``omega1``::

        r = R t / T1,  phi = omega1 t,  p_d = (r cos phi, r sin phi, z0)

    Stage II, ``T1 <= t <= T1 + T2``: a helix on the cage wall, turning at ``omega2`` and
    descending linearly by ``depth_span``::

        phi = omega1 T1 + omega2 (t - T1)
        p_d = (R cos phi, R sin phi, z0 + depth_span (t - T1) / T2)

    The seed's values (defaults): R = 9.7 m, T1 = 150 s, omega1 = 0.04 pi rad/s, T2 = 450 s,
    omega2 = 2 pi / 45 rad/s, z0 = 0.15 m, depth_span = 19.55 m; its ``6 pi`` in eq. (22) is
    ``omega1 T1``, so the position is continuous at ``T1`` for any geometry. The seed's z is
    read as NED depth (z(0) = 0.15 m below the surface), so stage II dives down the wall.
    The velocity is not continuous at ``T1`` (the radial component stops, the vertical one
    starts): that is the seed's route.
    """

    cage_radius: float = 9.7
    spiral_duration: float = 150.0
    spiral_turn_rate: float = 0.04 * math.pi
    helix_duration: float = 450.0
    helix_turn_rate: float = 2.0 * math.pi / 45.0
    start_depth: float = 0.15
    depth_span: float = 19.55

    def __post_init__(self) -> None:
        for name in ('cage_radius', 'spiral_duration', 'helix_duration'):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0.0):
                raise TrajectoryError(f'{name} must be positive, got {getattr(self, name)!r}')
        for name in ('spiral_turn_rate', 'helix_turn_rate', 'start_depth', 'depth_span'):
            if not math.isfinite(getattr(self, name)):
                raise TrajectoryError(f'{name} must be finite, got {getattr(self, name)!r}')
        if self.helix_turn_rate == 0.0:
            raise TrajectoryError('helix_turn_rate must be non-zero: a helix has to turn')

    @property
    def duration(self) -> float:
        """Length of the trial [s]."""
        return self.spiral_duration + self.helix_duration

    @property
    def trajectory_id(self) -> str:
        """Hash of the geometry."""
        return definition_id('net_cage_spiral', asdict(self))

    def _derivatives(self, t: float, xp: Any = SCALAR
                     ) -> tuple[Vector3, Vector3, Vector3, Vector3, float]:
        spiral = t <= self.spiral_duration
        if xp.all(spiral):
            return self._spiral(t, xp)
        if not xp.any(spiral):
            return self._helix(t, xp)
        # Samples of both stages: each stage's formulas on every sample, then the right one.
        both: Any = zip(self._spiral(t, xp), self._helix(t, xp), strict=True)
        return tuple(  # type: ignore[return-value]
            tuple(xp.where(spiral, a, b) for a, b in zip(s, h, strict=True))
            if isinstance(s, tuple) else xp.where(spiral, s, h) for s, h in both)

    def _spiral(self, t: float, xp: Any) -> tuple[Vector3, Vector3, Vector3, Vector3, float]:
        big_r, t1, w1 = self.cage_radius, self.spiral_duration, self.spiral_turn_rate
        rate = big_r / t1
        r = rate * t
        phi = w1 * t
        c, s = xp.cos(phi), xp.sin(phi)
        # d^k/dt^k of r (cos phi, sin phi) with r' = rate, r'' = 0.
        position = (r * c, r * s, self.start_depth)
        velocity = (rate * c - r * w1 * s, rate * s + r * w1 * c, 0.0)
        acceleration = (-2.0 * rate * w1 * s - r * w1 * w1 * c,
                        2.0 * rate * w1 * c - r * w1 * w1 * s, 0.0)
        jerk = (-3.0 * rate * w1 * w1 * c + r * w1**3 * s,
                -3.0 * rate * w1 * w1 * s - r * w1**3 * c, 0.0)
        psi_hint = phi + xp.atan2(r * w1, rate)
        return position, velocity, acceleration, jerk, psi_hint

    def _helix(self, t: float, xp: Any) -> tuple[Vector3, Vector3, Vector3, Vector3, float]:
        big_r, t1, w1 = self.cage_radius, self.spiral_duration, self.spiral_turn_rate
        w2 = self.helix_turn_rate
        phi = w1 * t1 + w2 * (t - t1)
        c, s = xp.cos(phi), xp.sin(phi)
        climb = self.depth_span / self.helix_duration
        position = (big_r * c, big_r * s, self.start_depth + climb * (t - t1))
        velocity = (-big_r * w2 * s, big_r * w2 * c, climb)
        acceleration = (-big_r * w2 * w2 * c, -big_r * w2 * w2 * s, 0.0)
        jerk = (big_r * w2**3 * s, -big_r * w2**3 * c, 0.0)
        psi_hint = phi + math.copysign(0.5 * math.pi, w2)
        return position, velocity, acceleration, jerk, psi_hint

    def sample(self, t: float, xp: Any = SCALAR) -> ReferenceSample:
        """
        Return the desired state at trial time ``t`` [s] (analytic derivatives).

        ``xp``: one time, or an array of them (:mod:`larc_common.lanes`).
        """
        _require_on_route(t, self.duration, xp)
        position, velocity, acceleration, jerk, psi_hint = self._derivatives(t, xp)
        return path_angles(t, velocity, acceleration, jerk, psi_hint, position, xp)


def _require_on_route(t: float, duration: float, xp: Any) -> None:
    """Raise TrajectoryError unless every ``t`` lies in ``[0, duration]`` [s]."""
    outside = (t < 0.0) | (t > duration) | (t != t)  # NaN is outside too
    if xp.any(outside):
        (at,) = xp.first(outside, t)
        raise TrajectoryError(f'trial time {at!r} s is outside the route [0, {duration!r}] s')


class WaypointRoute:
    """
    A route through timed waypoints ``(t, x, y, z)``, smoothed by a cubic spline.

    Parameters
    ----------
    times
        Waypoint times [s], strictly increasing, starting at 0 (trial time).
    points
        Waypoints in NED [m], shape (N, 3), N >= 4.
    smoothing
        0 interpolates the waypoints with a natural cubic spline (C2); a positive value is
        the penalty ``lam`` of scipy's ``make_smoothing_spline`` on each axis, trading
        fidelity to the waypoints for smoothness [s^3].

    """

    def __init__(self, times: np.ndarray, points: np.ndarray, *, smoothing: float = 0.0,
                 source: str = 'waypoints') -> None:
        from scipy.interpolate import CubicSpline, make_smoothing_spline

        times = np.asarray(times, dtype=float)
        points = np.asarray(points, dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or times.shape != (points.shape[0],):
            raise TrajectoryError(f'{source}: need N times and N x 3 NED points, got '
                                  f'{times.shape} and {points.shape}')
        if times.size < 4:
            raise TrajectoryError(f'{source}: a spline route needs at least 4 waypoints, '
                                  f'got {times.size}')
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(points))):
            raise TrajectoryError(f'{source}: waypoints must be finite numbers')
        if times[0] != 0.0:
            raise TrajectoryError(f'{source}: the first waypoint time must be 0 (trial time '
                                  f'starts at 0), got {float(times[0])!r} s')
        steps = np.diff(times)
        if np.any(steps <= 0.0):
            bad = int(np.argmax(steps <= 0.0))
            raise TrajectoryError(f'{source}: waypoint times must increase strictly; '
                                  f'waypoint {bad + 2} has t = {float(times[bad + 1])!r} s '
                                  f'after {float(times[bad])!r} s')
        if not (math.isfinite(smoothing) and smoothing >= 0.0):
            raise TrajectoryError(f'{source}: smoothing must be >= 0, got {smoothing!r}')
        if smoothing > 0.0:
            self._splines = [make_smoothing_spline(times, points[:, k], lam=smoothing)
                             for k in range(3)]
        else:
            self._splines = [CubicSpline(times, points[:, k], bc_type='natural')
                             for k in range(3)]
        self._derivs = [[s.derivative(n) for n in (1, 2, 3)] for s in self._splines]
        self._duration = float(times[-1])
        self._id = definition_id('waypoint_route', {
            'times': times.tolist(), 'points': points.tolist(), 'smoothing': smoothing})
        # A table of the unwrapped path yaw picks the 2 pi branch of atan2 at any time.
        table_t = np.linspace(0.0, self._duration, max(2, int(self._duration / 0.05) + 1))
        velocity = np.stack([d[0](table_t) for d in self._derivs], axis=1)
        horizontal = np.hypot(velocity[:, 0], velocity[:, 1])
        if np.min(horizontal) < 1e-6:
            at = float(table_t[int(np.argmin(horizontal))])
            raise TrajectoryError(f'{source}: the smoothed route stops moving horizontally '
                                  f'near t = {at:.2f} s, where its path yaw is undefined; '
                                  'space the waypoints so the vehicle keeps moving')
        self._table_t = table_t
        self._table_psi = np.unwrap(np.arctan2(velocity[:, 1], velocity[:, 0]))

    @classmethod
    def from_csv(cls, path: str | Path, *, smoothing: float = 0.0) -> WaypointRoute:
        """Read a route from a CSV file with the header ``t,x,y,z`` (s, m NED)."""
        path = Path(path)
        try:
            with path.open(encoding='utf-8') as stream:
                header = stream.readline().strip().replace(' ', '').split(',')
                if header != ['t', 'x', 'y', 'z']:
                    raise TrajectoryError(f'{path}: the first line must be the header t,x,y,z '
                                          f'(time in s, NED position in m), got {header}')
                data = np.loadtxt(stream, delimiter=',', ndmin=2)
        except OSError as exc:
            raise TrajectoryError(f'cannot read route file {path}: {exc.strerror}') from exc
        except ValueError as exc:
            raise TrajectoryError(f'{path}: every row needs four numbers t,x,y,z ({exc})') \
                from exc
        if data.shape[1] != 4:
            raise TrajectoryError(f'{path}: every row needs four numbers t,x,y,z')
        return cls(data[:, 0], data[:, 1:], smoothing=smoothing, source=str(path))

    @property
    def duration(self) -> float:
        """Length of the trial [s]: the last waypoint time."""
        return self._duration

    @property
    def trajectory_id(self) -> str:
        """Hash of the waypoints and the smoothing."""
        return self._id

    def sample(self, t: float, xp: Any = SCALAR) -> ReferenceSample:
        """
        Return the desired state at trial time ``t`` [s] (spline derivatives).

        ``xp``: one time, or an array of them (:mod:`larc_common.lanes`), sampled one by
        one: scipy's splines are not checked to give the same bits on an array.
        """
        _require_on_route(t, self._duration, xp)
        if xp is not SCALAR:
            return stack_samples([self.sample(x) for x in np.asarray(t, float).tolist()])
        position = (float(self._splines[0](t)), float(self._splines[1](t)),
                    float(self._splines[2](t)))
        d = [[float(self._derivs[k][n](t)) for k in range(3)] for n in range(3)]
        hint = float(np.interp(t, self._table_t, self._table_psi))
        return path_angles(t, (d[0][0], d[0][1], d[0][2]), (d[1][0], d[1][1], d[1][2]),
                           (d[2][0], d[2][1], d[2][2]), hint, position)


_SAMPLE_FIELDS = tuple(field.name for field in fields(ReferenceSample))
_VECTOR_FIELDS = ('position', 'velocity', 'acceleration')


def stack_samples(samples: Sequence[ReferenceSample]) -> ReferenceSample:
    """Return one sample whose fields are arrays over ``samples`` (lanes), for ``LANES``."""
    columns: dict[str, Any] = {}
    for name in _SAMPLE_FIELDS:
        values = [getattr(sample, name) for sample in samples]
        columns[name] = (tuple(np.array(values, dtype=float).T) if name in _VECTOR_FIELDS
                         else np.array(values, dtype=float))
    return ReferenceSample(**columns)


def full_samples(lanes: ReferenceSample, count: int) -> ReferenceSample:
    """Return a sample of ``count`` lanes whose every field is an array (constants spread)."""
    values: dict[str, Any] = {}
    for name in _SAMPLE_FIELDS:
        value = getattr(lanes, name)
        values[name] = (tuple(np.broadcast_to(np.asarray(c, dtype=float), (count,)).copy()
                              for c in value) if name in _VECTOR_FIELDS
                        else np.broadcast_to(np.asarray(value, dtype=float), (count,)).copy())
    return ReferenceSample(**values)


def take_samples(lanes: ReferenceSample, index: np.ndarray) -> ReferenceSample:
    """Return the lanes ``index`` of a sample of full lanes (:func:`full_samples`)."""
    values: dict[str, Any] = {}
    for name in _SAMPLE_FIELDS:
        value = getattr(lanes, name)
        values[name] = (tuple(c[index] for c in value) if name in _VECTOR_FIELDS
                        else value[index])
    return ReferenceSample(**values)


def concatenate_samples(blocks: Sequence[ReferenceSample]) -> ReferenceSample:
    """Return one sample of lanes holding the full lanes of ``blocks`` in order."""
    values: dict[str, Any] = {}
    for name in _SAMPLE_FIELDS:
        parts = [getattr(block, name) for block in blocks]
        values[name] = (tuple(np.concatenate(c) for c in zip(*parts, strict=True))
                        if name in _VECTOR_FIELDS else np.concatenate(parts))
    return ReferenceSample(**values)


def unstack_samples(lanes: ReferenceSample, count: int) -> list[ReferenceSample]:
    """Return the ``count`` samples of a sample of lanes (a scalar field is every lane's)."""
    columns = []
    for name in _SAMPLE_FIELDS:
        value = getattr(lanes, name)
        if name in _VECTOR_FIELDS:
            columns.append(list(zip(*(np.broadcast_to(c, (count,)).tolist() for c in value),
                                    strict=True)))
        else:
            columns.append(np.broadcast_to(value, (count,)).tolist())
    return list(map(ReferenceSample, *columns))


def extrapolate(sample: ReferenceSample, dt: float, xp: Any = SCALAR) -> ReferenceSample:
    """
    Return ``sample`` advanced by ``dt`` [s] with a second-order Taylor step.

    For a node that pairs an odometry stamp with the newest reference, which may be a
    control step older: the position error is ``|jerk| dt^3 / 6``, 3e-8 m for the seed's
    helix at dt = 0.01 s. ``xp``: floats, or a sample and steps of lanes
    (:mod:`larc_common.lanes`); a lane with ``dt == 0`` keeps its sample.
    """
    kept = dt == 0.0
    if xp.all(kept):
        return sample
    half = 0.5 * dt * dt
    p, v, a = sample.position, sample.velocity, sample.acceleration
    advanced = ReferenceSample(
        t=sample.t + dt,
        position=(p[0] + v[0] * dt + a[0] * half, p[1] + v[1] * dt + a[1] * half,
                  p[2] + v[2] * dt + a[2] * half),
        velocity=(v[0] + a[0] * dt, v[1] + a[1] * dt, v[2] + a[2] * dt),
        acceleration=a, speed=sample.speed + sample.speed_rate * dt,
        speed_rate=sample.speed_rate,
        theta_d=sample.theta_d + sample.theta_d_rate * dt + sample.theta_d_accel * half,
        psi_d=sample.psi_d + sample.psi_d_rate * dt + sample.psi_d_accel * half,
        theta_d_rate=sample.theta_d_rate + sample.theta_d_accel * dt,
        psi_d_rate=sample.psi_d_rate + sample.psi_d_accel * dt,
        theta_d_accel=sample.theta_d_accel, psi_d_accel=sample.psi_d_accel)
    if not xp.any(kept):
        return advanced
    return select_samples(kept, sample, advanced, xp)


def select_samples(condition: Any, if_true: ReferenceSample, if_false: ReferenceSample,
                   xp: Any) -> ReferenceSample:
    """Return ``if_true`` in the lanes where ``condition`` holds, else ``if_false``."""
    values: dict[str, Any] = {}
    for name in _SAMPLE_FIELDS:
        a, b = getattr(if_true, name), getattr(if_false, name)
        values[name] = (tuple(xp.where(condition, x, y) for x, y in zip(a, b, strict=True))
                        if name in _VECTOR_FIELDS else xp.where(condition, a, b))
    return ReferenceSample(**values)


def reference_for(t: float, stamp: float, sample: ReferenceSample,
                  max_age: float) -> ReferenceSample | None:
    """
    Return the reference for an odometry stamped ``t`` [s], from the newest one.

    ``sample`` was published at ``stamp`` [s]; it is advanced to ``t``
    (:func:`extrapolate`), or None is returned when it is more than ``max_age`` [s] away,
    where guidance holds its setpoints back. Used by the guidance node and by the learner,
    so both pair odometry and reference the same way.
    """
    age = t - stamp
    if abs(age) > max_age:
        return None
    return extrapolate(sample, age)


class KeptReferences:
    """
    The newest references by stamp, for guidance to pair each odometry with its own.

    The trajectory publisher on sim time sends each reference a step ahead, so the newest
    is often the next step's; :meth:`for_stamp` returns the newest stamped at or before an
    odometry, as the learner pairs a bag's.

    Parameters
    ----------
    size
        References kept, newest last: this step's and the next, and more for odometry a
        little late on the wall clock.

    """

    def __init__(self, size: int = 4) -> None:
        self._kept: deque[tuple[int, float, ReferenceSample]] = deque(maxlen=size)

    def __bool__(self) -> bool:
        """Return whether any reference is kept."""
        return bool(self._kept)

    def add(self, stamp_ns: int, stamp: float, sample: ReferenceSample) -> None:
        """Keep ``sample`` stamped ``stamp_ns`` [ns] (``stamp`` [s]); drop what it replaces."""
        kept = self._kept
        if kept and stamp_ns == kept[-1][0]:
            kept.pop()  # sent again: the last one counts
        elif kept and stamp_ns < kept[-1][0]:
            kept.clear()  # time went back (a restarted publisher): only the new one counts
        kept.append((stamp_ns, stamp, sample))

    def for_stamp(self, stamp_ns: int) -> tuple[float, ReferenceSample]:
        """Return ``(stamp [s], sample)`` newest at or before ``stamp_ns``, else the oldest."""
        kept = self._kept
        for entry in reversed(kept):
            if entry[0] <= stamp_ns:
                return entry[1], entry[2]
        return kept[0][1], kept[0][2]
