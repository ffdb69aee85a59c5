"""Safety logic of the controller core: stale and invalid inputs, saturation, time jumps."""

import math

from larc_common.state import VehicleState
from larc_dynamics_ctrl.controller import (
    Decimator,
    DiagnosticThrottle,
    DynamicController,
    ERROR,
    OK,
    WARN,
)
import pytest

NU = (1.35, 0.0, 0.0, 0.05, 0.14)


def state(t: float, nu=NU, theta: float = 0.0) -> VehicleState:
    return VehicleState(t=t, eta=(0.0, 0.0, 5.0, theta, 0.0), nu=nu)


def feed(controller: DynamicController, t: float, *, nu=NU, setpoint=(1.35, 0.05, 0.14),
         acceleration=(0.0, 0.0, 0.0)):
    controller.set_odometry(state(t, nu))
    controller.set_velocity_setpoint(t, *setpoint)
    if acceleration is not None:
        controller.set_acceleration_setpoint(t, *acceleration)
    return controller.step(t)


def is_zero(output) -> bool:
    c = output.command
    return (c.tau1, c.tau2, c.tau3) == (0.0, 0.0, 0.0) and not output.active


@pytest.mark.parametrize('kind', ['arc', 'rc', 'pid'])
def test_no_command_before_odometry_and_setpoint(sim, kind: str) -> None:
    controller = sim.make_controller(kind)
    out = controller.step(0.0)
    assert is_zero(out) and out.level == WARN and 'waiting for odometry' in out.message
    controller.set_odometry(state(0.0))
    out = controller.step(0.0)
    assert is_zero(out) and 'waiting for the velocity setpoint' in out.message
    controller.set_velocity_setpoint(0.0, 1.5, 0.05, 0.14)
    controller.set_acceleration_setpoint(0.0, 0.0, 0.0, 0.0)
    out = controller.step(0.0)
    assert out.active and out.level == OK and out.command.tau1 > 0.0


@pytest.mark.parametrize('kind', ['arc', 'rc', 'pid'])
def test_stale_setpoint_gives_zero_wrench_then_control_resumes(sim, kind: str) -> None:
    controller = sim.make_controller(kind)
    for k in range(100):
        out = feed(controller, 0.01 * k)
        assert out.active
    # Guidance stops; odometry keeps coming. Within 0.2 s the last setpoint still holds.
    t_last = 0.99
    for k in range(1, 60):
        t = t_last + 0.01 * k
        controller.set_odometry(state(t))
        out = controller.step(t)
        if k <= 20:
            assert out.active, t
        else:
            assert is_zero(out) and out.level == ERROR
            assert out.message == 'velocity setpoint stale: zero wrench'
    # Fresh setpoints: control resumes by itself.
    out = feed(controller, 1.6)
    assert out.active and out.level == OK


@pytest.mark.parametrize('kind', ['arc', 'rc', 'pid'])
def test_odometry_silence_is_caught_by_the_watchdog(sim, kind: str) -> None:
    controller = sim.make_controller(kind)
    for k in range(50):
        feed(controller, 0.01 * k)
    assert controller.watchdog(0.6) is None  # 0.11 s after the last step
    out = controller.watchdog(0.75)
    assert out is not None and is_zero(out) and out.level == ERROR
    assert out.message == 'odometry stale: zero wrench'
    out = feed(controller, 0.8)
    assert out.active


@pytest.mark.parametrize('kind', ['arc', 'rc', 'pid'])
def test_the_watchdog_never_answers_fresh_odometry_itself(sim, kind: str) -> None:
    # After an outage the first odometry and its velocity setpoint are in, the acceleration
    # not yet, when the watchdog's timer fires: the odometry-driven step must stay the only
    # command for that odometry (the watchdog used to run the law for it, without its
    # feedforward, and the step a second time).
    controller = sim.make_controller(kind)
    reference = sim.make_controller(kind)
    for k in range(50):
        feed(controller, 0.01 * k)
        feed(reference, 0.01 * k)
    assert is_zero(controller.watchdog(0.75)) and is_zero(reference.watchdog(0.75))
    # 0.21 s after the watchdog's last zero, the stack is back.
    controller.set_odometry(state(0.96))
    controller.set_velocity_setpoint(0.96, 1.35, 0.05, 0.14)
    assert controller.watchdog(0.96) is None
    assert controller.watchdog(1.0) is None  # nor later, while the inputs are fresh
    controller.set_acceleration_setpoint(0.96, 0.0, 0.0, 0.0)
    out = controller.step(0.96)
    expected = feed(reference, 0.96)  # the same history without the watchdog's calls
    assert out.active and out == expected
    # Stale again: the zero wrench.
    out = controller.watchdog(1.2)
    assert out is not None and is_zero(out) and out.message == 'odometry stale: zero wrench'


