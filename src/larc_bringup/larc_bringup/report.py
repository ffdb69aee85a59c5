"""
The seed's comparison, from bags: Table 3 (JSON and Markdown) and Figures 4-7 (PNG).

Everything here reads recorded bags, so it works on bags of the embedded runner, of the ROS
graph and of the real vehicle alike.
"""

from __future__ import annotations

from collections.abc import Mapping
import json
from pathlib import Path
from typing import Any

from ilc_learner.metrics import DEFAULT_WINDOW, trial_metrics
from ilc_learner.trial import BagError, read_trial, Trial
from larc_common import topics
from larc_common.files import write_atomically
from larc_recording.bag import jazzy_typestore
import numpy as np
from rosbags.rosbag2 import Reader, ReaderError

CONTROLLERS = ('LARC', 'ARC', 'RC', 'PID')
# Okabe-Ito colours: hues far apart, safe for the common colour-vision deficiencies.
COLORS = {'LARC': '#0072B2', 'ARC': '#D55E00', 'RC': '#009E73', 'PID': '#CC79A7'}

SEED_TABLE_3: dict[str, dict[str, dict[str, float]]] = {
    'LARC': {'mae': {'total': 1.7408, 'x': 0.027663, 'y': 0.059487, 'z': 0.119767,
                     'psi': 0.940407, 'theta': 0.593488},
             'mse': {'total': 1.2619, 'x': 0.001164, 'y': 0.004993, 'z': 0.014677,
                     'psi': 0.888218, 'theta': 0.352837}},
    'ARC': {'mae': {'total': 2.6462, 'x': 0.05186, 'y': 0.144279, 'z': 0.195581,
                    'psi': 1.458872, 'theta': 0.795628},
            'mse': {'total': 2.8407, 'x': 0.004808, 'y': 0.029337, 'z': 0.03896,
                    'psi': 2.134347, 'theta': 0.633248}},
    'RC': {'mae': {'total': 3.6197, 'x': 0.072081, 'y': 0.155064, 'z': 0.235349,
                   'psi': 1.966173, 'theta': 1.19107},
           'mse': {'total': 5.3929, 'x': 0.007609, 'y': 0.028299, 'z': 0.056167,
                   'psi': 3.881607, 'theta': 1.419246}},
    'PID': {'mae': {'total': 4.8502, 'x': 0.094767, 'y': 0.247647, 'z': 0.296163,
                    'psi': 2.532558, 'theta': 1.67907},
            'mse': {'total': 9.422, 'x': 0.010173, 'y': 0.070097, 'z': 0.08886,
                    'psi': 6.432326, 'theta': 2.820502}},
}
"""The seed's Table 3 (x, y, z in m and m^2; psi, theta in degrees and degrees^2)."""


def reduction(better: float, worse: float) -> float:
    """Return the relative reduction ``1 - better / worse`` in percent."""
    return 100.0 * (1.0 - better / worse)


def table3(bags: dict[str, Path], out_dir: Path,
           window: tuple[float, float] = DEFAULT_WINDOW, *,
           plant: dict[str, float] | None = None) -> tuple[dict[str, Any], dict[str, Trial]]:
    """
    Return the ``table3.json`` document of ``bags`` (by controller) and their trials.

    ``plant`` is the loop latency the trials flew (``command_delay_steps``,
    ``command_delay_s``, ``actuator_time_constant_s``), stated in the document as given.
    """
    trials = {name: read_trial(bags[name]) for name in CONTROLLERS if name in bags}
    controllers: dict[str, Any] = {}
    for name, trial in trials.items():
        metrics = trial_metrics(trial, window)
        controllers[name] = {'mae': metrics['mae'], 'mse': metrics['mse'],
                             'bag': str(Path(bags[name]).resolve().relative_to(
                                 out_dir.resolve()))}
    document: dict[str, Any] = {'window_s': [window[0], window[1]]}
    if plant is not None:
        document['plant'] = dict(plant)
    document['controllers'] = controllers
    return document, trials


