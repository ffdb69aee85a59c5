"""
The dynamic controller: input monitoring, one velocity law, saturation and status.

:class:`DynamicController` is the ROS-free core the node and the embedded runner drive: it
holds the latest odometry and setpoints and, on :meth:`DynamicController.step`, returns the
saturated wrench command [N, N m, N m] with a status for ``/diagnostics``. It never reads a
clock: every method takes the time in seconds (sim time in the ROS graph).

Safety logic: missing, non-finite or stale odometry or velocity setpoint gives a zero wrench
and the law restarts its filters when data returns; a missing acceleration setpoint only
drops the feedforward; odometry going back in time resets; the command is clipped to the
actuator limits (seed Assumption 2). The rules in full: doc/controller.md, section 5.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math
from typing import Protocol

from larc_common import kernels
from larc_common.frames import Vector3
from larc_common.records import slot_init
from larc_common.state import VehicleState, WrenchCommand
from larc_dynamics_ctrl.laws import VelocityLaw
from larc_dynamics_ctrl.model import KnownModel

OK = 0
"""Status level: controlling normally (the value of diagnostic_msgs/DiagnosticStatus.OK)."""
WARN = 1
"""Status level: controlling, degraded (saturation, no feedforward, waiting for data)."""
ERROR = 2
"""Status level: not controlling, zero wrench commanded."""

LEVEL_NAMES = ('OK', 'WARN', 'ERROR')
"""Names of the levels, as the constants of diagnostic_msgs/DiagnosticStatus."""

ZERO_COMMAND = WrenchCommand(0.0, 0.0, 0.0)
_NOT_SATURATED = (False, False, False)
_ACTUATORS = ('tau1', 'tau2', 'tau3')


def _saturation_message(flags: tuple[bool, bool, bool], no_feedforward: bool) -> str:
    parts = []
    if any(flags):
        parts.append('saturated: ' + ', '.join(n for n, f in zip(_ACTUATORS, flags,
                                                                 strict=True) if f))
    if no_feedforward:
        parts.append('acceleration setpoint missing or stale: feedforward off')
    return '; '.join(parts) if parts else 'controlling'


# Every status message of the active path, built once: the per-step path only looks them up.
_MESSAGES = {(a, b, c, d): _saturation_message((a, b, c), d)
             for a in (False, True) for b in (False, True) for c in (False, True)
             for d in (False, True)}


@slot_init
@dataclass(frozen=True, slots=True)
class ControlOutput:
    """
    The result of one control step.

    Attributes
    ----------
    t
        Time the command refers to [s]: the odometry stamp when controlling, the step time
        otherwise.
    command
        Saturated command (N, N m, N m); zero when not controlling.
    saturated
        Per actuator, whether the law's command exceeded the limit and was clipped.
    active
        True when the law produced the command, False when the safety logic zeroed it.
    level
        :data:`OK`, :data:`WARN` or :data:`ERROR`.
    message
        One-line status, constant for a given condition (details in the diagnostic values).

    """

    t: float
    command: WrenchCommand
    saturated: tuple[bool, bool, bool]
    active: bool
    level: int
    message: str


@kernels.helper
def clip_command(t1: float, t2: float, t3: float, limits: Vector3
                 ) -> tuple[float, float, float, bool, bool, bool]:
    """Return the command clipped to ``+-limits`` and, per actuator, whether it was."""
    l1, l2, l3 = limits
    c1 = l1 if t1 > l1 else -l1 if t1 < -l1 else t1
    c2 = l2 if t2 > l2 else -l2 if t2 < -l2 else t2
    c3 = l3 if t3 > l3 else -l3 if t3 < -l3 else t3
    return c1, c2, c3, c1 != t1, c2 != t2, c3 != t3


class ControllerStatus(Protocol):
    """What a controller's status messages read of it (:mod:`larc_dynamics_ctrl.messages`)."""

    def estimates(self) -> tuple[float, ...]:
        """Return the law's estimates."""

    def diagnostic_values(self, t: float) -> list[tuple[str, str]]:
        """Return the key-value pairs of the status at ``t`` [s]."""


