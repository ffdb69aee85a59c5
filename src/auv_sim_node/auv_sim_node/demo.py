"""
Plant-only demonstration: the simulated vehicle under a minimal attitude autopilot.

The vehicle starts at the seed's initial state, holds its depth and heading under constant
thrust for the first half of the run, then turns at a constant yaw rate; the seed's
disturbance acts from its onset (100 s) on. The demo prints the speed reached against the analytic
terminal speed, the turning radius against U / r, and the depth excursion before and after
the disturbance, and writes the trajectory (CSV) and a figure (PNG).

The autopilot here is a plain PD on pitch/depth and yaw rate, enough to keep the Munk-unstable
bare hull upright for a demonstration; the LARC controller lives in ``larc_dynamics_ctrl``.
"""

from __future__ import annotations

import argparse
import csv
from dataclasses import dataclass
import math
from pathlib import Path
import sys

from auv_sim_node.config import build_plant, NODE_NAME, SCHEMA, SimConfig
from auv_sim_node.plant import Plant
from larc_common.errors import UserError
from larc_common.files import check_output_directory, OutputExistsError, write_atomically
from larc_common.frames import wrap_to_pi
from larc_common.params import load_parameters


@dataclass(frozen=True)
class DemoAutopilot:
    """PD gains of the demo autopilot (SI units, radians)."""

    thrust: float = 3.0
    depth: float = 2.0
    k_depth: float = 0.3
    max_pitch: float = 0.3
    k_pitch: float = 2.0
    k_pitch_rate: float = 0.8
    k_yaw_rate: float = 2.0
    k_heading: float = 1.0

    def command(self, plant: Plant, yaw_rate: float | None) -> tuple[float, float, float]:
        """Return (tau1, tau2, tau3) holding depth, and heading north or ``yaw_rate``."""
        _, _, z, theta, psi = plant.eta
        _, _, _, q, r = plant.nu
        theta_ref = max(-self.max_pitch, min(self.max_pitch, self.k_depth * (z - self.depth)))
        tau2 = -self.k_pitch * (theta - theta_ref) - self.k_pitch_rate * q
        r_ref = -self.k_heading * wrap_to_pi(psi) if yaw_rate is None else yaw_rate
        return self.thrust, tau2, -self.k_yaw_rate * (r - r_ref)


def run_demo(config: SimConfig, duration: float, yaw_rate: float,
             autopilot: DemoAutopilot) -> list[tuple[float, ...]]:
    """Simulate and return rows (t, x, y, z, theta, psi, u, v, w, q, r, tau1, tau2, tau3)."""
    plant = build_plant(config)
    rows: list[tuple[float, ...]] = []
    for _ in range(round(duration / config.dt)):
        turning = plant.t >= 0.5 * duration
        tau = autopilot.command(plant, yaw_rate if turning else None)
        plant.step(*tau)
        rows.append((plant.t, *plant.eta, *plant.nu, *plant.applied.tau))
    return rows


def _summary(config: SimConfig, rows: list[tuple[float, ...]], duration: float,
             autopilot: DemoAutopilot) -> list[str]:
    p = config.vehicle
    t_turn = 0.5 * duration
    onset = config.disturbance.onset if config.disturbance.enabled else math.inf
    calm = [row for row in rows if row[0] < min(onset, t_turn)]
    tau1 = autopilot.thrust
    u_terminal = (-p.d_u + math.sqrt(p.d_u**2 + 4.0 * p.d_uu * tau1)) / (2.0 * p.d_uu)
    lines = [f'straight run: surge speed {calm[-1][6]:.4f} m/s at t = {calm[-1][0]:.0f} s with '
             f'{tau1:.1f} N thrust; analytic terminal speed {u_terminal:.4f} m/s']
    turning = [row for row in rows if row[0] >= t_turn + 0.5 * (duration - t_turn)]
    if turning:
        speed = sum(math.hypot(row[6], row[7]) for row in turning) / len(turning)
        rate = sum(row[10] for row in turning) / len(turning)
        lines.append(f'turn: mean speed {speed:.3f} m/s at {rate:.4f} rad/s, '
                     f'turning radius U/r = {speed / rate:.2f} m')
    straight = [row for row in rows if 20.0 < row[0] < t_turn]
    for label, window in (('before', [r for r in straight if r[0] < onset]),
                          ('after', [r for r in straight if r[0] >= onset])):
        if window:
            depth_error = max(abs(row[3] - autopilot.depth) for row in window)
            lines.append(f'depth error {label} the disturbance onset: max {depth_error:.3f} m')
    return lines


