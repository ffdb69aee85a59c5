"""
What one Monte Carlo trial flies: a vehicle, a sea, a sensor, a loop latency and a cage.

Each trial ``i`` of a campaign seeded ``S`` draws from its own generator,
``numpy.random.default_rng([S, i])``, in a fixed order: trial ``i`` is the same trial
whatever the number of trials, the workers or the executor. ROS-free.

The ranges (:class:`DrawRanges`, defaults from issue 12) and the choices behind them:

- Hydrodynamic coefficients of the simulated vehicle: the ten damping coefficients, each
  uniform in +-30 % of the controllers' nominal model (``model.*.nominal`` of the
  controller file; the sway and heave terms, which the controller does not model, of the
  simulator file). The inertias, weight, buoyancy and actuator limits stay: they are the
  controller's "known model" (seed eq. (9)), measured on a vehicle rather than identified.
- Disturbance of seed eq. (23): each term's amplitude times a uniform factor in
  [0.5, 1.5], each phase uniform in [0, 2 pi); frequencies and onset as configured.
- Odometry noise, white and Gaussian per step, at the short-term levels of an INS aided by
  a DVL (and an acoustic fix in the cage), from fibre-optic to MEMS grade: position
  5-20 mm, pitch and yaw 0.02-0.2 deg (FOG units state 0.01-0.05 deg, MEMS units about
  0.05-0.2 deg of heading), DVL velocity 1-5 mm/s (0.1-0.3 % of 1.3 m/s plus 1 mm/s), gyro
  rates 0.5-2 mrad/s; each level uniform in its range. The INS's drift is not white and is
  not modelled. The levels are the trial's; each flight gets a fresh realisation
  (:func:`flight_noise_seed`), as each run of a real inspection does, while the
  disturbance repeats from run to run (the premise of learning, and the seed's): identical
  noise in every iteration would let the learner learn the noise.
- Loop latency: a command delay of 0, 1 or 2 whole steps (equally likely) and an actuator
  time constant uniform in [0, 0.1] s.
- Initial offset up to 0.5 m: uniform in the lower half of a 0.5 m ball around the route's
  start. Only down: the start is 0.15 m below the surface, and the model has no surface.
- Cage: radius uniform in 5-15 m, helix depth span uniform in 8-25 m, and the turn rates
  from a route speed drawn uniform in 0.8-1.4 m/s for the spiral's end and for the helix
  (the seed flies 1.22 and 1.35 m/s): ``omega1 = sqrt(v1^2 - (R / T1)^2) / R`` and
  ``omega2 = sqrt(v2^2 - (span / T2)^2) / R``, since the spiral's speed peaks at its end at
  ``sqrt((R omega1)^2 + (R / T1)^2)`` and the helix flies at ``sqrt((R omega2)^2 +
  (span / T2)^2)``. 1.4 m/s keeps the surge thrust inside 13.2 N at +30 % drag and the
  largest disturbance (:func:`check_envelope`), and the yaw rate below guidance's 0.5 rad/s.
  The stage durations stay those of the guidance file.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
import math
from typing import Any

from larc_common.params import ParamValue
import numpy as np

DAMPING = ('d_u', 'd_v', 'd_w', 'd_q', 'd_r', 'd_uu', 'd_vv', 'd_ww', 'd_qq', 'd_rr')
"""The simulated vehicle's hydrodynamic damping coefficients a trial draws."""
CHANNELS = ('surge', 'sway', 'heave', 'pitch', 'yaw')
"""The disturbance channels of seed eq. (23)."""


@dataclass(frozen=True)
class DrawRanges:
    """
    The spread of a campaign's draws (module docstring); each pair is ``(low, high)``.

    Attributes
    ----------
    coefficient_spread
        Damping coefficients within ``nominal * (1 +- spread)`` [-].
    amplitude_scale
        Factor on each disturbance amplitude [-].
    position_std, attitude_std, linear_velocity_std, angular_velocity_std
        Odometry noise levels [m], [rad], [m/s], [rad/s].
    command_delay_steps
        Largest command delay [steps]; each of 0..this is equally likely.
    actuator_time_constant
        Actuator lag [s].
    initial_offset
        Largest distance of the start from the route's [m].
    cage_radius, depth_span
        Cage geometry [m].
    route_speed
        Speed of the spiral's end and of the helix [m/s].

    """

    coefficient_spread: float = 0.3
    amplitude_scale: tuple[float, float] = (0.5, 1.5)
    position_std: tuple[float, float] = (0.005, 0.02)
    attitude_std: tuple[float, float] = (math.radians(0.02), math.radians(0.2))
    linear_velocity_std: tuple[float, float] = (0.001, 0.005)
    angular_velocity_std: tuple[float, float] = (0.0005, 0.002)
    command_delay_steps: int = 2
    actuator_time_constant: tuple[float, float] = (0.0, 0.1)
    initial_offset: float = 0.5
    cage_radius: tuple[float, float] = (5.0, 15.0)
    depth_span: tuple[float, float] = (8.0, 25.0)
    route_speed: tuple[float, float] = (0.8, 1.4)

    def describe(self) -> dict[str, Any]:
        """Return the ranges as a JSON object, for the campaign's record."""
        return {name: (list(value) if isinstance(value, tuple) else value)
                for name, value in self.__dict__.items()}