def latency_text(latency: Mapping[str, float]) -> str:
    """Return the loop latency of a ``plant`` entry, and what the controllers were told of it."""
    steps, delay_ms = latency['command_delay_steps'], latency['command_delay_s'] * 1e3
    lag = latency['actuator_time_constant_s']
    text = (f'command delay {steps:g} steps ({delay_ms:g} ms), actuator time constant '
            f'{lag:g} s')
    told = (latency['controller_command_delay_steps'],
            latency['controller_actuator_time_constant_s'])
    if told == (0, 0.0):
        return text + '; the controllers are configured for none'
    return (text + f'; the controllers are configured for {told[0]:g} steps and {told[1]:g} '
            's (ARC and RC predict it, PID is rated for it)')


def table3_markdown(document: dict[str, Any]) -> str:
    """Render the seed's Table 3 layout with the seed's numbers beside ours."""
    ours = document['controllers']
    names = [n for n in CONTROLLERS if n in ours]
    header = '| Performance index | ' + ' | '.join(f'{n} (ours) | {n} (seed)' for n in names)
    lines = [header + ' |', '|---' * (1 + 2 * len(names)) + '|']
    rows = [('Total MAE', 'mae', 'total'), ('Total MSE', 'mse', 'total')]
    for channel in ('x', 'y', 'z', 'psi', 'theta'):
        rows += [(f'MAE ({channel}_e)', 'mae', channel), (f'MSE ({channel}_e)', 'mse', channel)]
    for label, kind, channel in rows:
        cells = []
        for n in names:
            cells += [f'{ours[n][kind][channel]:.6g}', f'{SEED_TABLE_3[n][kind][channel]:.6g}']
        lines.append(f'| {label} | ' + ' | '.join(cells) + ' |')
    window = document['window_s']
    lines += ['', f'Window {window[0]:g}-{window[1]:g} s of trial time; x, y, z errors in m '
              '(MSE in m^2), psi and theta against the path angles in degrees (MSE in deg^2). '
              'Total is the plain sum of the five channels, as in the seed.']
    plant = document.get('plant')
    if plant is not None:
        lines.append(f'Plant latency: {latency_text(plant)}.')
    if 'LARC' in ours and 'ARC' in ours:
        for kind, seed_cut in (('mae', 34.2), ('mse', 55.6)):
            cut = reduction(ours['LARC'][kind]['total'], ours['ARC'][kind]['total'])
            lines.append(f'- LARC against ARC, total {kind.upper()}: {cut:.1f} % lower '
                         f'(seed: {seed_cut} %).')
    return '\n'.join(lines) + '\n'


