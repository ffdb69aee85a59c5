"""
The loop latency a model-based law compensates: commands in flight, actuator lag, prediction.

On a vehicle the command computed from the odometry of ``t_k`` acts ``N`` control steps later
through thrusters with a first-order lag ``T`` (the simulator's ``command_delay_steps`` and
``actuator_time_constant``). ARC and RC know their model, so they can fly the state the
command will meet instead of the state it was computed from: :class:`LatencyPredictor`
integrates the model over the commands already in flight (a state predictor, the
discrete-time form of a Smith predictor), the lag's output included. The lumped
disturbance the model lacks is estimated from the one-step prediction error, so that a
steady disturbance does not bias the prediction. Design and measurements:
``doc/controller.md``, section 8.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math

from larc_common.frames import Vector3
from larc_dynamics_ctrl.model import KnownModel

_ZERO: Vector3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class LoopLatency:
    """
    The latency between a command and the vehicle.

    Attributes
    ----------
    command_delay_steps
        Whole control steps ``N`` between a command and the step it starts acting over.
    actuator_time_constant
        First-order actuator lag ``T`` [s], 0 for none.

    """

    command_delay_steps: int = 0
    actuator_time_constant: float = 0.0

    def __post_init__(self) -> None:
        n = self.command_delay_steps
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise ValueError(f'command_delay_steps must be a whole number >= 0, got {n!r}')
        if not (math.isfinite(self.actuator_time_constant)
                and self.actuator_time_constant >= 0.0):
            raise ValueError('actuator_time_constant must be >= 0 s, got '
                             f'{self.actuator_time_constant!r}')

    @property
    def present(self) -> bool:
        """Return whether there is any latency to compensate."""
        return self.command_delay_steps > 0 or self.actuator_time_constant > 0.0


def lag_coefficients(time_constant: float, dt: float) -> tuple[float, float]:
    """
    Return ``(f, g)`` of a first-order lag ``T`` over a step ``dt`` held input, exactly.

    From output ``a`` under input ``c`` the step ends at ``c + (a - c) f`` and averages
    ``c + (a - c) g``: ``f = exp(-dt / T)``, ``g = T (1 - f) / dt``; both 0 without a lag.
    """
    if time_constant <= 0.0:
        return 0.0, 0.0
    f = math.exp(-dt / time_constant)
    return f, time_constant / dt * (1.0 - f)


class LatencyPredictor:
    """
    Commands in flight, the lag's output and the state the next command will meet.

    Per control step ``k``: :meth:`predict` takes the measured state, updates the
    disturbance estimate from the error of the last one-step prediction, and integrates the
    model (explicit Euler at the control period ``dt``; sway and heave held as measured, the
    pitch advanced by ``theta' = q``) over the ``N`` commands in flight to
    ``t_k + N dt``, where the command computed now starts acting; :meth:`push` takes the
    saturated command and advances the actuator model by the step about to be flown.
    :attr:`acted` is the mean actuator output over the last step, what the identifier must
    regress on.

    The disturbance estimate is a first-order low-pass of the one-step miss with the
    prediction horizon ``N dt`` as its time constant (gain ``1 / (N + 1)`` per step): it
    follows what changes within the horizon it predicts over. Decisions (the lag left in
    the loop, the estimate's time constant) and their measurements: doc/controller.md,
    section 8.

    Parameters
    ----------
    latency
        ``N`` and ``T``.
    known
        Inertias and hydrostatics of the model.
    dt
        Control period [s]: the step of ``N`` and of the actuator model.

    """

    def __init__(self, latency: LoopLatency, known: KnownModel, dt: float) -> None:
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f'dt must be positive, got {dt!r}')
        self.latency = latency
        self.dt = dt
        self._m = known.inertia
        self._wb = known.weight - known.buoyancy
        self._bg = known.restoring_moment
        self._f, self._g = lag_coefficients(latency.actuator_time_constant, dt)
        # Each step the estimate moves 1 / (N + 1) of the way to the miss (time constant
        # N dt); a velocity miss times m / dt is in force units.
        self._gain = 1.0 / ((latency.command_delay_steps + 1) * dt)
        self.reset()

    def reset(self) -> None:
        """Actuators at rest, nothing in flight, no disturbance estimate."""
        self._queue: deque[Vector3] = deque([_ZERO] * self.latency.command_delay_steps)
        self._a: Vector3 = _ZERO
        self.acted: Vector3 = _ZERO
        """Mean actuator output over the last step [N, N m, N m]."""
        self.disturbance: Vector3 = _ZERO
        """Lumped disturbance estimate per channel [N, N m, N m]."""
        self._expected: Vector3 | None = None
        self._x: tuple[float, ...] = ()
        self._model: tuple[float, ...] = ()

    def restart(self) -> None:
        """
        Start again after a gap in the data, keeping the disturbance estimate.

        The controller commanded zero during the gap, so nothing is in flight any more; the
        lag's output is taken as settled at zero too.
        """
        disturbance = self.disturbance
        self.reset()
        self.disturbance = disturbance

    def _rates(self, theta: float, u: float, v: float, w: float, q: float, r: float,
               model: tuple[float, ...], force: Vector3) -> Vector3:
        """Return ``M^-1 (tau + Phi Theta + g0 + d_hat)`` of eq. (9) (the law's model)."""
        c_u, d_u, d_uu, c_q, d_q, d_qq, c_r, d_r, d_rr = model
        m1, m2, m3 = self._m
        s = math.sin(theta)
        h1, h2, h3 = self.disturbance
        return ((force[0] + c_u * (v * r - w * q) - (d_u + d_uu * abs(u)) * u
                 - self._wb * s + h1) / m1,
                (force[1] + c_q * u * w - (d_q + d_qq * abs(q)) * q - self._bg * s + h2) / m2,
                (force[2] - c_r * u * v - (d_r + d_rr * abs(r)) * r + h3) / m3)

    def _mean(self, acting: Vector3, a: Vector3) -> tuple[Vector3, Vector3]:
        """Return the step's mean output and the output at its end, from ``a`` at its start."""
        f, g = self._f, self._g
        if not f:
            return acting, acting
        mean = (acting[0] + g * (a[0] - acting[0]), acting[1] + g * (a[1] - acting[1]),
                acting[2] + g * (a[2] - acting[2]))
        end = (acting[0] + f * (a[0] - acting[0]), acting[1] + f * (a[1] - acting[1]),
               acting[2] + f * (a[2] - acting[2]))
        return mean, end

    def predict(self, theta: float, u: float, v: float, w: float, q: float, r: float,
                model: tuple[float, ...]) -> tuple[float, float, float, float]:
        """
        Return ``(theta, u, q, r)`` predicted at the time the next command starts acting.

        ``model`` is Theta (nine coefficients, :data:`~larc_dynamics_ctrl.model.
        PARAMETER_NAMES` order) the law flies with; the measured state is at ``t_k``.
        """
        expected = self._expected
        if expected is not None:
            # The one-step prediction missed by the disturbance the model lacks (and its
            # error): a low-pass of that miss, in force units, is the estimate.
            m1, m2, m3 = self._m
            k = self._gain
            h1, h2, h3 = self.disturbance
            self.disturbance = (h1 + k * m1 * (u - expected[0]),
                                h2 + k * m2 * (q - expected[1]),
                                h3 + k * m3 * (r - expected[2]))
        dt = self.dt
        self._x = (theta, u, v, w, q, r)
        self._model = model
        a = self._a
        for acting in self._queue:
            mean, a = self._mean(acting, a)
            du, dq, dr = self._rates(theta, u, v, w, q, r, model, mean)
            theta, u, q, r = theta + dt * q, u + dt * du, q + dt * dq, r + dt * dr
        return theta, u, q, r

    def push(self, tau1: float, tau2: float, tau3: float) -> None:
        """Take the (saturated) command just sent; fly the actuator model over one step."""
        command = (tau1, tau2, tau3)
        queue = self._queue
        if queue:
            acting = queue.popleft()
            queue.append(command)
        else:
            acting = command
        mean, self._a = self._mean(acting, self._a)
        self.acted = mean
        if not self._x:
            return
        theta, u, v, w, q, r = self._x
        # The one-step prediction of the step about to be flown, disturbance estimate in.
        du, dq, dr = self._rates(theta, u, v, w, q, r, self._model, mean)
        dt = self.dt
        self._expected = (u + dt * du, q + dt * dq, r + dt * dr)