@dataclass(frozen=True)
class BaseScenario:
    """
    What the draws vary around: values of the campaign's parameter files.

    Attributes
    ----------
    nominal
        The damping coefficients the draws scale, by name of :data:`DAMPING`.
    amplitudes
        Each disturbance channel's configured amplitudes [N, N m].
    initial_eta
        The simulator's initial pose ``x, y, z, theta, psi`` [m, rad].
    spiral_duration, helix_duration
        The route's stage durations ``T1``, ``T2`` [s].
    thrust_max
        The vehicle's surge thrust limit [N].

    """

    nominal: Mapping[str, float]
    amplitudes: Mapping[str, tuple[float, ...]]
    initial_eta: tuple[float, ...]
    spiral_duration: float
    helix_duration: float
    thrust_max: float = math.inf

    @classmethod
    def from_values(cls, sim: Mapping[str, ParamValue], guidance: Mapping[str, ParamValue],
                    controller: Mapping[str, ParamValue]) -> BaseScenario:
        """Build from the parameter values of the three files, as :func:`load_parameters`."""
        nominal = {name: _number(controller.get(f'model.{name}.nominal',
                                                sim[f'vehicle.{name}']))
                   for name in DAMPING}
        amplitudes = {channel: _numbers(sim[f'disturbance.{channel}.amplitudes'])
                      for channel in CHANNELS}
        return cls(nominal=nominal, amplitudes=amplitudes,
                   initial_eta=_numbers(sim['initial_eta']),
                   spiral_duration=_number(guidance['trajectory.spiral_duration']),
                   helix_duration=_number(guidance['trajectory.helix_duration']),
                   thrust_max=_number(sim['vehicle.tau1_max']))


def _number(value: ParamValue | None) -> float:
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise TypeError(f'expected a number, got {value!r}')
    return float(value)


def _numbers(value: ParamValue) -> tuple[float, ...]:
    if not isinstance(value, tuple):
        raise TypeError(f'expected an array of numbers, got {value!r}')
    return tuple(_number(x) for x in value)


@dataclass(frozen=True)
class TrialDraw:
    """One trial's draw; :meth:`describe` is what ``montecarlo.json`` records of it."""

    index: int
    vehicle: dict[str, float]
    amplitudes: dict[str, tuple[float, ...]]
    phases: dict[str, tuple[float, ...]]
    noise: dict[str, float]
    noise_seed: int
    command_delay_steps: int
    actuator_time_constant: float
    initial_eta: tuple[float, ...]
    initial_offset: tuple[float, float, float]
    cage: dict[str, float] = field(default_factory=dict)

    def sim_overrides(self, flight: int = 0) -> dict[str, ParamValue]:
        """Return the simulator parameters of this draw for ``flight``, by name."""
        values: dict[str, ParamValue] = {f'vehicle.{k}': v for k, v in self.vehicle.items()}
        for channel in CHANNELS:
            values[f'disturbance.{channel}.amplitudes'] = self.amplitudes[channel]
            values[f'disturbance.{channel}.phases'] = self.phases[channel]
        values['sensor_noise.enabled'] = True
        values['sensor_noise.seed'] = flight_noise_seed(self.noise_seed, flight)
        for name, level in self.noise.items():
            values[f'sensor_noise.{name}'] = level
        values['initial_eta'] = self.initial_eta
        return values

    def guidance_overrides(self) -> dict[str, ParamValue]:
        """Return the route parameters of this draw (the cage), by name."""
        return {f'trajectory.{name}': self.cage[name] for name in (
            'cage_radius', 'depth_span', 'spiral_turn_rate', 'helix_turn_rate')}

    def describe(self) -> dict[str, Any]:
        """Return the draw as a JSON object (units in the key names' documentation)."""
        return {
            'vehicle': dict(self.vehicle),
            'disturbance': {channel: {'amplitudes': list(self.amplitudes[channel]),
                                      'phases': list(self.phases[channel])}
                            for channel in CHANNELS},
            'noise': {**self.noise, 'seed': self.noise_seed},
            'command_delay_steps': self.command_delay_steps,
            'actuator_time_constant': self.actuator_time_constant,
            'initial_offset': list(self.initial_offset),
            'cage': dict(self.cage),
        }


NOISE_SEEDS = 2**30
"""A trial's noise seed is drawn below this; its flights' seeds follow it."""
FLIGHTS = {'arc': 0, 'rc': 1, 'pid': 2}
"""Flight numbers of the baselines; LARC at iteration k is flight 2 + k."""


def flight_noise_seed(noise_seed: int, flight: int) -> int:
    """Return the odometry noise seed of a trial's ``flight`` (0: ARC, see :data:`FLIGHTS`)."""
    if not 0 <= flight < 2**31 - 1 - NOISE_SEEDS:
        raise ValueError(f'flight number {flight} is out of range')
    return noise_seed + flight


