"""FFC-LOS guidance: errors, LOS angles and commands by hand, and closed-loop kinematics."""

import math

from larc_common.kinematics import frame_from_ned_rows
from larc_common.state import VehicleState
from larc_guidance.ffc_los import (
    attitude_errors,
    FfcLosGuidance,
    GuidanceGains,
    serret_frenet_error,
)
from larc_guidance.profile import FeedforwardProfile, ProfileError, ProfileMetadata
from larc_guidance.trajectory import NetCageSpiral, ReferenceSample
import numpy as np
import pytest

SEED = NetCageSpiral()
GAINS = GuidanceGains()


def straight_north(t: float, speed: float = 1.0) -> ReferenceSample:
    return ReferenceSample(t=t, position=(speed * t, 0.0, 5.0), velocity=(speed, 0.0, 0.0),
                           acceleration=(0.0, 0.0, 0.0), speed=speed, speed_rate=0.0,
                           theta_d=0.0, psi_d=0.0, theta_d_rate=0.0, psi_d_rate=0.0,
                           theta_d_accel=0.0, psi_d_accel=0.0)


def test_errors_of_known_offsets_along_the_frenet_axes() -> None:
    reference = SEED.sample(400.0)  # on the descending helix
    rows = frame_from_ned_rows(reference.theta_d, reference.psi_d)
    tangent, normal, binormal = (np.array(r) for r in rows)
    position = np.array(reference.position) + 0.3 * tangent - 1.2 * normal + 0.7 * binormal
    assert serret_frenet_error(tuple(position), reference) == pytest.approx(
        (0.3, -1.2, 0.7), abs=1e-12)
    # The helix turns with growing psi, to starboard (clockwise seen from above in NED), so
    # the cage centre is to starboard: a vehicle outside the wall has a negative cross error.
    outward = np.array([reference.position[0], reference.position[1], 0.0])
    outside = np.array(reference.position) + 0.5 * outward / np.linalg.norm(outward)
    assert serret_frenet_error(tuple(outside), reference)[1] == pytest.approx(-0.5)


def test_attitude_errors_are_the_velocity_direction_against_the_path_angles() -> None:
    reference = SEED.sample(599.0)  # psi_d is many turns up: about 26 pi
    psi = reference.psi_d - 26.0 * math.pi + 0.1
    # Level flight along the heading: the course error is the heading error, wrapped.
    theta_e, psi_e = attitude_errors((0.0, 0.0, 0.0, 0.01, psi), (1.3, 0.0, 0.0, 0.0, 0.0),
                                     reference)
    # (exactly, azimuth and elevation in the path frame: equal to first order in the angles)
    assert psi_e == pytest.approx(0.1, abs=1e-3)
    assert theta_e == pytest.approx(0.01 - reference.theta_d, abs=1e-3)
    # Crabbing: the nose 0.1 rad off the path, the sideslip v = u tan(-0.1) brings the
    # course back onto it, and the vehicle sinks at w = u tan(0.05) with the nose level:
    # psi_e = 0, theta_e = -0.05 - theta_d.
    u = 1.3
    theta_e, psi_e = attitude_errors((0.0, 0.0, 0.0, 0.0, psi),
                                     (u, -u * math.tan(0.1), u * math.tan(0.05), 0.0, 0.0),
                                     reference)
    assert psi_e == pytest.approx(0.0, abs=1e-12)
    assert theta_e == pytest.approx(-math.atan(math.tan(0.05) * math.cos(0.1))
                                    - reference.theta_d, abs=1e-3)
    # Too slow for a course: heading and pitch errors stand in.
    assert attitude_errors((0.0, 0.0, 0.0, 0.0, psi), (0.05, 0.1, 0.0, 0.0, 0.0),
                           reference)[1] == pytest.approx(0.1)