class DynamicController:
    """
    Velocity tracking of (u, q, r) with one of the laws of :mod:`larc_dynamics_ctrl.laws`.

    Parameters
    ----------
    law
        The ARC, RC or PID law.
    known
        Actuator limits (and the rest of the known model).
    controller_type
        Name reported in the diagnostics ('arc', 'rc' or 'pid').
    stale_timeout
        Largest age of odometry and setpoints, relative to the newest time seen [s].

    """

    def __init__(self, law: VelocityLaw, known: KnownModel, *, controller_type: str,
                 stale_timeout: float = 0.2) -> None:
        if not (math.isfinite(stale_timeout) and stale_timeout > 0.0):
            raise ValueError(f'stale_timeout must be positive, got {stale_timeout!r}')
        self.law = law
        self.known = known
        self.controller_type = controller_type
        self.stale_timeout = stale_timeout
        self._limits = known.tau_max
        self.reset()

    def reset(self) -> None:
        """Forget every input and return the law to its initial state."""
        self.law.reset()
        self._newest = -math.inf
        self._t_odom = math.nan
        self._state = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        self._odom_valid = False
        self._t_sp = math.nan
        self._sp = (0.0, 0.0, 0.0)
        self._sp_valid = False
        self._t_acc = math.nan
        self._acc = (0.0, 0.0, 0.0)
        self._acc_valid = False
        self._active = False
        self._t_control = math.nan
        self._t_last_step = -math.inf
        self.last_output: ControlOutput | None = None
        self.saturation_counts = [0, 0, 0]
        """Control steps with each actuator saturated, since the last reset."""
        self.fault_steps = 0
        """Steps with zero wrench commanded by the safety logic."""
        self.resets = 0
        """Resets caused by odometry time jumping backwards."""

    def set_odometry(self, state: VehicleState) -> None:
        """Take a measured state (only pitch and the body velocity are used)."""
        t = state.t
        if t < self._t_odom:
            if t >= self._t_odom - self.stale_timeout:
                return
            resets = self.resets + 1
            self.reset()
            self.resets = resets
        _, _, _, theta, _ = state.eta
        u, v, w, q, r = state.nu
        self._t_odom = t
        self._state = (theta, u, v, w, q, r)
        self._odom_valid = math.isfinite(theta + u + v + w + q + r)
        if t > self._newest:
            self._newest = t

    def set_velocity_setpoint(self, t: float, u_d: float, q_d: float, r_d: float) -> None:
        """Take the setpoint ``(u_d [m/s], q_d, r_d [rad/s])`` stamped ``t`` [s]."""
        self._t_sp = t
        self._sp = (u_d, q_d, r_d)
        self._sp_valid = math.isfinite(u_d + q_d + r_d)
        if t > self._newest:
            self._newest = t

    def set_acceleration_setpoint(self, t: float, du_d: float, dq_d: float,
                                  dr_d: float) -> None:
        """Take the setpoint's derivative ``(du_d [m/s^2], dq_d, dr_d [rad/s^2])`` at ``t``."""
        self._t_acc = t
        self._acc = (du_d, dq_d, dr_d)
        self._acc_valid = math.isfinite(du_d + dq_d + dr_d)
        if t > self._newest:
            self._newest = t

    def _fault(self, newest: float) -> tuple[int, str] | None:
        timeout = self.stale_timeout
        if math.isnan(self._t_odom):
            return WARN, 'waiting for odometry: zero wrench'
        if not self._odom_valid:
            return ERROR, 'odometry carries NaN or inf: zero wrench'
        if newest - self._t_odom > timeout:
            return ERROR, 'odometry stale: zero wrench'
        if math.isnan(self._t_sp):
            return WARN, 'waiting for the velocity setpoint: zero wrench'
        if not self._sp_valid:
            return ERROR, 'velocity setpoint carries NaN or inf: zero wrench'
        if newest - self._t_sp > timeout:
            return ERROR, 'velocity setpoint stale: zero wrench'
        return None

    def step(self, t: float) -> ControlOutput:
        """
        Compute the command at time ``t`` [s] from the latest inputs.

        Returns
        -------
        ControlOutput
            The saturated command of the law, or zero with an ERROR or WARN status when an
            input is missing, stale or not finite.

        """
        newest = self._newest
        if t > newest:
            newest = self._newest = t
        self._t_last_step = t
        timeout = self.stale_timeout
        # The usual step: both inputs valid and fresh (NaN stamps fail the comparisons), so
        # _fault would find nothing; any other case goes through its checks.
        fault = None if (self._odom_valid and self._sp_valid
                         and newest - self._t_odom <= timeout
                         and newest - self._t_sp <= timeout) else self._fault(newest)
        if fault is not None:
            if self._active:
                self.law.restart()
                self._active = False
            self.fault_steps += 1
            output = ControlOutput(t, ZERO_COMMAND, _NOT_SATURATED, False, fault[0], fault[1])
            self.last_output = output
            return output
        t_odom = self._t_odom
        if self._active:
            dt = t_odom - self._t_control
            if dt < 0.0:
                dt = 0.0
        else:
            dt = 0.0
            self._active = True
        self._t_control = t_odom
        theta, u, v, w, q, r = self._state
        u_d, q_d, r_d = self._sp
        no_feedforward = not self._acc_valid or newest - self._t_acc > timeout
        du_d, dq_d, dr_d = (0.0, 0.0, 0.0) if no_feedforward else self._acc
        t1, t2, t3 = self.law.compute(dt, theta, u, v, w, q, r, u_d, q_d, r_d, du_d, dq_d,
                                      dr_d)
        if not math.isfinite(t1 + t2 + t3):
            # A law that produces NaN is broken beyond what a restart can fix.
            self.law.reset()
            self._active = False
            self.fault_steps += 1
            output = ControlOutput(t_odom, ZERO_COMMAND, _NOT_SATURATED, False, ERROR,
                                   'law produced a non-finite command: reset, zero wrench')
            self.last_output = output
            return output
        c1, c2, c3, s1, s2, s3 = clip_command(t1, t2, t3, self._limits)
        self.law.applied(c1, c2, c3, s1, s2, s3)
        if s1 or s2 or s3:
            counts = self.saturation_counts
            counts[0] += s1
            counts[1] += s2
            counts[2] += s3
        level, message = active_status(s1, s2, s3, no_feedforward)
        output = ControlOutput(t_odom, WrenchCommand(c1, c2, c3), (s1, s2, s3), True, level,
                               message)
        self.last_output = output
        return output

    def watchdog(self, t: float) -> ControlOutput | None:
        """
        Return the zero wrench at ``t`` [s] when steps and an input have lapsed, else None.

        It is due when no step happened for ``stale_timeout`` and an input is missing,
        stale or not finite. Steps are normally driven by odometry; a timer calls this so
        that a vehicle whose odometry (or guidance) stops receives a zero wrench instead of
        holding the last command. Inputs still fresh mean a step of the odometry's own is
        due (its last setpoint on the way, or a lost acceleration the next odometry steps
        without): the watchdog does not run the law for it, or that odometry would get two
        commands.
        """
        if t - self._t_last_step <= self.stale_timeout:
            return None
        newest = self._newest if self._newest > t else t
        if self._fault(newest) is None:
            return None
        return self.step(t)

    @property
    def estimate_names(self) -> tuple[str, ...]:
        """Names of :meth:`estimates`."""
        return self.law.estimate_names

    def estimates(self) -> tuple[float, ...]:
        """Return the parameter and bound estimates of the law (empty for PID)."""
        return self.law.estimates()

    def diagnostic_values(self, t: float) -> list[tuple[str, str]]:
        """Key-value pairs for the diagnostic status at time ``t`` [s]."""
        output = self.last_output
        return diagnostic_values(
            self.controller_type, max(self._newest, t), self._t_odom, self._t_sp, self._t_acc,
            self.stale_timeout, self.saturation_counts, self.fault_steps, self.resets,
            None if output is None else output.command)