def _uniform(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    return float(rng.uniform(bounds[0], bounds[1]))


def draw_trial(seed: int, index: int, base: BaseScenario,
               ranges: DrawRanges = DrawRanges()) -> TrialDraw:
    """Return trial ``index`` of the campaign seeded ``seed`` (module docstring)."""
    if seed < 0 or index < 0:
        raise ValueError(f'seed and index must be >= 0, got {seed} and {index}')
    rng = np.random.default_rng([seed, index])
    spread = ranges.coefficient_spread
    vehicle = {name: base.nominal[name] * _uniform(rng, (1.0 - spread, 1.0 + spread))
               for name in DAMPING}
    amplitudes, phases = {}, {}
    for channel in CHANNELS:
        configured = base.amplitudes[channel]
        amplitudes[channel] = tuple(a * _uniform(rng, ranges.amplitude_scale)
                                    for a in configured)
        phases[channel] = tuple(_uniform(rng, (0.0, 2.0 * math.pi)) for _ in configured)
    noise = {'position_std': _uniform(rng, ranges.position_std),
             'attitude_std': _uniform(rng, ranges.attitude_std),
             'linear_velocity_std': _uniform(rng, ranges.linear_velocity_std),
             'angular_velocity_std': _uniform(rng, ranges.angular_velocity_std)}
    noise_seed = int(rng.integers(0, NOISE_SEEDS))
    delay = int(rng.integers(0, ranges.command_delay_steps + 1))
    lag = _uniform(rng, ranges.actuator_time_constant)
    # Uniform in the lower half ball: a direction uniform on the half sphere (z >= 0, down)
    # and a radius with density proportional to r^2.
    direction = rng.normal(size=3)
    direction[2] = abs(direction[2])
    direction /= np.linalg.norm(direction)
    radius = ranges.initial_offset * float(rng.uniform()) ** (1.0 / 3.0)
    offset = (float(radius * direction[0]), float(radius * direction[1]),
              float(radius * direction[2]))
    eta = list(base.initial_eta)
    for k in range(3):
        eta[k] += offset[k]
    cage_radius = _uniform(rng, ranges.cage_radius)
    depth_span = _uniform(rng, ranges.depth_span)
    spiral_speed = _uniform(rng, ranges.route_speed)
    helix_speed = _uniform(rng, ranges.route_speed)
    cage = {
        'cage_radius': cage_radius, 'depth_span': depth_span,
        'spiral_speed': spiral_speed, 'helix_speed': helix_speed,
        'spiral_turn_rate': turn_rate(spiral_speed, cage_radius,
                                      cage_radius / base.spiral_duration),
        'helix_turn_rate': turn_rate(helix_speed, cage_radius,
                                     depth_span / base.helix_duration)}
    return TrialDraw(index=index, vehicle=vehicle, amplitudes=amplitudes, phases=phases,
                     noise=noise, noise_seed=noise_seed, command_delay_steps=delay,
                     actuator_time_constant=lag, initial_eta=tuple(eta),
                     initial_offset=offset, cage=cage)


def turn_rate(speed: float, radius: float, other_rate: float) -> float:
    """
    Return the turn rate [rad/s] at which a route of ``radius`` [m] flies at ``speed``.

    ``other_rate`` [m/s] is the speed's component not due to turning (the spiral's radial
    growth ``R / T1``, the helix's descent ``span / T2``).

    Raises
    ------
    ValueError
        If ``other_rate`` alone exceeds ``speed``: no turn rate gives it.

    """
    if other_rate >= speed:
        raise ValueError(f'a route that grows or descends at {other_rate:.3g} m/s cannot fly '
                         f'at {speed:.3g} m/s; lengthen its stage')
    return math.sqrt(speed * speed - other_rate * other_rate) / radius


def check_envelope(ranges: DrawRanges, nominal: Mapping[str, float],
                   amplitudes: Mapping[str, tuple[float, ...]], thrust_max: float) -> float:
    """
    Return the surge thrust [N] of the worst draw's steady flight; raise if above the limit.

    Worst draw: the fastest route, every surge damping term at its largest, the surge
    disturbance at its largest amplitude against the vehicle.

    Raises
    ------
    ValueError
        If that thrust exceeds ``thrust_max`` [N]: the draws would saturate by design.

    """
    speed = ranges.route_speed[1]
    scale = 1.0 + ranges.coefficient_spread
    drag = scale * (nominal['d_u'] * speed + nominal['d_uu'] * speed * speed)
    disturbance = ranges.amplitude_scale[1] * sum(abs(a) for a in amplitudes['surge'])
    thrust = drag + disturbance
    if thrust > thrust_max:
        raise ValueError(f'the fastest draw needs {thrust:.2f} N of surge thrust, above the '
                         f'vehicle limit {thrust_max:.2f} N: lower route_speed')
    return thrust
