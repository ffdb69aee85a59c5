"""
Per-step cost of each core in the seed's 600 s embedded trial, component by component.

One closed-loop pass flies the trial of ``bench_trial.py`` in the embedded runner's order
(``as_received``, guidance, controller, recording, plant) and keeps every component's inputs;
each component is then timed alone, on fresh instances replaying those inputs, which
reproduces its part of the run exactly (checked: the replay must give the pass's outputs)
without the cost of the others. Prints microseconds per control step, the best of several
repeats to filter out other load on the machine; asserts nothing about time. Run with
``.venv/bin/python benchmarks/bench_step.py [--repeats N] [--model-error 0.3]``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import math
from pathlib import Path
import platform
import tempfile
import time
from typing import Any

from auv_sim_node.command_hold import ZERO_COMMAND
from auv_sim_node.config import build_faults, build_noise, build_plant
from larc_bringup.lockstep_recording import LockstepRecorder
from larc_bringup.lockstep_runner import as_received
from larc_bringup.trial_inputs import load_trial_inputs, TrialInputs, TrialSettings
from larc_common import kernels
from larc_dynamics_ctrl.config import controller_from_config
from larc_dynamics_ctrl.controller import DynamicController
from larc_guidance.ffc_los import FfcLosGuidance

CONFIG = Path(__file__).resolve().parents[1] / 'config'


def _best(repeats: int, run: Callable[[], object]) -> float:
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best


def _guidance(inputs: TrialInputs) -> FfcLosGuidance:
    return FfcLosGuidance(inputs.gains, inputs.trajectory.trajectory_id, inputs.profile)


def _control(controller: DynamicController, received: Any, g: Any, t_step: float) -> Any:
    controller.set_odometry(received)
    controller.set_velocity_setpoint(received.t, g.u_d, g.q_d, g.r_d)
    controller.set_acceleration_setpoint(received.t, g.du_d, g.dq_d, g.dr_d)
    return controller.step(t_step)


def _fly(inputs: TrialInputs) -> list[tuple[Any, ...]]:
    """Fly the trial once; return each step's inputs and outputs of every component."""
    trajectory = inputs.trajectory
    guidance = _guidance(inputs)
    controller = controller_from_config(inputs.controller)
    plant = build_plant(inputs.sim)
    noise = build_noise(inputs.sim)
    steps = round(trajectory.duration / inputs.sim.dt)
    log = []
    command = ZERO_COMMAND
    for k in range(steps + 1):
        t = plant.t
        truth = plant.state()
        measured = truth if noise is None else noise.apply(truth)
        received, reference, t_step = as_received(measured, trajectory)
        g = guidance.step(received, reference)
        out = _control(controller, received, g, t_step)
        command = out.command
        log.append((t, truth, measured, received, reference, t_step, g, out,
                    plant.disturbance_at(t)))
        if k < steps:
            plant.step(command.tau1, command.tau2, command.tau3)
    return log


def main() -> None:
    """Print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--model-error', type=float, default=0.0,
                        help='the controller model error of the trial [-] (default 0.0, '
                             'as bench_trial.py)')
    parser.add_argument('--kernels', choices=('interpreted', 'compiled', 'auto'),
                        default='interpreted',
                        help="the cores' backend (larc_common.kernels; default "
                             'interpreted)')
    args = parser.parse_args()
    print(f'kernels: {kernels.use(args.kernels)}')
    settings = TrialSettings(sim_config=CONFIG / 'auv_sim.yaml',
                             guidance_config=CONFIG / 'larc_guidance.yaml',
                             controller_config=CONFIG / 'larc_dynamics_ctrl.yaml',
                             model_error=args.model_error)
    inputs = load_trial_inputs(settings)
    if build_faults(inputs.sim) is not None:
        raise SystemExit('bench_step.py replays a trial without odometry faults; switch '
                         'faults.* off in the simulator file')
    trajectory = inputs.trajectory
    log = _fly(inputs)
    steps = len(log)
    print(f'python {platform.python_version()} on {platform.machine()}, {steps} control '
          f'steps of the {trajectory.duration:g} s seed trial replayed, best of {args.repeats}')

    commands = [entry[7].command for entry in log[:-1]]

    def plant_run() -> None:
        plant = build_plant(inputs.sim)
        step, state = plant.step, plant.state
        for c in commands:
            state()
            step(c.tau1, c.tau2, c.tau3)
        state()
        if state() != log[-1][1]:
            raise SystemExit('the plant replay left the flown trajectory')

    measured = [entry[2] for entry in log]

    def as_received_run() -> None:
        for m in measured:
            as_received(m, trajectory)

    guided = [(entry[3], entry[4]) for entry in log]

    def guidance_run() -> None:
        step = _guidance(inputs).step
        for received, reference in guided:
            g = step(received, reference)
        if g != log[-1][6]:
            raise SystemExit('the guidance replay left the flown trajectory')

    controlled = [(entry[3], entry[6], entry[5]) for entry in log]

    def controller_run() -> None:
        controller = controller_from_config(inputs.controller)
        for received, g, t_step in controlled:
            out = _control(controller, received, g, t_step)
        if out != log[-1][7]:
            raise SystemExit('the controller replay left the flown trajectory')

    with tempfile.TemporaryDirectory() as tmp:
        bags = iter(range(args.repeats))

        def recording_run() -> None:
            controller = controller_from_config(inputs.controller)
            recorder = LockstepRecorder(
                Path(tmp) / f'bag{next(bags)}', storage='mcap', overwrite=False,
                trajectory=trajectory, controller=controller,
                estimates_period=inputs.controller.estimates_period,
                diagnostics_period=inputs.controller.diagnostics_period,
                noise_variances=((0.0,) * 6, (0.0,) * 6))
            record = recorder.record_step
            # The recorder reads the estimates and diagnostics of a controller it is not
            # stepping here: other values, the same messages at the same steps and cost.
            for (t, _, m, _, reference, _, g, out, disturbance) in log:
                record(t, (m,), reference, g, out, disturbance)
            recorder.close()

        plant_s = _best(args.repeats, plant_run)
        received_s = _best(args.repeats, as_received_run)
        guidance_s = _best(args.repeats, guidance_run)
        controller_s = _best(args.repeats, controller_run)
        recording_s = _best(args.repeats, recording_run)
    no_bag = plant_s + received_s + guidance_s + controller_s
    for label, seconds in (
            ('plant: state() + step() (RK4, disturbance)', plant_s),
            ('as_received (odometry and reference round trips)', received_s),
            ('guidance step (FFC-LOS, command filter)', guidance_s),
            ('controller: three inputs + step', controller_s),
            ('sum: a step without a bag', no_bag),
            ('recording: each step into the bag, and its close', recording_s),
            ('sum: a step with the full bag', no_bag + recording_s)):
        print(f'{label:52s} {seconds / steps * 1e6:7.2f} us/step')


if __name__ == '__main__':
    main()
