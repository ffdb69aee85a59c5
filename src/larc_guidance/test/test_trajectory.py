"""Net-cage trajectories against the seed's equations, analytic derivatives against numbers."""

import math
from pathlib import Path

from larc_common.kinematics import frame_from_ned_rows
from larc_guidance.trajectory import NetCageSpiral, TrajectoryError, WaypointRoute
import numpy as np
import pytest

SEED = NetCageSpiral()


def seed_position(t: float) -> tuple[float, float, float]:
    """Seed eqs. (21)-(22) as printed."""
    if t <= 150.0:
        return ((9.7 / 150.0 * t) * math.cos(0.04 * math.pi * t),
                (9.7 / 150.0 * t) * math.sin(0.04 * math.pi * t), 0.15)
    angle = 6.0 * math.pi + 2.0 / 45.0 * math.pi * (t - 150.0)
    return (9.7 * math.cos(angle), 9.7 * math.sin(angle), 0.15 + 19.55 * (t - 150.0) / 450.0)


@pytest.mark.parametrize('t', [0.0, 0.01, 37.5, 99.99, 150.0, 150.01, 321.0, 599.99, 600.0])
def test_positions_match_eqs_21_and_22(t: float) -> None:
    assert SEED.sample(t).position == pytest.approx(seed_position(t), abs=1e-12)


def test_position_is_continuous_at_the_stage_switch() -> None:
    before, after = SEED.sample(150.0).position, SEED.sample(150.0 + 1e-9).position
    assert np.linalg.norm(np.subtract(before, after)) < 1e-8
    assert SEED.duration == 600.0


def _central(f, t: float, h: float = 1e-4) -> np.ndarray:
    return (np.asarray(f(t + h)) - np.asarray(f(t - h))) / (2.0 * h)


@pytest.mark.parametrize('t', [3.0, 75.0, 149.0, 151.0, 300.0, 598.0])
def test_analytic_derivatives_agree_with_central_differences(t: float) -> None:
    s = SEED.sample(t)
    # Central differences have O(h^2) truncation and O(eps/h) rounding error: ~1e-7 here.
    assert s.velocity == pytest.approx(_central(lambda x: SEED.sample(x).position, t),
                                       abs=1e-6)
    assert s.acceleration == pytest.approx(_central(lambda x: SEED.sample(x).velocity, t),
                                           abs=1e-6)
    rates = _central(lambda x: (SEED.sample(x).theta_d, SEED.sample(x).psi_d,
                                SEED.sample(x).speed), t)
    assert (s.theta_d_rate, s.psi_d_rate, s.speed_rate) == pytest.approx(rates, abs=1e-6)
    accels = _central(lambda x: (SEED.sample(x).theta_d_rate, SEED.sample(x).psi_d_rate), t)
    assert (s.theta_d_accel, s.psi_d_accel) == pytest.approx(accels, abs=1e-6)


def test_helix_speed_and_angles_are_the_closed_form_values() -> None:
    s = SEED.sample(400.0)
    horizontal, climb = 9.7 * 2.0 * math.pi / 45.0, 19.55 / 450.0
    assert s.speed == pytest.approx(math.hypot(horizontal, climb), rel=1e-12)
    assert s.theta_d == pytest.approx(-math.atan(climb / horizontal), rel=1e-12)  # nose down
    assert s.psi_d_rate == pytest.approx(2.0 * math.pi / 45.0, rel=1e-12)
    assert s.theta_d_rate == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize('t', [0.0, 12.3, 150.0, 444.4])
def test_frenet_frame_is_orthonormal_with_the_velocity_as_tangent(t: float) -> None:
    s = SEED.sample(t)
    rotation = np.array(frame_from_ned_rows(s.theta_d, s.psi_d))
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    np.testing.assert_allclose(rotation[0], np.array(s.velocity) / s.speed, atol=1e-14)


def test_path_yaw_is_continuous_over_all_turns() -> None:
    times = np.arange(0.0, 600.0 + 1e-9, 0.01)
    psi = np.array([SEED.sample(float(t)).psi_d for t in times])
    steps = np.abs(np.diff(psi))
    # The only step is the seed's 3 degree kink where the radial velocity stops at 150 s.
    assert steps.max() < 0.06
    assert np.count_nonzero(steps > 0.01) == 1
    # Total turn: the polar angle turns 6 pi + 20 pi; the tangent starts radial (psi = 0)
    # and ends tangential (polar angle + pi/2).
    assert psi[-1] - psi[0] == pytest.approx(26.0 * math.pi + 0.5 * math.pi, abs=1e-9)


