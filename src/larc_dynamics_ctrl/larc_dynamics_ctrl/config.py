"""
Parameters of the dynamic controller: the schema the node declares and the runners load.

``config/larc_dynamics_ctrl.yaml`` sets them for the seed's scenario (node ``larc_controller``).
:meth:`ControllerConfig.from_values` validates what the schema cannot express (lambda in
(0, 1], bounds around the nominal values, the sampled-data gain limit) and
:func:`build_controller` assembles the controller that ``controller_type`` selects.

The control period, the known model (inertias, weight, buoyancy, actuator limits) and the
coefficients' nominal values and bounds have no default: they describe one vehicle, and a file
that leaves one out is refused. The shipped file holds the seed's (Table 2, bounds a factor
of two either way). The gains default to the seed's Sec. 4; the PID gains follow from
:func:`~larc_dynamics_ctrl.tuning.simc_pi`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from larc_common.frames import Vector3
from larc_common.params import ParameterError, ParamSpec, ParamValue, required
from larc_dynamics_ctrl.controller import DynamicController
from larc_dynamics_ctrl.identification import RlsSettings
from larc_dynamics_ctrl.latency import LatencyPredictor, LoopLatency
from larc_dynamics_ctrl.laws import (
    AdaptiveRobustLaw,
    PidLaw,
    PidSettings,
    RobustSettings,
    sampled_data_gain_limit,
    VelocityLaw,
)
from larc_dynamics_ctrl.model import (
    CHANNELS,
    KnownModel,
    PARAMETER_NAMES,
    PARAMETER_UNITS,
    ParameterSet,
)
from larc_dynamics_ctrl.tuning import pid_latency_rated

NODE_NAME = 'larc_controller'

CONTROLLER_TYPES = ('arc', 'rc', 'pid')
"""ARC (eqs. (11)-(14) with RLS), RC (the same law, fixed nominal model) and PID."""

_KNOWN = (
    ('m11', 'surge inertia incl. added mass [kg]'),
    ('m55', 'pitch inertia incl. added inertia [kg m^2]'),
    ('m66', 'yaw inertia incl. added inertia [kg m^2]'),
    ('weight', 'weight W [N]'),
    ('buoyancy', 'buoyancy B [N]'),
    ('restoring_moment', 'z_G W - z_B B [N m], > 0 when G is below B'),
    ('tau1_max', 'thrust limit [N]'),
    ('tau2_max', 'pitch moment limit [N m]'),
    ('tau3_max', 'yaw moment limit [N m]'),
)

_MEANING = dict(zip(PARAMETER_NAMES, (
    'surge Coriolis coefficient of (v r - w q), m22 = m33',
    'linear surge damping', 'quadratic surge damping',
    'pitch Munk coefficient of u w, m33 - m11', 'linear pitch damping',
    'quadratic pitch damping', 'yaw Munk coefficient of -u v, m22 - m11',
    'linear yaw damping', 'quadratic yaw damping'), strict=True))


def _schema() -> tuple[ParamSpec, ...]:
    specs = [
        ParamSpec('controller_type', 'arc', 'velocity law: arc, rc or pid'),
        required('control_period', 'double',
                 'nominal odometry period, for the sampled-data gain check [s]', 1e-4, 1.0),
        ParamSpec('stale_timeout', 0.2,
                  'largest age of odometry and setpoints before a zero wrench [s]', 1e-3, 60.0),
        ParamSpec('diagnostics_period', 1.0,
                  'longest interval between two /diagnostics messages [s]', 1e-3, 3600.0),
        ParamSpec('estimates_period', 0.1,
                  'interval of the parameter-estimate messages, 0.0 = every step [s]',
                  0.0, 3600.0),
    ]
    specs += [required(f'vehicle.{name}', 'double', doc,
                       -1e6 if name == 'restoring_moment' else 1e-9, 1e6)
              for name, doc in _KNOWN]
    for name, unit in zip(PARAMETER_NAMES, PARAMETER_UNITS, strict=True):
        meaning = _MEANING[name]
        specs += [
            required(f'model.{name}.nominal', 'double',
                     f'{meaning}: nominal value, initial estimate [{unit}]', 0.0, 1e6),
            required(f'model.{name}.min', 'double',
                     f'{meaning}: lower bound of the estimate [{unit}]', 0.0, 1e6),
            required(f'model.{name}.max', 'double',
                     f'{meaning}: upper bound of the estimate [{unit}]', 0.0, 1e6),
        ]
    specs += [
        ParamSpec('robust.k_d', (2.5, 8.0, 7.5),
                  'K_D of eq. (13) for u, q, r [N s/m, N m s/rad, N m s/rad]', 0.0, 1e6),
        ParamSpec('robust.delta', 0.05,
                  'boundary-layer thickness of the robust term [m/s, rad/s]', 1e-9, 1e3),
        ParamSpec('robust.gamma_p', 0.5,
                  'adaptation gain of the bound estimate [N/m, N m/rad]', 0.0, 1e6),
        ParamSpec('robust.h_initial', (2.0, 0.025, 0.025),
                  'initial bound estimate h_hat(0) of ARC [N, N m, N m]', 0.0, 1e6),
        ParamSpec('robust.h_max', (8.0, 0.05, 0.05),
                  'known bound h of eq. (14): RC fixed, cap of ARC h_hat [N, N m, N m]', 0.0,
                  1e6),
        ParamSpec('rls.forgetting_factor', 0.98,
                  'RLS forgetting factor lambda per control step, in (0, 1] [-]', 0.0, 1.0),
        ParamSpec('rls.initial_covariance', 100.0, 'p0 of P(0) = p0 I [-]', 1e-12, 1e12),
        ParamSpec('rls.rate_limit', 10.0,
                  'bound on |d Theta_hat / dt| per coefficient [unit/s]', 1e-12, 1e12),
        ParamSpec('rls.filter_bandwidth', 10.0,
                  'bandwidth a of the state-variable filter a/(s + a) [rad/s]', 1e-3, 1e4),
        ParamSpec('rls.max_trace', 300.0,
                  'wind-up guard: bound on trace(P) per channel [-]', 1e-12, 1e12),
        ParamSpec('pid.kp', (2.5, 8.0, 7.5),
                  'proportional gains [N s/m, N m s/rad, N m s/rad]', 0.0, 1e6),
        ParamSpec('pid.ki', (4.894, 315.3, 277.1),
                  'integral gains [N/m, N m/rad, N m/rad]', 0.0, 1e6),
        ParamSpec('pid.kd', (0.0, 0.0, 0.0),
                  'derivative gains on the measured acceleration [N s^2/m, N m s^2/rad]',
                  0.0, 1e6),
        ParamSpec('pid.tracking_time_constant', (0.5108, 0.02537, 0.02706),
                  'back-calculation anti-windup time constant T_t [s]', 1e-9, 1e6),
        ParamSpec('pid.filter_bandwidth', 10.0,
                  'bandwidth of the derivative filter [rad/s]', 1e-3, 1e4),
        ParamSpec('latency.command_delay_steps', 0,
                  'control steps between a wrench command and the step it starts acting '
                  'over [steps]', 0, 1000),
        ParamSpec('latency.actuator_time_constant', 0.0,
                  "first-order lag of the actuators' output, 0.0 = none [s]", 0.0, 10.0),
        ParamSpec('latency.gain_margin', 1.5,
                  'PID: K_P lowered to keep this gain margin at the latency [-]', 1.0, 100.0),
    ]
    return tuple(specs)


SCHEMA: tuple[ParamSpec, ...] = _schema()
"""Every parameter of the controller node."""


@dataclass(frozen=True)
class ControllerConfig:
    """
    Validated controller settings.

    Attributes
    ----------
    controller_type
        One of :data:`CONTROLLER_TYPES`.
    control_period, stale_timeout, diagnostics_period, estimates_period
        [s], see :data:`SCHEMA`.
    known, parameters, robust, rls, pid
        The model and the settings of the three laws; ``pid`` holds the gains flown, rated
        for the latency when there is one.
    latency
        The loop latency the laws are configured for: ARC and RC predict it away, PID's
        gains are rated for it (doc/controller.md, section 8).
    pid_configured
        The PID gains of the parameters, before the latency rating.

    """

    controller_type: str
    control_period: float
    stale_timeout: float
    diagnostics_period: float
    estimates_period: float
    known: KnownModel
    parameters: ParameterSet
    robust: RobustSettings
    rls: RlsSettings
    pid: PidSettings
    latency: LoopLatency
    pid_configured: PidSettings

    @classmethod
    def from_values(cls, values: Mapping[str, ParamValue]) -> ControllerConfig:
        """
        Build from resolved parameter values (see :mod:`larc_common.params`).

        Raises
        ------
        ParameterError
            For a value that the schema lets through but the controller cannot use, with
            what to change.

        """
        v: Mapping[str, Any] = values
        kind = v['controller_type']
        if kind not in CONTROLLER_TYPES:
            raise ParameterError(f'controller_type {kind!r} is not one of '
                                 + ', '.join(CONTROLLER_TYPES))
        lam = v['rls.forgetting_factor']
        if not 0.0 < lam <= 1.0:
            raise ParameterError(f'rls.forgetting_factor (lambda) {lam!r} must be in (0, 1]: '
                                 '1.0 keeps all data, 0.98 (seed) forgets with a 50-step memory')
        vectors = {}
        for name in ('robust.k_d', 'robust.h_initial', 'robust.h_max', 'pid.kp', 'pid.ki',
                     'pid.kd', 'pid.tracking_time_constant'):
            vectors[name] = _three(name, v[name])
        try:
            known = KnownModel(**{name: v[f'vehicle.{name}'] for name, _ in _KNOWN})
            parameters = ParameterSet(
                tuple(v[f'model.{n}.nominal'] for n in PARAMETER_NAMES),
                tuple(v[f'model.{n}.min'] for n in PARAMETER_NAMES),
                tuple(v[f'model.{n}.max'] for n in PARAMETER_NAMES))
            robust = RobustSettings(k_d=vectors['robust.k_d'], delta=v['robust.delta'],
                                    gamma_p=v['robust.gamma_p'],
                                    h_initial=vectors['robust.h_initial'],
                                    h_max=vectors['robust.h_max'])
            rls = RlsSettings(forgetting_factor=lam,
                              initial_covariance=v['rls.initial_covariance'],
                              rate_limit=v['rls.rate_limit'],
                              filter_bandwidth=v['rls.filter_bandwidth'],
                              max_trace=v['rls.max_trace'])
            pid = PidSettings(kp=vectors['pid.kp'], ki=vectors['pid.ki'], kd=vectors['pid.kd'],
                              tracking_time_constant=vectors['pid.tracking_time_constant'],
                              filter_bandwidth=v['pid.filter_bandwidth'])
            latency = LoopLatency(v['latency.command_delay_steps'],
                                  v['latency.actuator_time_constant'])
        except ValueError as exc:
            raise ParameterError(f'invalid controller parameters: {exc}') from exc
        config = cls(controller_type=kind, control_period=v['control_period'],
                     stale_timeout=v['stale_timeout'],
                     diagnostics_period=v['diagnostics_period'],
                     estimates_period=v['estimates_period'], known=known,
                     parameters=parameters, robust=robust, rls=rls,
                     pid=_latency_rated(pid, known, parameters, latency,
                                        v['control_period'], v['latency.gain_margin']),
                     latency=latency, pid_configured=pid)
        config._check_sampled_data_limits()
        return config

    def latency_summary(self) -> str:
        """Return one line: the latency configured and what the law does about it."""
        latency = self.latency
        if not latency.present:
            return 'no loop latency configured (latency.*): commands are taken to act at once'
        told = (f'loop latency {latency.command_delay_steps} steps of {self.control_period:g} '
                f's through a {latency.actuator_time_constant:g} s actuator lag: ')
        if self.controller_type != 'pid':
            return told + 'predicted (the state the command meets, by the model)'
        kp = ', '.join(f'{k:.4g}' for k in self.pid.kp)
        return told + f'PID gains rated for it, K_P = ({kp})'

    def _check_sampled_data_limits(self) -> None:
        dt = self.control_period
        for i, (channel, m) in enumerate(zip(CHANNELS, self.known.inertia, strict=True)):
            limit = sampled_data_gain_limit(m, dt)
            if self.controller_type == 'pid':
                gain = self.pid.kp[i]
                what = f'pid.kp[{i}]'
                if self.pid.tracking_time_constant[i] <= 0.5 * dt:
                    raise ParameterError(
                        f'pid.tracking_time_constant[{i}] ({channel}) = '
                        f'{self.pid.tracking_time_constant[i]!r} s must exceed '
                        f'control_period / 2 = {0.5 * dt!r} s, or the anti-windup loop '
                        'oscillates')
            else:
                gain = self.robust.k_d[i] + self.robust.h_max[i] / self.robust.delta
                what = f'robust.k_d[{i}] + robust.h_max[{i}] / robust.delta'
            if gain >= limit:
                raise ParameterError(
                    f'{what} ({channel}) = {gain:.4g} reaches the sampled-data limit '
                    f'2 m / control_period = {limit:.4g} (m = {m!r}, control_period = '
                    f'{dt!r} s): the loop would be unstable; lower the gain or the period')


def _latency_rated(pid: PidSettings, known: KnownModel, parameters: ParameterSet,
                   latency: LoopLatency, dt: float, gain_margin: float) -> PidSettings:
    """
    Return the PID gains to fly at ``latency``: the configured ones, ``K_P`` lowered by SIMC.

    A channel whose ``K_P`` keeps ``gain_margin`` at the latency keeps all its gains; one
    that does not takes SIMC's ``K_P = limit / gain_margin``, ``K_I`` and ``T_t = T_i``
    (:func:`~larc_dynamics_ctrl.tuning.pid_latency_rated`).
    """
    if not latency.present:
        return pid
    rating = pid_latency_rated(known, parameters, pid.kp, dt=dt,
                               delay_steps=latency.command_delay_steps,
                               actuator_time_constant=latency.actuator_time_constant,
                               gain_margin=gain_margin)
    tuning = rating.tuning

    def pick(configured: Vector3, rated: Vector3) -> Vector3:
        lowered = rating.lowered
        a, b, c = (r if low else x for x, r, low in zip(configured, rated, lowered, strict=True))
        return (a, b, c)
    return PidSettings(kp=pick(pid.kp, tuning.kp), ki=pick(pid.ki, tuning.ki), kd=pid.kd,
                       tracking_time_constant=pick(pid.tracking_time_constant,
                                                   tuning.integral_time),
                       filter_bandwidth=pid.filter_bandwidth)


def _three(name: str, value: Any) -> Vector3:
    if len(value) != 3:
        raise ParameterError(f'{name} needs 3 values (surge, pitch, yaw), got {len(value)}')
    return (float(value[0]), float(value[1]), float(value[2]))


def build_law(config: ControllerConfig) -> VelocityLaw:
    """Return the law that ``config.controller_type`` selects, at its initial state."""
    if config.controller_type == 'pid':
        return PidLaw(config.pid)
    predictor = LatencyPredictor(config.latency, config.known, config.control_period) \
        if config.latency.present else None
    return AdaptiveRobustLaw(config.known, config.parameters, config.robust, config.rls,
                             adaptive=config.controller_type == 'arc', predictor=predictor)


def controller_from_config(config: ControllerConfig) -> DynamicController:
    """Return the controller of a validated ``config``, at its initial state."""
    return DynamicController(build_law(config), config.known,
                             controller_type=config.controller_type,
                             stale_timeout=config.stale_timeout)


def build_controller(values: Mapping[str, ParamValue], *,
                     controller_type: str | None = None) -> DynamicController:
    """
    Validate resolved parameter ``values`` and return the controller they describe.

    Parameters
    ----------
    values
        Parameter values resolved against :data:`SCHEMA` (see
        :func:`larc_common.params.load_parameters`).
    controller_type
        Overrides ``values['controller_type']`` (the embedded runner's trial setting).

    Raises
    ------
    ParameterError
        See :meth:`ControllerConfig.from_values`.

    """
    if controller_type is not None:
        values = {**values, 'controller_type': controller_type}
    return controller_from_config(ControllerConfig.from_values(values))
