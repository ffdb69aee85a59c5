"""
ARC, RC and PID in closed loop with the simulator's plant, 30 % model error.

Velocity command: u_d = 1.35 + 0.15 sin(0.4 t) m/s around the helix cruise, q_d =
0.08 cos(0.5 t) and r_d = 0.14 + 0.1 sin(0.3 t) rad/s, with its derivative as feedforward;
errors measured after 20 s. The nominal model has couplings 30 % high and damping 30 % low.
"""

import math

from larc_dynamics_ctrl.controller import WARN
from larc_dynamics_ctrl.laws import RobustSettings
import pytest

pytestmark = pytest.mark.slow  # closed-loop runs of many seconds


def test_arc_tracks_better_than_rc_with_a_30_percent_model_error(flights) -> None:
    # Without disturbance, RC's error is the model error over the feedback stiffness (see
    # below), while ARC identifies the model. Measured: ARC (0.0000, 0.0000, 0.0000),
    # RC (0.0112, 0.0029, 0.0087) m/s, rad/s RMS.
    arc, rc = flights['arc', False].rms(), flights['rc', False].rms()
    for channel in range(3):
        assert arc[channel] < 0.1 * rc[channel], (arc, rc)
    assert rc[0] > 0.005


def test_rc_error_is_the_model_error_over_the_feedback_stiffness(flights, sim) -> None:
    # Quasi-static balance in surge: the damping RC does not compensate, 0.3 (d_u u +
    # d_uu u^2) = 2.25 N at the top speed of the command, 1.5 m/s, is less than RC's fixed
    # bound h = h_max = 8 N, so it is held inside the boundary layer, where the robust term
    # is the linear gain h / delta: e = 2.25 / (K_D + h / delta) = 2.25 / 162.5 = 0.0138 m/s
    # at most. Measured: 0.0136 m/s.
    truth = sim.TRUTH
    residual = 0.3 * (truth.d_u * 1.5 + truth.d_uu * 1.5 ** 2)
    robust = RobustSettings()
    assert residual < robust.h_max[0]
    bound = residual / (robust.k_d[0] + robust.h_max[0] / robust.delta)
    worst = flights['rc', False].max_abs()[0]
    assert 0.8 * bound < worst <= bound


@pytest.mark.parametrize('kind', ['arc', 'rc', 'pid'])
def test_every_controller_stays_bounded_under_the_seed_disturbance(flights, kind) -> None:
    # ISS of the first-order channel m e_dot = -K e + d: |e| <= max|d| / K. The disturbance
    # alone gives |tau_du| / K_D = 2.0 / 2.5 = 0.8 m/s, 0.7 / 8 = 0.088 rad/s in pitch and
    # 0.7 / 7.5 = 0.093 rad/s in yaw; add the model error RC leaves (0.1 m/s, see above;
    # 0.3 c_q u w / K_D = 0.014 rad/s for the Munk moment at w, v = 0.1 m/s) and a factor
    # 1.5 for the coupling to the unactuated sway and heave, which makes the loops higher
    # than first order. Measured worst: 0.34 m/s, 0.10 and 0.10 rad/s (RC).
    flight = flights[kind, True]
    bounds = (1.5 * (0.8 + 0.1), 1.5 * (0.088 + 0.014), 1.5 * (0.093 + 0.014))
    worst = flight.max_abs()
    assert all(w < b for w, b in zip(worst, bounds, strict=True)), worst
    # Not growing: the last 35 s are no worse than the first 35 s after settling.
    early, late = flight.rms(20.0, 55.0), flight.rms(55.0, 90.0)
    assert all(b < 1.5 * a + 1e-4 for a, b in zip(early, late, strict=True)), (early, late)
    assert all(math.isfinite(x) for out in flight.outputs
               for x in (out.command.tau1, out.command.tau2, out.command.tau3))


def test_arc_beats_rc_under_the_seed_disturbance_where_their_bounds_match(flights) -> None:
    # The RLS with a 0.5 s memory cannot find the physical coefficients while the seed's
    # disturbance acts (its estimates sit on their bounds), but the P-weighted projection
    # keeps them consistent and the compensation still takes part of the load: in pitch and
    # yaw, where ARC's h_hat reaches RC's bound, ARC wins. In surge RC holds its fixed
    # bound h_max = 8 N, four times the h_hat ARC starts from, and the stiffer boundary
    # layer (K_D + h / delta = 162.5 N s/m) beats ARC's adaptation there. Measured: ARC
    # (0.0196, 0.038, 0.033), RC (0.0131, 0.043, 0.041).
    arc, rc = flights['arc', True].rms(), flights['rc', True].rms()
    assert arc[1] < rc[1] and arc[2] < rc[2], (arc, rc)
    assert rc[0] < arc[0], (arc, rc)


def test_pid_integral_action_removes_the_steady_error(flights) -> None:
    # No model at all: without disturbance the integrators take the cruise thrust and the
    # damping moments; only the ramp-like command leaves an error, K_I-limited in surge.
    pid = flights['pid', False].rms()
    assert pid[0] < 0.1 and pid[1] < 0.001 and pid[2] < 0.001


def test_commands_stay_within_the_actuator_limits_in_flight(flights, sim) -> None:
    limits = sim.KNOWN.tau_max
    for flight in flights.values():
        for out in flight.outputs:
            c = out.command
            assert abs(c.tau1) <= limits[0] and abs(c.tau2) <= limits[1]
            assert abs(c.tau3) <= limits[2]
            assert out.active and (out.level == WARN) == any(out.saturated)
