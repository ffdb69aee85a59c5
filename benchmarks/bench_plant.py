"""
Cost of the plant core per step and the real-time factor of the 600 s seed mission.

Prints figures; asserts nothing. Run with ``.venv/bin/python benchmarks/bench_plant.py``.
Each figure is the best of several repeats, to filter out other load on the machine.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import platform
import time

from auv_sim_node.config import build_noise, build_plant, NODE_NAME, SCHEMA, SimConfig
from auv_sim_node.disturbance import CompositeDisturbance
from auv_sim_node.hydrodynamics import derive_vehicle_parameters
from auv_sim_node.plant import Plant
from larc_common import conversions as cv
from larc_common.params import read_ros_parameter_file, resolve_parameters
from rosbags.typesys import get_typestore, Stores

CONFIG = Path(__file__).resolve().parents[1] / 'config'

MISSION_S = 600.0


def _best(repeats: int, run) -> float:  # type: ignore[no-untyped-def]
    best = float('inf')
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best


def _stepper(plant: Plant, steps: int):  # type: ignore[no-untyped-def]
    def run() -> None:
        # A light PD on pitch and yaw rate keeps the Munk-unstable hull upright; it costs
        # about 0.3 us of the figure.
        step = plant.step
        for _ in range(steps):
            _, _, _, theta, _ = plant.eta
            _, _, _, q, r = plant.nu
            step(3.0, -2.0 * theta - 0.8 * q, -2.0 * r)
    return run


def main() -> None:
    """Print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--repeats', type=int, default=5)
    args = parser.parse_args()
    vehicle = derive_vehicle_parameters()
    steps = round(MISSION_S / 0.01)
    print(f'python {platform.python_version()} on {platform.machine()}, '
          f'{steps} steps of 0.01 s, best of {args.repeats}')
    cases = {
        'plant step, no disturbance': Plant(vehicle),
        'plant step, seed disturbance (eq. 23)': Plant(
            vehicle, disturbance=CompositeDisturbance(onset=0.0)),
        'plant step, disturbance + actuator lag': Plant(
            vehicle, disturbance=CompositeDisturbance(onset=0.0), actuator_time_constant=0.1),
    }
    for label, plant in cases.items():
        seconds = _best(args.repeats, _stepper(plant, steps))
        print(f'{label:45s} {seconds / steps * 1e6:7.2f} us/step   '
              f'600 s mission in {seconds:5.2f} s = {MISSION_S / seconds:6.0f}x real time')

    config = SimConfig.from_values(resolve_parameters(SCHEMA, {
        **read_ros_parameter_file(CONFIG / 'auv_sim.yaml', NODE_NAME),
        'sensor_noise.enabled': True, 'sensor_noise.position_std': 0.05}, source='benchmark'))
    noise = build_noise(config)
    plant = build_plant(config)
    assert noise is not None
    seconds = _best(args.repeats, lambda: [noise.apply(plant.state()) for _ in range(steps)])
    print(f'{"state snapshot + odometry noise":45s} {seconds / steps * 1e6:7.2f} us/step')
    types = cv.message_types_from_typestore(get_typestore(Stores.ROS2_JAZZY))
    state = plant.state()
    seconds = _best(args.repeats, lambda: [cv.odometry_msg(types, state)
                                           for _ in range(steps // 10)])
    print(f'{"odometry message build (rosbags classes)":45s} '
          f'{seconds / (steps // 10) * 1e6:7.2f} us/msg')


if __name__ == '__main__':
    main()