def _plot(rows: list[tuple[float, ...]], path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    t = [row[0] for row in rows]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    axes[0, 0].plot([row[2] for row in rows], [row[1] for row in rows])
    axes[0, 0].set(xlabel='east y [m]', ylabel='north x [m]', title='track (NED)')
    axes[0, 0].set_aspect('equal', adjustable='datalim')
    axes[0, 1].plot(t, [row[3] for row in rows])
    axes[0, 1].set(xlabel='t [s]', ylabel='depth z [m]', title='depth')
    axes[0, 1].invert_yaxis()
    axes[1, 0].plot(t, [row[6] for row in rows], label='u')
    axes[1, 0].plot(t, [row[7] for row in rows], label='v')
    axes[1, 0].plot(t, [row[8] for row in rows], label='w')
    axes[1, 0].set(xlabel='t [s]', ylabel='[m/s]', title='body velocity (FSD)')
    axes[1, 0].legend()
    for index, name in ((11, 'tau1 [N]'), (12, 'tau2 [N m]'), (13, 'tau3 [N m]')):
        axes[1, 1].plot(t, [row[index] for row in rows], label=name)
    axes[1, 1].set(xlabel='t [s]', title='actuator output')
    axes[1, 1].legend()
    fig.tight_layout()
    fig.savefig(path, format='png', dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the exit status."""
    parser = argparse.ArgumentParser(
        prog='plant_demo', description=__doc__.split('\n\n')[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('--config', type=Path, required=True,
                        help="ROS 2 parameter file of auv_sim_node: the vehicle (the seed's is "
                             'config/auv_sim.yaml)')
    parser.add_argument('--duration', type=float, default=300.0, help='simulated time [s]')
    parser.add_argument('--yaw-rate', type=float, default=0.14,
                        help='yaw rate of the turn in the second half [rad/s]')
    parser.add_argument('--out', type=Path, default=Path('runs/plant_demo'),
                        help='output directory for trajectory.csv and plant_demo.png')
    parser.add_argument('--force', action='store_true',
                        help='overwrite the outputs of an earlier run in --out')
    args = parser.parse_args(argv)
    if not (math.isfinite(args.duration) and args.duration > 0.0):
        parser.error(f'--duration must be a positive number of seconds, got {args.duration}')
    if not math.isfinite(args.yaw_rate):
        parser.error(f'--yaw-rate must be a finite rate [rad/s], got {args.yaw_rate}')
    csv_path, png_path = args.out / 'trajectory.csv', args.out / 'plant_demo.png'
    try:
        config = SimConfig.from_values(load_parameters(SCHEMA, args.config, NODE_NAME))
        check_output_directory(args.out, overwrite=True)  # its two files are checked below
        for path in (csv_path, png_path):
            if path.exists() and not args.force:
                raise OutputExistsError(f'{path} exists; pass --force to overwrite it or '
                                        'choose another --out')
        autopilot = DemoAutopilot()
        rows = run_demo(config, args.duration, args.yaw_rate, autopilot)
    except UserError as exc:
        print(f'plant_demo: {exc}', file=sys.stderr)
        return 1

    def write_csv(path: Path) -> None:
        with path.open('w', newline='', encoding='utf-8') as stream:
            writer = csv.writer(stream)
            writer.writerow(['t_s', 'x_m', 'y_m', 'z_m', 'theta_rad', 'psi_rad', 'u_mps',
                             'v_mps', 'w_mps', 'q_radps', 'r_radps', 'tau1_N', 'tau2_Nm',
                             'tau3_Nm'])
            writer.writerows(rows)

    args.out.mkdir(parents=True, exist_ok=True)
    write_atomically(csv_path, write_csv, overwrite=args.force)
    write_atomically(png_path, lambda path: _plot(rows, path), overwrite=args.force)
    for line in _summary(config, rows, args.duration, autopilot):
        print(line)
    print(f'wrote {csv_path} and {png_path}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
