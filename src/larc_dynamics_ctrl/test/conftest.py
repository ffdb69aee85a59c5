"""Shared fixtures: the simulator's plant as the true vehicle, and a closed-loop runner."""

from collections.abc import Callable
from dataclasses import dataclass, field
import math
from types import SimpleNamespace

from auv_sim_node.disturbance import CompositeDisturbance
from auv_sim_node.hydrodynamics import derive_vehicle_parameters
from auv_sim_node.plant import Plant
from larc_dynamics_ctrl.controller import ControlOutput, DynamicController
from larc_dynamics_ctrl.identification import RlsSettings
from larc_dynamics_ctrl.latency import LatencyPredictor, LoopLatency
from larc_dynamics_ctrl.laws import AdaptiveRobustLaw, PidLaw, PidSettings, RobustSettings
from larc_dynamics_ctrl.model import KnownModel, ParameterSet
import pytest

TRUTH = derive_vehicle_parameters()
KNOWN = KnownModel(TRUTH.m11, TRUTH.m55, TRUTH.m66, TRUTH.weight, TRUTH.buoyancy,
                   TRUTH.restoring_moment, TRUTH.tau1_max, TRUTH.tau2_max, TRUTH.tau3_max)
TRUE_THETA = (TRUTH.m22, TRUTH.d_u, TRUTH.d_uu, TRUTH.m33 - TRUTH.m11, TRUTH.d_q, TRUTH.d_qq,
              TRUTH.m22 - TRUTH.m11, TRUTH.d_r, TRUTH.d_rr)
"""Theta of the simulated vehicle (its hull has m22 = m33, so c_u is exact)."""

MISMATCH = (1.3, 0.7, 0.7) * 3
"""30 % error of the nominal model per coefficient: couplings over-, damping underestimated.

The other direction, all coefficients 30 % high, over-compensates the surge damping by
0.3 * 2 d_uu u = 2.6 N s/m at 1.35 m/s, more than K_D = 2.5 N s/m; RC's robust bound h_max
= 8 N holds it inside the boundary layer (measured: RC 0.012 m/s RMS, ARC 0.0000)."""


def parameter_set(factors: tuple[float, ...] = MISMATCH) -> ParameterSet:
    """Nominal = ``factors`` x truth, bounds a factor of two around the nominal values."""
    nominal = tuple(f * x for f, x in zip(factors, TRUE_THETA, strict=True))
    return ParameterSet(nominal, tuple(0.5 * x for x in nominal),
                        tuple(2.0 * x for x in nominal))


def make_controller(kind: str, parameters: ParameterSet | None = None,
                    robust: RobustSettings | None = None,
                    rls: RlsSettings | None = None,
                    latency: LoopLatency | None = None) -> DynamicController:
    """ARC, RC or PID on the known model, seed gains unless given; ARC, RC predict ``latency``."""
    if kind == 'pid':
        law: AdaptiveRobustLaw | PidLaw = PidLaw(PidSettings())
    else:
        law = AdaptiveRobustLaw(KNOWN, parameters or parameter_set(),
                                robust or RobustSettings(), rls or RlsSettings(),
                                adaptive=kind == 'arc',
                                predictor=None if latency is None
                                else LatencyPredictor(latency, KNOWN, 0.01))
    return DynamicController(law, KNOWN, controller_type=kind)


def cruise_profile(t: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Velocity command around the helix cruise and its derivative: ((u, q, r), (u', q', r'))."""
    return ((1.35 + 0.15 * math.sin(0.4 * t), 0.08 * math.cos(0.5 * t),
             0.14 + 0.1 * math.sin(0.3 * t)),
            (0.06 * math.cos(0.4 * t), -0.04 * math.sin(0.5 * t), 0.03 * math.cos(0.3 * t)))


@dataclass
class Flight:
    """What a closed-loop run produced (errors e_v = nu - nu_d after ``settle`` seconds)."""

    t: list[float] = field(default_factory=list)
    errors: list[tuple[float, float, float]] = field(default_factory=list)
    outputs: list[ControlOutput] = field(default_factory=list)
    unsaturated_max: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def rms(self, start: float = 0.0, end: float = math.inf) -> tuple[float, float, float]:
        """RMS error per channel over ``[start, end)`` [m/s, rad/s, rad/s]."""
        rows = [e for t, e in zip(self.t, self.errors, strict=True) if start <= t < end]
        u, q, r = (math.sqrt(sum(e[i] ** 2 for e in rows) / len(rows)) for i in range(3))
        return u, q, r

    def max_abs(self) -> tuple[float, float, float]:
        """Largest error per channel."""
        u, q, r = (max(abs(e[i]) for e in self.errors) for i in range(3))
        return u, q, r


def fly(controller: DynamicController, duration: float, *, disturbance: bool = False,
        profile: Callable[[float], tuple[tuple[float, float, float],
                                         tuple[float, float, float]]] = cruise_profile,
        settle: float = 20.0, dt: float = 0.01, latency: LoopLatency | None = None) -> Flight:
    """
    Fly the true plant under ``controller`` along ``profile``, in lockstep as the graph does.

    The seed's disturbance (eq. (23)) acts from t = 0 when ``disturbance`` is set; the
    plant's commands act with ``latency`` (None: at once).
    """
    (u0, q0, r0), _ = profile(0.0)
    late = latency or LoopLatency()
    plant = Plant(TRUTH, dt=dt, nu0=(u0, 0.0, 0.0, q0, r0),
                  command_delay_steps=late.command_delay_steps,
                  actuator_time_constant=late.actuator_time_constant,
                  disturbance=CompositeDisturbance(onset=0.0) if disturbance else None)
    flight = Flight()
    for _ in range(round(duration / dt)):
        t = plant.t
        (u_d, q_d, r_d), (du_d, dq_d, dr_d) = profile(t)
        controller.set_odometry(plant.state())
        controller.set_velocity_setpoint(t, u_d, q_d, r_d)
        controller.set_acceleration_setpoint(t, du_d, dq_d, dr_d)
        out = controller.step(t)
        if t >= settle:
            _, _, _, q, r = plant.nu
            flight.t.append(t)
            flight.errors.append((plant.nu[0] - u_d, q - q_d, r - r_d))
        flight.outputs.append(out)
        plant.step(out.command.tau1, out.command.tau2, out.command.tau3)
    return flight


@pytest.fixture(scope='session')
def sim() -> SimpleNamespace:
    """Return the helpers above, for the test modules (which cannot import this file)."""
    return SimpleNamespace(TRUTH=TRUTH, KNOWN=KNOWN, TRUE_THETA=TRUE_THETA, MISMATCH=MISMATCH,
                           parameter_set=parameter_set, make_controller=make_controller,
                           cruise_profile=cruise_profile, fly=fly)


@pytest.fixture(scope='session')
def flights() -> dict[tuple[str, bool], Flight]:
    """ARC, RC and PID on the cruise profile, 30 % model error, calm and disturbed (90 s)."""
    return {(kind, disturbed): fly(make_controller(kind), 90.0, disturbance=disturbed)
            for kind in ('arc', 'rc', 'pid') for disturbed in (False, True)}