def test_los_angles_and_commands_match_the_hand_computation() -> None:
    # Straight path north at 1 m/s; the vehicle is 0.1 m to starboard, 0.1 m below and
    # 0.2 m ahead, heading north level at 1 m/s (commands stay inside their limits).
    g = GAINS
    state = VehicleState(t=0.0, eta=(0.2, 0.1, 5.1, 0.0, 0.0), nu=(1.0, 0.0, 0.0, 0.0, 0.0))
    command, out = FfcLosGuidance(g, 'x').raw_command(state, straight_north(0.0))
    psi_los, theta_los = math.atan(-0.1 / 2.0), math.atan(0.1 / 2.0)
    assert (out.psi_los, out.theta_los) == pytest.approx((psi_los, theta_los))
    # The velocity points along the path: psi_rel = theta_rel = 0 and e' = (0, 0, 0).
    u_d = (1.0 - 0.6 * 0.2) / (math.cos(psi_los) * math.cos(theta_los))
    q_d = -g.k_theta * (0.0 - theta_los) + 1.0 * 0.1
    r_d = -g.k_psi * (0.0 - psi_los) - 0.6 * 0.1
    assert abs(q_d) < g.q_max and abs(r_d) < g.r_max
    assert command == pytest.approx((u_d, q_d, r_d))
    assert q_d > 0.0 and r_d < 0.0  # below and to starboard: pitch up, turn to port
    assert out.path_error == pytest.approx((0.2, 0.1, 0.1))
    # Far off, the commands saturate at the rate limits.
    far = VehicleState(t=0.0, eta=(0.0, 5.0, 8.0, 0.0, 0.0), nu=(1.0, 0.0, 0.0, 0.0, 0.0))
    command, _ = FfcLosGuidance(g, 'x').raw_command(far, straight_north(0.0))
    assert command[1:] == (g.q_max, -g.r_max)


def test_los_rates_come_from_the_error_kinematics() -> None:
    # Heading 0.05 rad to starboard of a straight path: y'_e grows at U sin(0.05), so
    # psi_los' = -Delta y'_e' / (Delta^2 + y'_e^2) enters r_d.
    state = VehicleState(t=0.0, eta=(0.0, 0.0, 5.0, 0.0, 0.05), nu=(1.0, 0.0, 0.0, 0.0, 0.0))
    command, _ = FfcLosGuidance(GAINS, 'x').raw_command(state, straight_north(0.0))
    psi_los_rate = -2.0 * math.sin(0.05) / 4.0
    assert abs(command[2]) < GAINS.r_max
    assert command[2] == pytest.approx(psi_los_rate - GAINS.k_psi * 0.05)


def _fly(guidance: FfcLosGuidance, trajectory, seconds: float, start_offset=(0.0, 0.0, 0.0),
         yaw_rate_bias: float = 0.0, dt: float = 0.02):
    """Ideal kinematic vehicle: body rates and surge follow the setpoint, v = w = 0."""
    reference = trajectory.sample(0.0)
    x, y, z = np.add(reference.position, start_offset)
    theta, psi = reference.theta_d, reference.psi_d
    u = reference.speed
    errors = []
    t = 0.0
    for _ in range(round(seconds / dt)):
        reference = trajectory.sample(t)
        out = guidance.step(VehicleState(t=t, eta=(x, y, z, theta, psi),
                                         nu=(u, 0.0, 0.0, 0.0, 0.0)), reference)
        errors.append((t, *out.path_error))
        u, q, r = out.u_d, out.q_d, out.r_d + yaw_rate_bias
        x += dt * math.cos(psi) * math.cos(theta) * u
        y += dt * math.sin(psi) * math.cos(theta) * u
        z += dt * -math.sin(theta) * u
        theta += dt * q
        psi += dt * r / math.cos(theta)
        t += dt
    return np.array(errors)


def test_kinematic_closed_loop_converges_onto_the_seed_route() -> None:
    errors = _fly(FfcLosGuidance(GAINS, SEED.trajectory_id), SEED, 300.0,
                  start_offset=(-3.0, 2.0, 1.0))
    t = errors[:, 0]
    # From 3 m behind, 2 m to starboard and 1 m below: within 5 mm after 50 s, the residue
    # of the command filter's lag and of the coarse Euler steps of this test vehicle. The
    # seed route's velocity jumps at 150 s; the transient stays below 5 cm and dies out.
    steady = ((t > 50.0) & (t < 150.0)) | (t > 165.0)
    assert np.max(np.abs(errors[steady, 1:])) < 0.005
    assert np.max(np.abs(errors[(t >= 150.0) & (t <= 165.0), 1:])) < 0.05