def test_another_cage_is_a_parameter_change_with_its_own_identity() -> None:
    big = NetCageSpiral(cage_radius=15.0, depth_span=30.0)
    assert big.sample(big.duration).position[2] == pytest.approx(30.15)
    assert math.hypot(*big.sample(200.0).position[:2]) == pytest.approx(15.0)
    assert big.trajectory_id != SEED.trajectory_id
    assert NetCageSpiral().trajectory_id == SEED.trajectory_id
    with pytest.raises(TrajectoryError, match='cage_radius'):
        NetCageSpiral(cage_radius=-1.0)
    with pytest.raises(TrajectoryError, match='outside the route'):
        SEED.sample(600.5)


def _write_route(path: Path, rows) -> Path:
    path.write_text('t,x,y,z\n' + '\n'.join(','.join(repr(float(v)) for v in r) for r in rows))
    return path


def test_csv_route_through_two_turns_end_to_end(tmp_path: Path) -> None:
    # Waypoints every 2 s on a circle of radius 5 m at 0.2 rad/s: two full turns in 62.8 s.
    times = np.arange(0.0, 64.0, 2.0)
    rows = [(t, 5.0 * math.sin(0.2 * t), 5.0 - 5.0 * math.cos(0.2 * t), 3.0) for t in times]
    route = WaypointRoute.from_csv(_write_route(tmp_path / 'route.csv', rows))
    assert route.duration == times[-1]
    for t, x, y, z in rows:
        assert route.sample(t).position == pytest.approx((x, y, z), abs=1e-12)  # interpolates
    # Inside, the spline follows the circle: speed 1 m/s, path yaw = 0.2 t unwrapped.
    for t in (10.3, 31.0, 50.5):
        s = route.sample(t)
        assert s.speed == pytest.approx(1.0, abs=2e-3)
        assert s.psi_d == pytest.approx(0.2 * t, abs=2e-3)
        assert s.psi_d_rate == pytest.approx(0.2, abs=5e-3)
    psi = [route.sample(float(t)).psi_d for t in np.arange(0.0, times[-1], 0.05)]
    assert np.max(np.abs(np.diff(psi))) < 0.05
    smoothed = WaypointRoute.from_csv(tmp_path / 'route.csv', smoothing=1.0)
    assert smoothed.trajectory_id != route.trajectory_id


@pytest.mark.parametrize('text, message', [
    ('time,x,y,z\n0,0,0,0\n', 'header t,x,y,z'),
    ('t,x,y,z\n0,0,0,0\n1,1,0,0\n2,2,0,0\n', 'at least 4 waypoints'),
    ('t,x,y,z\n0,0,0,0\n1,1,0,0\n1,2,0,0\n3,3,0,0\n', 'increase strictly; waypoint 3 has t = 1.0'),
    ('t,x,y,z\n1,0,0,0\n2,1,0,0\n3,2,0,0\n4,3,0,0\n', 'must be 0'),
    ('t,x,y,z\n0,0,0,0\n1,1,0\n', 'four numbers'),
    ('t,x,y,z\n0,0,0,0\n1,0,0,1\n2,0,0,2\n3,0,0,3\n', 'no horizontal motion|stops moving'),
])
def test_bad_route_files_are_refused(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / 'route.csv'
    path.write_text(text)
    with pytest.raises(TrajectoryError, match=message):
        WaypointRoute.from_csv(path)
    with pytest.raises(TrajectoryError, match='cannot read'):
        WaypointRoute.from_csv(tmp_path / 'missing.csv')


def test_kept_references_pair_an_odometry_with_the_newest_at_or_before_its_stamp() -> None:
    from larc_guidance.trajectory import KeptReferences

    kept = KeptReferences(size=3)
    assert not kept
    step = 10_000_000
    for k in range(5):  # 0.00 ... 0.04 s: the last three are kept
        kept.add(k * step, k * 0.01, SEED.sample(k * 0.01))
    assert kept.for_stamp(3 * step) == (0.03, SEED.sample(0.03))  # exact, the next one kept
    assert kept.for_stamp(3 * step + 5) == (0.03, SEED.sample(0.03))
    assert kept.for_stamp(0) == (0.02, SEED.sample(0.02))  # older than all: the oldest
    kept.add(4 * step, 0.04, SEED.sample(0.5))  # sent again: the last one counts
    assert kept.for_stamp(4 * step)[1] == SEED.sample(0.5)
    kept.add(step, 0.01, SEED.sample(0.01))  # time went back: only the new one
    assert kept.for_stamp(4 * step) == (0.01, SEED.sample(0.01))