def read_commands(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Return the stamps [s] and the (tau1, tau2, tau3) commands recorded in a bag."""
    typestore = jazzy_typestore()
    rows = []
    try:
        with Reader(path) as reader:
            connections = [c for c in reader.connections
                           if c.topic.endswith('/' + topics.WRENCH_COMMAND.name)]
            for _, timestamp, data in reader.messages(connections=connections):
                w = typestore.deserialize_cdr(data, topics.WRENCH_COMMAND.msgtype).wrench
                rows.append((timestamp * 1e-9, w.force.x, w.torque.y, w.torque.z))
    except ReaderError as exc:
        raise BagError(f'{path} is corrupt or truncated ({exc})') from exc
    if not rows:
        raise BagError(f'{path} has no {topics.WRENCH_COMMAND.name} messages to plot')
    table = np.array(rows)
    return table[:, 0], table[:, 1:]


def write_figures(trials: dict[str, Trial], bags: dict[str, Path], out_dir: Path, *,
                  overwrite: bool, window: tuple[float, float] = DEFAULT_WINDOW) -> list[Path]:
    """Write Figures 4-7 of the seed as PNG files; return their paths."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    names = [n for n in reversed(CONTROLLERS) if n in trials]  # LARC drawn last, on top
    written = []

    def save(fig: Any, name: str) -> None:
        path = out_dir / name
        try:
            write_atomically(path, lambda p: fig.savefig(p, format='png', dpi=110),
                             overwrite=overwrite)
        finally:
            plt.close(fig)
        written.append(path)

    fig = plt.figure(figsize=(8, 7))
    axes = fig.add_subplot(projection='3d')
    reference = trials[names[0]].reference_position
    axes.plot(reference[:, 1], reference[:, 0], reference[:, 2], '--', color='grey',
              label='desired')
    for n in names:
        p = trials[n].position
        axes.plot(p[:, 1], p[:, 0], p[:, 2], color=COLORS[n], lw=0.8, label=n)
    axes.set(xlabel='east y [m]', ylabel='north x [m]', zlabel='depth z [m]',
             title='Fig. 4: spiral tracking under disturbance')
    axes.invert_zaxis()
    axes.legend()
    save(fig, 'fig4_paths.png')

    def windowed(trial: Trial) -> np.ndarray:
        inside: np.ndarray = (trial.t >= window[0]) & (trial.t <= window[1])
        return inside

    fig, axes_list = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for k, label in enumerate(('x_e [m]', 'y_e [m]', 'z_e [m]')):
        for n in names:
            w = windowed(trials[n])
            axes_list[k].plot(trials[n].t[w], trials[n].inertial_error[w, k], color=COLORS[n],
                              lw=0.7, label=n)
        axes_list[k].set_ylabel(label)
    axes_list[0].set_title('Fig. 5: position errors (NED)')
    axes_list[0].legend(ncol=4)
    axes_list[-1].set_xlabel('t [s]')
    save(fig, 'fig5_position_errors.png')

    fig, axes_list = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for k, (label, column) in enumerate((('theta_e [deg]', 0), ('psi_e [deg]', 1))):
        for n in names:
            w = windowed(trials[n])
            axes_list[k].plot(trials[n].t[w], np.degrees(trials[n].attitude_error[w, column]),
                              color=COLORS[n], lw=0.7, label=n)
        axes_list[k].set_ylabel(label)
    axes_list[0].set_title('Fig. 6: attitude errors against the path angles')
    axes_list[0].legend(ncol=4)
    axes_list[-1].set_xlabel('t [s]')
    save(fig, 'fig6_attitude_errors.png')

    # The seed's Figure 7 shows LARC and ARC; a comparison without either shows what it flew.
    shown: list[str] = ([n for n in ('LARC', 'ARC') if n in bags]
                        or [n for n in CONTROLLERS if n in bags])
    fig, axes_grid = plt.subplots(3, len(shown), figsize=(6 * len(shown), 8), sharex=True,
                                  squeeze=False)
    for column, n in enumerate(shown):
        t, tau = read_commands(bags[n])
        for k, label in enumerate(('tau1 [N]', 'tau2 [N m]', 'tau3 [N m]')):
            axes_grid[k, column].plot(t, tau[:, k], color=COLORS[n], lw=0.6)
            axes_grid[k, column].set_ylabel(label)
        panel = 'abcd'[column]
        axes_grid[0, column].set_title(f'Fig. 7 ({panel}): control inputs, {n}')
        axes_grid[-1, column].set_xlabel('t [s]')
    save(fig, 'fig7_control_inputs.png')
    return written


def write_table3(document: dict[str, Any], out_dir: Path, *, overwrite: bool) -> list[Path]:
    """Write ``table3.json`` (exactly the documented keys) and ``table3.md``."""
    json_path, md_path = out_dir / 'table3.json', out_dir / 'table3.md'

    def dump_json(path: Path) -> None:
        path.write_text(json.dumps(document, indent=2) + '\n', encoding='utf-8')

    def dump_md(path: Path) -> None:
        path.write_text(table3_markdown(document), encoding='utf-8')

    write_atomically(json_path, dump_json, overwrite=overwrite)
    write_atomically(md_path, dump_md, overwrite=overwrite)
    return [json_path, md_path]