def test_seed_steering_without_turn_feedforward_leaves_a_cross_track_bias() -> None:
    # The completed law removes the steady cross-track error of the helix; the seed's
    # literal r_d = -k_y y'_e - k_psi psi_e (no psi_d' term) keeps one of several cm.
    class Literal(FfcLosGuidance):
        def raw_command(self, state, reference):
            command, out = super().raw_command(state, reference)
            r = -GAINS.k_y * out.path_error[1] - GAINS.k_psi * out.psi_e
            return (command[0], command[1], r), out

    ours = _fly(FfcLosGuidance(GAINS, SEED.trajectory_id), SEED, 400.0)
    literal = _fly(Literal(GAINS, SEED.trajectory_id), SEED, 400.0)
    window = ours[:, 0] > 300.0
    assert np.max(np.abs(ours[window, 2])) < 0.005
    assert np.mean(np.abs(literal[window, 2])) > 0.05


def _profile(errors: np.ndarray, gain: float, trajectory_id: str) -> FeedforwardProfile:
    return FeedforwardProfile(errors[:, 0], gain * errors[:, 1:],
                              ProfileMetadata(iteration=1, trajectory_id=trajectory_id,
                                              learning_gain=gain))


def test_feedforward_sign_makes_learning_reduce_the_error() -> None:
    # A yaw-rate bias (an unmodelled moment) leaves a repeatable cross-track error. One
    # update of eq. (4) with Q = 1, eta_1 = L_s e_0, must shrink it by the factor (1 - L_s).
    trajectory = SEED
    first = _fly(FfcLosGuidance(GAINS, trajectory.trajectory_id), trajectory, 200.0,
                 yaw_rate_bias=0.1)
    profile = _profile(first, 0.35, trajectory.trajectory_id)
    second = _fly(FfcLosGuidance(GAINS, trajectory.trajectory_id, profile), trajectory, 200.0,
                  yaw_rate_bias=0.1)
    window = first[:, 0] > 100.0
    before = np.mean(np.abs(first[window, 2]))
    after = np.mean(np.abs(second[window, 2]))
    assert before > 0.01
    assert after / before == pytest.approx(0.65, abs=0.03)


def test_profile_for_another_trajectory_is_refused() -> None:
    profile = FeedforwardProfile(np.array([0.0, 1.0]), np.zeros((2, 3)),
                                 ProfileMetadata(iteration=1, trajectory_id='other'))
    with pytest.raises(ProfileError, match='learned on trajectory other'):
        FfcLosGuidance(GAINS, SEED.trajectory_id, profile)


def test_command_filter_output_and_derivative_are_consistent() -> None:
    # The published acceleration is the exact derivative of the published setpoint:
    # integrating it reproduces the setpoint.
    guidance = FfcLosGuidance(GAINS, 'x')
    dt, integrated, previous = 0.01, None, None
    state = VehicleState(t=0.0, eta=(0.0, 1.0, 5.0, 0.0, 0.0), nu=(1.0, 0.0, 0.0, 0.0, 0.0))
    for k in range(200):
        s = VehicleState(t=k * dt, eta=state.eta, nu=state.nu)
        out = guidance.step(s, straight_north(k * dt))
        if previous is None:
            integrated = out.r_d
        else:
            integrated += 0.5 * dt * (previous.dr_d + out.dr_d)
        previous = out
    assert integrated == pytest.approx(previous.r_d, abs=2e-4)
    raw, _ = guidance.raw_command(state, straight_north(0.0))
    assert previous.r_d == pytest.approx(raw[2], abs=1e-6)  # settled on the raw command


def test_invalid_gains_are_refused() -> None:
    with pytest.raises(ValueError, match='lookahead_y'):
        GuidanceGains(lookahead_y=0.0)
    with pytest.raises(ValueError, match='k_x'):
        GuidanceGains(k_x=-1.0)


def test_a_csv_route_is_flown_end_to_end(tmp_path) -> None:
    # A user route through timed waypoints: an S-bend at 1 m/s, smoothed by the spline,
    # flown by the kinematic vehicle under FFC-LOS from a 1 m offset.
    from larc_guidance.trajectory import WaypointRoute

    times = [5.0 * k for k in range(25)]
    rows = ['t,x,y,z'] + [f'{t!r},{t!r},{8.0 * math.sin(t / 20.0)!r},{2.0 + 0.01 * t!r}'
                          for t in times]
    path = tmp_path / 'route.csv'
    path.write_text('\n'.join(rows) + '\n')
    route = WaypointRoute.from_csv(path)
    errors = _fly(FfcLosGuidance(GAINS, route.trajectory_id), route, 120.0,
                  start_offset=(0.0, 1.0, 0.5))
    late = errors[errors[:, 0] > 40.0]
    assert np.max(np.abs(late[:, 1:])) < 0.02