@pytest.mark.parametrize('kind', ['arc', 'rc', 'pid'])
@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_non_finite_inputs_give_zero_wrench_then_control_resumes(sim, kind: str,
                                                                 bad: float) -> None:
    controller = sim.make_controller(kind)
    for k in range(50):
        feed(controller, 0.01 * k)
    out = feed(controller, 0.5, nu=(1.35, 0.0, bad, 0.05, 0.14))
    assert is_zero(out) and out.level == ERROR and 'odometry carries NaN or inf' in out.message
    out = feed(controller, 0.51, setpoint=(1.35, bad, 0.14))
    assert is_zero(out) and 'velocity setpoint carries NaN or inf' in out.message
    out = feed(controller, 0.52)
    assert out.active and out.level == OK
    assert all(math.isfinite(x) for x in controller.estimates())
    # A broken acceleration setpoint only drops the feedforward.
    out = feed(controller, 0.53, acceleration=(bad, 0.0, 0.0))
    assert out.active and out.level == WARN and 'feedforward off' in out.message
    reference = sim.make_controller(kind)
    for k in range(50):
        feed(reference, 0.01 * k)
    assert math.isfinite(out.command.tau1)


def test_missing_acceleration_setpoint_runs_without_feedforward(sim) -> None:
    controller = sim.make_controller('rc')
    with_ff = sim.make_controller('rc')
    a = feed(controller, 0.0, acceleration=None)
    b = feed(with_ff, 0.0, acceleration=(0.5, 0.0, 0.0))
    assert a.active and a.level == WARN
    assert b.command.tau1 - a.command.tau1 == pytest.approx(sim.KNOWN.m11 * 0.5)


def test_gap_in_the_data_restarts_the_identifier_filters(sim) -> None:
    # A 0.5 s gap after which the state has changed must not reach the RLS as one huge
    # step: the filters restart at the first sample after the gap. Otherwise the filtered
    # derivative a (u - u_f) would see the 0.35 m/s jump: m11 a 0.35 = 16 N of error.
    controller = sim.make_controller('arc')
    for k in range(100):
        feed(controller, 0.01 * k)
    before = controller.estimates()
    assert controller.watchdog(1.25).active is False
    jumped = (1.0, 0.0, 0.0, 0.3, -0.2)
    assert feed(controller, 1.5, nu=jumped).active
    assert controller.estimates() == before
    feed(controller, 1.51, nu=jumped)
    # What remains is the filtered command of one step, (1 - c) tau1 = 0.095 tau1.
    surge, _, _ = controller.law.estimator.last_error
    assert abs(surge) < 1.0


def test_odometry_time_going_back_resets_the_controller(sim) -> None:
    controller = sim.make_controller('arc')
    for k in range(300):
        feed(controller, 0.01 * k, nu=(1.3 + 0.1 * math.sin(0.05 * k), 0.0, 0.0, 0.05, 0.14))
    assert controller.estimates()[:9] != sim.parameter_set().nominal
    # A message a little out of order is ignored; a restart of the clock resets.
    controller.set_odometry(state(2.95))
    assert controller.resets == 0
    out = feed(controller, 0.0)
    assert controller.resets == 1 and out.active
    assert controller.estimates()[:9] == sim.parameter_set().nominal


@pytest.mark.parametrize('kind', ['arc', 'rc', 'pid'])
def test_commands_never_exceed_the_limits_and_saturation_is_reported(sim, kind: str) -> None:
    controller = sim.make_controller(kind)
    limits = sim.KNOWN.tau_max
    seen = [False, False, False]
    for k in range(400):
        t = 0.01 * k
        # Setpoints far beyond what the vehicle can do, alternating in sign.
        sign = 1.0 if (k // 100) % 2 == 0 else -1.0
        out = feed(controller, t, setpoint=(1.35 + 3.0 * sign, 2.0 * sign, -2.0 * sign))
        c = out.command
        for i, value in enumerate((c.tau1, c.tau2, c.tau3)):
            assert abs(value) <= limits[i]
            if out.saturated[i]:
                seen[i] = True
                assert abs(value) == limits[i]
                assert f'tau{i + 1}' in out.message and out.level == WARN
    assert seen == [True, True, True]
    assert all(count > 0 for count in controller.saturation_counts)
    values = dict(controller.diagnostic_values(4.0))
    assert int(values['saturated_steps_tau2']) == controller.saturation_counts[1]


class _BrokenLaw:
    estimate_names = ()

    def reset(self) -> None:
        self.resets = getattr(self, 'resets', 0) + 1

    def restart(self) -> None:
        pass

    def compute(self, *args):
        return (math.nan, 0.0, 0.0)

    def applied(self, *args) -> None:
        raise AssertionError('a non-finite command must not be applied')

    def estimates(self):
        return ()


def test_a_law_producing_nan_is_reset_and_zero_wrench_commanded(sim) -> None:
    law = _BrokenLaw()
    controller = DynamicController(law, sim.KNOWN, controller_type='broken')
    out = feed(controller, 0.0)
    assert is_zero(out) and out.level == ERROR and 'non-finite' in out.message
    assert law.resets == 2  # once at construction, once now


def test_diagnostic_throttle_publishes_changes_at_once_and_repeats_each_period() -> None:
    throttle = DiagnosticThrottle(period=1.0)
    assert throttle.due(0.0, OK, 'controlling')
    assert not throttle.due(0.5, OK, 'controlling')
    assert throttle.due(0.51, ERROR, 'odometry stale: zero wrench')
    assert not throttle.due(0.6, ERROR, 'odometry stale: zero wrench')
    assert throttle.due(1.51, ERROR, 'odometry stale: zero wrench')
    decimator = Decimator(0.1)
    passed = [k for k in range(100) if decimator.due(0.01 * k)]
    assert len(passed) == 10
    assert all(Decimator(0.0).due(0.0) for _ in range(3))
