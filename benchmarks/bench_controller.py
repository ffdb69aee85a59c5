"""
Cost of the dynamic controller per control step: ARC (RLS included), RC and PID.

Prints figures; asserts nothing. Run with ``.venv/bin/python benchmarks/bench_controller.py``.
Each controller first flies the simulator's plant in closed loop on a velocity command around
the helix cruise (30 % model error; calm, then under the seed's disturbance, where the RLS
estimates sit on their bounds and the projection runs at nearly every step); its inputs are
recorded and replayed to a fresh controller under the timer, which reproduces the run
exactly without the plant's cost. Each figure is the best of several repeats, to filter out
other load on the machine. The last lines compare the plain-float RLS of the package with
the same update written on numpy arrays, and time the message builds of the node.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
import platform
import time

from auv_sim_node.disturbance import CompositeDisturbance
from auv_sim_node.hydrodynamics import derive_vehicle_parameters
from auv_sim_node.plant import Plant
from larc_common import conversions as cv
from larc_common.params import load_parameters
from larc_common.state import VehicleState
from larc_dynamics_ctrl.config import build_controller, NODE_NAME, SCHEMA
from larc_dynamics_ctrl.controller import DynamicController
from larc_dynamics_ctrl.identification import ChannelRls, RlsSettings
from larc_dynamics_ctrl.messages import diagnostics_msg, estimates_msg
import numpy as np
from rosbags.typesys import get_typestore, Stores

CONFIG = Path(__file__).resolve().parents[1] / 'config'
DURATION_S = 60.0
DT = 0.01
MISMATCH = (1.3, 0.7, 0.7) * 3


def _controller(kind: str) -> DynamicController:
    values = dict(load_parameters(SCHEMA, CONFIG / 'larc_dynamics_ctrl.yaml', NODE_NAME))
    truth = derive_vehicle_parameters()
    theta = (truth.m22, truth.d_u, truth.d_uu, truth.m33 - truth.m11, truth.d_q, truth.d_qq,
             truth.m22 - truth.m11, truth.d_r, truth.d_rr)
    names = ('c_u', 'd_u', 'd_uu', 'c_q', 'd_q', 'd_qq', 'c_r', 'd_r', 'd_rr')
    for name, factor, x in zip(names, MISMATCH, theta, strict=True):
        values[f'model.{name}.nominal'] = factor * x
        values[f'model.{name}.min'] = 0.5 * factor * x
        values[f'model.{name}.max'] = 2.0 * factor * x
    return build_controller(values, controller_type=kind)


def _command(t: float) -> tuple[float, ...]:
    return (1.35 + 0.15 * math.sin(0.4 * t), 0.08 * math.cos(0.5 * t),
            0.14 + 0.1 * math.sin(0.3 * t), 0.06 * math.cos(0.4 * t),
            -0.04 * math.sin(0.5 * t), 0.03 * math.cos(0.3 * t))


def _record(kind: str, disturbed: bool) -> list[tuple[VehicleState, tuple[float, ...]]]:
    controller = _controller(kind)
    plant = Plant(derive_vehicle_parameters(), dt=DT, nu0=(1.35, 0.0, 0.0, 0.08, 0.14),
                  disturbance=CompositeDisturbance(onset=0.0) if disturbed else None)
    inputs = []
    for _ in range(round(DURATION_S / DT)):
        state, command = plant.state(), _command(plant.t)
        inputs.append((state, command))
        out = _replay_step(controller, state, command)
        plant.step(out.command.tau1, out.command.tau2, out.command.tau3)
    return inputs


def _replay_step(controller: DynamicController, state: VehicleState,
                 command: tuple[float, ...]):  # type: ignore[no-untyped-def]
    t = state.t
    controller.set_odometry(state)
    controller.set_velocity_setpoint(t, command[0], command[1], command[2])
    controller.set_acceleration_setpoint(t, command[3], command[4], command[5])
    return controller.step(t)


def _replayer(controller: DynamicController, inputs):  # type: ignore[no-untyped-def]
    def run() -> None:
        controller.reset()
        for state, command in inputs:
            _replay_step(controller, state, command)
    return run


def _best(repeats: int, run) -> float:  # type: ignore[no-untyped-def]
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best


def _numpy_rls_update(theta, p, phi, y, lam, lo, hi, limit):  # type: ignore[no-untyped-def]
    g = p @ phi
    s = lam + phi @ g
    step = np.clip(g * ((y - phi @ theta) / s), -limit, limit)
    p[:] = (p - np.outer(g, g) / s) / lam
    return np.clip(theta + step, lo, hi)


def main() -> None:
    """Print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--repeats', type=int, default=5)
    args = parser.parse_args()
    steps = round(DURATION_S / DT)
    print(f'python {platform.python_version()} on {platform.machine()}, {steps} control '
          f'steps of {DT} s replayed, best of {args.repeats}')
    for disturbed in (False, True):
        for kind in ('arc', 'rc', 'pid'):
            run = _replayer(_controller(kind), _record(kind, disturbed))
            seconds = _best(args.repeats, run)
            label = f'{kind.upper()} step, {"seed disturbance" if disturbed else "calm"}'
            print(f'{label:45s} {seconds / steps * 1e6:7.2f} us/step')

    settings = RlsSettings()
    rls = ChannelRls((7.0, 0.2, 3.0), (3.5, 0.1, 1.5), (14.0, 0.4, 6.0), settings)
    samples = [(math.sin(0.01 * k), -1.3 - 0.1 * math.cos(0.02 * k), -1.8, 0.3 * math.sin(k))
               for k in range(steps)]

    def plain() -> None:
        rls.reset()
        update = rls.update
        for f1, f2, f3, y in samples:
            update(f1, f2, f3, y, DT)

    def with_numpy() -> None:
        theta, p = np.array([7.0, 0.2, 3.0]), 100.0 * np.eye(3)
        lo, hi = np.array([3.5, 0.1, 1.5]), np.array([14.0, 0.4, 6.0])
        for f1, f2, f3, y in samples:
            theta = _numpy_rls_update(theta, p, np.array([f1, f2, f3]), y, 0.98, lo, hi, 0.1)

    seconds = _best(args.repeats, plain)
    print(f'{"one channel RLS update, plain floats":45s} {seconds / steps * 1e6:7.2f} us')
    seconds = _best(args.repeats, with_numpy)
    print(f'{"one channel RLS update, numpy 3x3 (no guard)":45s} '
          f'{seconds / steps * 1e6:7.2f} us')

    types = cv.message_types_from_typestore(get_typestore(Stores.ROS2_JAZZY))
    controller = _controller('arc')
    inputs = _record('arc', False)
    out = None
    for state, command in inputs[:200]:
        out = _replay_step(controller, state, command)
    assert out is not None
    names, n = controller.estimate_names, steps // 10
    seconds = _best(args.repeats, lambda: [estimates_msg(types, names, controller.estimates())
                                           for _ in range(n)])
    print(f'{"estimates message build (rosbags classes)":45s} {seconds / n * 1e6:7.2f} us/msg')
    seconds = _best(args.repeats, lambda: [diagnostics_msg(types, 2.0, controller, out)
                                           for _ in range(n)])
    print(f'{"diagnostics message build (rosbags classes)":45s} {seconds / n * 1e6:7.2f} us/msg')


if __name__ == '__main__':
    main()