def diagnostic_values(controller_type: str, newest: float, t_odom: float, t_sp: float,
                      t_acc: float, stale_timeout: float, saturation_counts: Sequence[int],
                      fault_steps: int, resets: int, command: WrenchCommand | None
                      ) -> list[tuple[str, str]]:
    """
    Return :meth:`DynamicController.diagnostic_values` of a controller in this state.

    ``newest``: the newest time seen, the status's included [s]; ``t_odom``, ``t_sp`` and
    ``t_acc``: the inputs' stamps (NaN: never); ``command``: the last output's, or None.
    """
    def age(stamp: float) -> str:
        return 'never' if math.isnan(stamp) else f'{newest - stamp:.3f}'
    values = [('controller_type', controller_type),
              ('odometry_age_s', age(t_odom)),
              ('velocity_setpoint_age_s', age(t_sp)),
              ('acceleration_setpoint_age_s', age(t_acc)),
              ('stale_timeout_s', f'{stale_timeout:g}')]
    values += [(f'saturated_steps_{name}', str(count))
               for name, count in zip(_ACTUATORS, saturation_counts, strict=True)]
    values += [('zero_wrench_steps', str(fault_steps)),
               ('time_jump_resets', str(resets))]
    if command is not None:
        values += [(name, f'{value:.6g}') for name, value in zip(
            _ACTUATORS, (command.tau1, command.tau2, command.tau3), strict=True)]
    return values


def active_status(s1: bool, s2: bool, s3: bool, no_feedforward: bool) -> tuple[int, str]:
    """Return the level and message of a step the law commanded, by its saturation flags."""
    level = WARN if s1 or s2 or s3 or no_feedforward else OK
    return level, _MESSAGES[s1, s2, s3, no_feedforward]


class DiagnosticThrottle:
    """
    Decide when to publish the status: on every change of it, and every ``period``.

    Parameters
    ----------
    period
        Longest interval between two publications of an unchanged status [s].

    """

    def __init__(self, period: float = 1.0) -> None:
        if not (math.isfinite(period) and period > 0.0):
            raise ValueError(f'diagnostics period must be positive, got {period!r}')
        self.period = period
        self._last: tuple[int, str] | None = None
        self._t_last = -math.inf

    def due(self, t: float, level: int, message: str) -> bool:
        """Return whether to publish the status ``(level, message)`` at time ``t`` [s]."""
        status = (level, message)
        if status != self._last or t - self._t_last >= self.period or t < self._t_last:
            self._last = status
            self._t_last = t
            return True
        return False


class Decimator:
    """
    Let through one event per ``period`` of time (0 lets every event through).

    Parameters
    ----------
    period
        Shortest interval between two events let through [s], >= 0.

    """

    def __init__(self, period: float) -> None:
        if not (math.isfinite(period) and period >= 0.0):
            raise ValueError(f'period must be non-negative, got {period!r}')
        self.period = period
        self._t_last = -math.inf

    def due(self, t: float) -> bool:
        """Return whether the event at time ``t`` [s] passes (and, if so, take it)."""
        if t - self._t_last >= self.period or t < self._t_last:
            self._t_last = t
            return True
        return False
