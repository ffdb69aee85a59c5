"""
Parameters of the simulator: the schema the node declares and the runners load.

The schema is the single list of the simulator's parameters, with defaults, units and
ranges; ``config/auv_sim.yaml`` sets them for the seed's scenario. The step ``dt`` and the
vehicle's coefficients and actuator limits have no default: they describe one vehicle.
:func:`build_plant` turns validated values into a :class:`~auv_sim_node.plant.Plant` and
the odometry noise.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
import math
from typing import Any, cast

from auv_sim_node.disturbance import CHANNELS, CompositeDisturbance, SEED_COMPONENTS, Sinusoid
from auv_sim_node.faults import OdometryFaultInjector, OdometryFaults
from auv_sim_node.plant import Plant
from auv_sim_node.sensor_noise import NoiseLevels, OdometryNoise
from auv_sim_node.stepping import StartGate
from auv_sim_node.vehicle import VehicleParameters
from larc_common.params import ParameterError, ParamSpec, ParamValue, required
from larc_common.state import Eta, Nu

NODE_NAME = 'auv_sim_node'

_VEHICLE_DOC = {
    'm11': 'surge inertia incl. added mass [kg]', 'm22': 'sway inertia incl. added mass [kg]',
    'm33': 'heave inertia incl. added mass [kg]',
    'm55': 'pitch inertia incl. added inertia [kg m^2]',
    'm66': 'yaw inertia incl. added inertia [kg m^2]',
    'd_u': 'linear surge damping [kg/s]', 'd_v': 'linear sway damping [kg/s]',
    'd_w': 'linear heave damping [kg/s]', 'd_q': 'linear pitch damping [N m s]',
    'd_r': 'linear yaw damping [N m s]', 'd_uu': 'quadratic surge damping [kg/m]',
    'd_vv': 'quadratic sway damping [kg/m]', 'd_ww': 'quadratic heave damping [kg/m]',
    'd_qq': 'quadratic pitch damping [N m s^2]', 'd_rr': 'quadratic yaw damping [N m s^2]',
    'weight': 'weight W = m g [N]', 'buoyancy': 'buoyancy B [N]',
    'restoring_moment': 'z_G W - z_B B [N m], > 0 when G is below B',
    'tau1_max': 'thrust limit [N]', 'tau2_max': 'pitch moment limit [N m]',
    'tau3_max': 'yaw moment limit [N m]',
}


def _schema() -> tuple[ParamSpec, ...]:
    specs = [
        required('dt', 'double', 'integration step and odometry period [s]', 1e-4, 1.0),
        ParamSpec('real_time_factor', 1.0,
                  'simulated seconds per wall-clock second (ROS node only) [-]', 0.01, 1000.0),
        ParamSpec('actuator_time_constant', 0.0,
                  'first-order actuator lag, 0 disables it [s]', 0.0, 10.0),
        ParamSpec('command_delay_steps', 0,
                  'transport delay of the wrench command in whole steps dt: the command '
                  'given at step k acts from step k + N [steps]', 0, 1000),
        ParamSpec('initial_eta', (0.0, 0.0, 0.15, 0.0, 0.0),
                  'initial x, y, z [m] (NED), theta, psi [rad]'),
        ParamSpec('initial_nu', (0.01, 0.0, 0.0, 0.0, 0.0),
                  'initial u, v, w [m/s] (FSD), q, r [rad/s]'),
        ParamSpec('publish_tf', True, 'broadcast odom -> base_link and the static frames'),
        ParamSpec('start_after_subscribers', 0,
                  'ROS node only: hold the clock at 0 until auv/odometry has this many '
                  'matched subscriptions (guidance, controller, recorder)', 0, 100),
        ParamSpec('start_after_clock_subscribers', 0,
                  'ROS node only: also hold until /clock has this many matched subscriptions '
                  '(one per node on sim time, plus the trajectory publisher and the recorder)',
                  0, 100),
        ParamSpec('start_after_command_publishers', 0,
                  'ROS node only: also hold until auv/wrench_command has this many matched '
                  'publishers (the controller)', 0, 100),
        ParamSpec('start_timeout', 0.0,
                  'ROS node only: end with an error naming what is missing when the start '
                  'gate is still closed after this long on the wall clock [s]; 0: wait',
                  0.0, 3600.0),
        ParamSpec('lockstep', False,
                  'ROS node only: step to t + dt only once the wrench command stamped t has '
                  'arrived, as fast as the stack answers (real_time_factor is then unused)'),
        ParamSpec('max_recorder_lag', 0.0,
                  'ROS node only, lockstep: step only while the recorder has written the '
                  'odometry of at most this long ago [s of trial time]; 0: do not wait for it',
                  0.0, 3600.0),
        ParamSpec('lockstep_timeout', 10.0,
                  'ROS node only, lockstep: wall-clock wait for a command before the node '
                  'ends with an error [s]', 0.01, 3600.0),
        ParamSpec('timing_report', '',
                  'ROS node only: JSON file the odometry-to-wrench latency and the late steps '
                  'are written to at shutdown; empty: only the log line'),
        ParamSpec('publish_clock', True,
                  'ROS node only: publish /clock and stamp with simulation time; false makes '
                  'it a stand-in vehicle driver: no /clock, stamps on the ROS clock'),
        ParamSpec('disturbance.enabled', True, 'apply the seed eq. (23) disturbance'),
        ParamSpec('disturbance.onset', 100.0, 'trial time the disturbance starts [s]',
                  0.0, 1e6),
        ParamSpec('sensor_noise.enabled', False, 'add Gaussian noise to the odometry'),
        ParamSpec('sensor_noise.seed', 0, 'seed of the noise generator', 0, 2**31 - 1),
        ParamSpec('sensor_noise.position_std', 0.0, 'position noise [m]', 0.0, 100.0),
        ParamSpec('sensor_noise.attitude_std', 0.0, 'pitch and yaw noise [rad]', 0.0, 1.0),
        ParamSpec('sensor_noise.linear_velocity_std', 0.0, 'u, v, w noise [m/s]', 0.0, 10.0),
        ParamSpec('sensor_noise.angular_velocity_std', 0.0, 'q, r noise [rad/s]', 0.0, 10.0),
    ]
    for name in (f.name for f in fields(VehicleParameters)):
        low = 0.0 if name.startswith('d_') else 1e-9
        specs.append(required(f'vehicle.{name}', 'double', _VEHICLE_DOC[name], low, 1e6))
    for channel in CHANNELS:
        terms = SEED_COMPONENTS[channel]
        specs += [
            ParamSpec(f'disturbance.{channel}.amplitudes',
                      tuple(s.amplitude for s in terms), f'{channel} amplitudes [N or N m]'),
            ParamSpec(f'disturbance.{channel}.frequencies',
                      tuple(s.frequency for s in terms), f'{channel} frequencies [rad/s]',
                      0.0, 1e3),
            ParamSpec(f'disturbance.{channel}.phases', tuple(s.phase for s in terms),
                      f'{channel} phases of A sin(omega t + phi) [rad]'),
        ]
    specs += [
        ParamSpec('faults.drop', 0.0, 'probability that a state is not published on '
                  'auv/odometry (nor on /tf); in lockstep its step follows dt / '
                  'real_time_factor of wall time later, with the held command [-]', 0.0, 1.0),
        ParamSpec('faults.delay', 0.0, 'probability that a state is published '
                  'faults.delay_steps steps late, with its own stamp [-]', 0.0, 1.0),
        ParamSpec('faults.delay_steps', 1, 'steps a delayed state is held back [-]', 1, 1000),
        ParamSpec('faults.duplicate', 0.0, 'probability that a state is published twice [-]',
                  0.0, 1.0),
        ParamSpec('faults.seed', 0, 'seed of the fault draws', 0, 2**31 - 1),
        ParamSpec('faults.outage_start', 0.0, 'trial time an odometry outage starts [s]',
                  0.0, 1e6),
        ParamSpec('faults.outage_duration', 0.0,
                  'length of the odometry outage, every state dropped; 0: none [s]', 0.0, 1e6),
    ]
    return tuple(specs)


SCHEMA: tuple[ParamSpec, ...] = _schema()
"""Every parameter of the simulator node."""


@dataclass(frozen=True)
class SimConfig:
    """Validated simulator settings."""

    dt: float
    real_time_factor: float
    actuator_time_constant: float
    command_delay_steps: int
    initial_eta: Eta
    initial_nu: Nu
    publish_tf: bool
    start_after_subscribers: int
    start_after_clock_subscribers: int
    start_after_command_publishers: int
    start_timeout: float
    lockstep: bool
    lockstep_timeout: float
    max_recorder_lag: float
    publish_clock: bool
    timing_report: str
    vehicle: VehicleParameters
    disturbance: CompositeDisturbance
    noise: NoiseLevels | None
    noise_seed: int
    faults: OdometryFaults = field(default_factory=OdometryFaults)

    @property
    def start_gate(self) -> StartGate:
        """Return the matched connections the ROS node waits for before trial time 0."""
        return StartGate(self.start_after_subscribers, self.start_after_clock_subscribers,
                         self.start_after_command_publishers)

    @classmethod
    def from_values(cls, values: Mapping[str, ParamValue]) -> SimConfig:
        """Build from resolved parameter values (see :mod:`larc_common.params`)."""
        v: Mapping[str, Any] = values
        eta, nu = tuple(v['initial_eta']), tuple(v['initial_nu'])
        if len(eta) != 5 or len(nu) != 5:
            raise ParameterError('initial_eta and initial_nu need 5 values each, got '
                                 f'{len(eta)} and {len(nu)}')
        if abs(eta[3]) >= 0.5 * math.pi:
            raise ParameterError(f'initial_eta pitch {eta[3]!r} rad must satisfy |theta| < pi/2')
        components = {}
        for channel in CHANNELS:
            amplitudes = v[f'disturbance.{channel}.amplitudes']
            frequencies = v[f'disturbance.{channel}.frequencies']
            phases = v[f'disturbance.{channel}.phases']
            if not len(amplitudes) == len(frequencies) == len(phases):
                raise ParameterError(
                    f'disturbance.{channel}: amplitudes, frequencies and phases must have the '
                    f'same length, got {len(amplitudes)}, {len(frequencies)}, {len(phases)}')
            components[channel] = tuple(
                Sinusoid(float(a), float(f), float(p))
                for a, f, p in zip(amplitudes, frequencies, phases, strict=True))
        try:
            vehicle = VehicleParameters(**{name: v[f'vehicle.{name}']
                                           for name in VehicleParameters.names()})
        except ValueError as exc:
            raise ParameterError(str(exc)) from exc
        if v['lockstep'] and not v['publish_clock']:
            raise ParameterError('lockstep needs publish_clock: true (the stack must follow '
                                 "the simulator's /clock); set one of them false")
        noise = None
        if v['sensor_noise.enabled']:
            noise = NoiseLevels(position=v['sensor_noise.position_std'],
                                attitude=v['sensor_noise.attitude_std'],
                                linear_velocity=v['sensor_noise.linear_velocity_std'],
                                angular_velocity=v['sensor_noise.angular_velocity_std'])
        return cls(dt=v['dt'], real_time_factor=v['real_time_factor'],
                   actuator_time_constant=v['actuator_time_constant'],
                   command_delay_steps=v['command_delay_steps'],
                   initial_eta=cast(Eta, eta), initial_nu=cast(Nu, nu),
                   publish_tf=v['publish_tf'],
                   start_after_subscribers=v['start_after_subscribers'],
                   start_after_clock_subscribers=v['start_after_clock_subscribers'],
                   start_after_command_publishers=v['start_after_command_publishers'],
                   start_timeout=v['start_timeout'],
                   lockstep=v['lockstep'], lockstep_timeout=v['lockstep_timeout'],
                   max_recorder_lag=v['max_recorder_lag'],
                   publish_clock=v['publish_clock'], timing_report=v['timing_report'],
                   vehicle=vehicle,
                   disturbance=CompositeDisturbance(components,
                                                    onset=v['disturbance.onset'],
                                                    enabled=v['disturbance.enabled']),
                   noise=noise, noise_seed=v['sensor_noise.seed'],
                   faults=OdometryFaults(
                       drop=v['faults.drop'], delay=v['faults.delay'],
                       delay_steps=v['faults.delay_steps'], duplicate=v['faults.duplicate'],
                       seed=v['faults.seed'], outage_start=v['faults.outage_start'],
                       outage_duration=v['faults.outage_duration']))


def build_plant(config: SimConfig) -> Plant:
    """Return the plant at its initial state."""
    return Plant(config.vehicle, dt=config.dt,
                 actuator_time_constant=config.actuator_time_constant,
                 command_delay_steps=config.command_delay_steps,
                 disturbance=config.disturbance, eta0=config.initial_eta,
                 nu0=config.initial_nu)


def build_noise(config: SimConfig) -> OdometryNoise | None:
    """Return the odometry noise generator, or None when noise is off."""
    return None if config.noise is None else OdometryNoise(config.noise, config.noise_seed)


def build_faults(config: SimConfig) -> OdometryFaultInjector[Any] | None:
    """Return the odometry fault injector, or None when no fault is configured."""
    faults = config.faults
    return OdometryFaultInjector(faults, config.dt) if faults.enabled else None
