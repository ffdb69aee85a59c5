"""
Parameters of the trajectory publisher and of FFC-LOS guidance.

Both nodes share the ``trajectory.*`` parameters (in the ``/**`` section of
``config/larc_guidance.yaml``), so they fly the same route and agree on its identity. The
gains and why they have their values: doc/guidance.md, section 1. The route's kind and
geometry have no default: a file without them does not fly the seed's 9.7 m cage.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, fields
from typing import Any

from larc_common.params import ParameterError, ParamSpec, ParamValue, required
from larc_guidance.ffc_los import GuidanceGains
from larc_guidance.trajectory import NetCageSpiral, Trajectory, TrajectoryError, WaypointRoute

PUBLISHER_NODE = 'trajectory_publisher'
GUIDANCE_NODE = 'ffc_los_guidance'
KINDS = ('net_cage_spiral', 'waypoints')

_SPIRAL_DOC = {
    'cage_radius': ('cage (and helix) radius R [m]', 1e-3, 1e4),
    'spiral_duration': ('duration T1 of the bottom spiral, stage I [s]', 1e-3, 1e6),
    'spiral_turn_rate': ('polar turn rate omega1 of the bottom spiral [rad/s]', -10.0, 10.0),
    'helix_duration': ('duration T2 of the wall helix, stage II [s]', 1e-3, 1e6),
    'helix_turn_rate': ('turn rate omega2 of the wall helix [rad/s]', -10.0, 10.0),
    'start_depth': ('depth z0 of the bottom spiral [m, NED]', -1e4, 1e4),
    'depth_span': ('depth change of the helix over T2 [m, positive = deeper]', -1e4, 1e4),
}

TRAJECTORY_SCHEMA: tuple[ParamSpec, ...] = (
    required('trajectory.kind', 'string',
             'net_cage_spiral (seed eqs. (21)-(22)) or waypoints (a CSV route)'),
    *(required(f'trajectory.{f.name}', 'double', *_SPIRAL_DOC[f.name],
               when=('trajectory.kind', 'net_cage_spiral'))
      for f in fields(NetCageSpiral)),
    required('trajectory.waypoints_file', 'string',
             'CSV route t,x,y,z [s, m NED] when kind is waypoints',
             when=('trajectory.kind', 'waypoints')),
    ParamSpec('trajectory.smoothing', 0.0,
              'spline smoothing of the waypoints, 0 = interpolate [s^3]', 0.0, 1e9),
)

PUBLISHER_SCHEMA: tuple[ParamSpec, ...] = (
    *TRAJECTORY_SCHEMA,
    ParamSpec('rate', 100.0, 'reference publication rate [Hz]', 0.1, 1000.0),
    ParamSpec('path_resolution', 1.0, 'trial time between poses of auv/path [s]', 1e-3, 1e3),
    ParamSpec('trial_start', -1.0,
              'ROS time at which trial time is 0 [s]; negative: at the first tick', -1.0, 1e12),
    ParamSpec('start_after_subscribers', 0,
              'with a negative trial_start: start at the first tick at which auv/reference '
              'has this many subscribers (guidance, recorder)', 0, 100),
    ParamSpec('exit_when_complete', False,
              'end the node when the route is complete (a launch then shuts down)'),
    ParamSpec('exit_after_readers', False,
              'with exit_when_complete: first wait, at most 3.5 s, until every reader has '
              'acknowledged the references, so that a lagging recorder gets the last ones; '
              'for lockstep, where the plant waits (on the wall clock it would fly on)'),
    ParamSpec('odometry_timeout', 0.0,
              'with a negative trial_start: also wait for the first auv/odometry (the vehicle '
              'driver), and end with an error after this long without it [s]; 0: do not wait',
              0.0, 3600.0),
)

_GAIN_DOC = {
    'k_x': ('along-track gain [1/s]', 0.0, 100.0),
    'k_y': ('cross-track gain [rad/(s m)]', 0.0, 100.0),
    'k_z': ('normal gain [rad/(s m)]', 0.0, 100.0),
    'k_theta': ('flight-path angle gain [1/s]', 0.0, 100.0),
    'k_psi': ('course angle gain [1/s]', 0.0, 100.0),
    'lookahead_y': ('LOS look-ahead Delta_y [m]', 1e-3, 1e3),
    'lookahead_z': ('LOS look-ahead Delta_z [m]', 1e-3, 1e3),
    'u_min': ('lowest surge setpoint [m/s]', 0.0, 10.0),
    'u_max': ('highest surge setpoint [m/s]', 1e-3, 10.0),
    'q_max': ('pitch rate setpoint limit [rad/s]', 1e-3, 10.0),
    'r_max': ('yaw rate setpoint limit [rad/s]', 1e-3, 10.0),
    'min_course_speed': ('speed below which heading replaces course [m/s]', 1e-3, 10.0),
    'filter_frequency': ('command filter natural frequency [rad/s]', 1e-2, 1e3),
}

GUIDANCE_SCHEMA: tuple[ParamSpec, ...] = (
    *TRAJECTORY_SCHEMA,
    *(ParamSpec(f'gains.{name}', float(value), *_GAIN_DOC[name])
      for name, value in asdict(GuidanceGains()).items()),
    ParamSpec('profile', '', 'ILC feedforward profile file; empty: no feedforward'),
    ParamSpec('max_reference_age', 0.2,
              'newest reference older than this (ROS time) stops guidance [s]; 0.0 pairs '
              'each odometry with the reference of its own stamp only (lockstep)', 0.0, 10.0),
)


def build_trajectory(values: Mapping[str, ParamValue]) -> Trajectory:
    """
    Return the trajectory the ``trajectory.*`` parameters describe.

    Raises
    ------
    ParameterError
        For an unknown kind, a missing waypoints file, or an invalid geometry.

    """
    v: Mapping[str, Any] = values
    kind = v['trajectory.kind']
    try:
        if kind == 'net_cage_spiral':
            return NetCageSpiral(**{f.name: v[f'trajectory.{f.name}']
                                    for f in fields(NetCageSpiral)})
        if kind == 'waypoints':
            if not v['trajectory.waypoints_file']:
                raise ParameterError('trajectory.kind is waypoints but '
                                     'trajectory.waypoints_file is empty; give the CSV route')
            return WaypointRoute.from_csv(v['trajectory.waypoints_file'],
                                          smoothing=v['trajectory.smoothing'])
    except TrajectoryError as exc:
        raise ParameterError(str(exc)) from exc
    raise ParameterError(f'trajectory.kind {kind!r} is unknown; use one of {KINDS}')


def build_gains(values: Mapping[str, ParamValue]) -> GuidanceGains:
    """Return the guidance gains of the ``gains.*`` parameters."""
    try:
        return GuidanceGains(**{f.name: values[f'gains.{f.name}']  # type: ignore[arg-type]
                                for f in fields(GuidanceGains)})
    except ValueError as exc:
        raise ParameterError(str(exc)) from exc
