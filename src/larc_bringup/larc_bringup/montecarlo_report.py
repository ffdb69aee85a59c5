"""
A Monte Carlo campaign's files: ``montecarlo.json``, ``montecarlo.md`` and two PNG figures.

Every file is written atomically; an existing one is replaced only with ``overwrite``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from larc_bringup.montecarlo import totals
from larc_bringup.report import COLORS
from larc_common.files import write_atomically

JSON_NAME, MARKDOWN_NAME = 'montecarlo.json', 'montecarlo.md'
TOTALS_FIGURE, LEARNING_FIGURE = 'montecarlo_totals.png', 'montecarlo_learning.png'
OUTPUTS = (JSON_NAME, MARKDOWN_NAME, TOTALS_FIGURE, LEARNING_FIGURE)


def _color(name: str) -> str:
    return COLORS['LARC' if name.startswith('LARC') else name]


def _fmt(value: float | None, percent: bool = False) -> str:
    if value is None:
        return 'n/a'
    return f'{100.0 * value:.1f} %' if percent else f'{value:.4f}'


def markdown(document: dict[str, Any]) -> str:
    """Return ``montecarlo.md``: the spreads, the learning curve, the goals, the failures."""
    summary = document['summary']
    settings = document['settings']
    controllers = ', '.join(settings['controllers'])
    lines = [
        '# Monte Carlo campaign: {} trials, seed {}'.format(
            summary['trials'], document['seed']),
        '',
        'Controllers {}, {} learning iterations; totals of Table 3 from {:g} s to the '
        "route's end; the drawn latency {} the controllers. Flown on {} in {:.1f} s.".format(
            controllers, settings['iterations'], settings['window_start_s'],
            'configures' if settings.get('latency_known') else 'is unknown to',
            document['executor'], document['wall_s']),
        '', '## Totals', '',
        '| controller | n | MAE median | MAE p10-p90 | MSE median | MSE p10-p90 |',
        '|---|---|---|---|---|---|']
    for name, spread in summary['totals'].items():
        mae, mse = spread['mae'], spread['mse']
        lines.append('| {} | {} | {:.4f} | {:.4f}-{:.4f} | {:.4f} | {:.4f}-{:.4f} |'.format(
            name, mae['n'], mae['median'], mae['p10'], mae['p90'], mse['median'], mse['p10'],
            mse['p90']))
    lines += ['', '## Learning against ARC', '',
              '| k | trials | median MAE reduction | median MSE reduction | beats ARC |',
              '|---|---|---|---|---|']
    for row in summary['learning']:
        lines.append('| {} | {} | {} | {} | {} |'.format(
            row['k'], row['trials'], _fmt(row['median_reduction_mae'], True),
            _fmt(row['median_reduction_mse'], True), _fmt(row['beats_arc_fraction'], True)))
    lines += ['', 'Largest increase of total MAE from one iteration to the next: {}; {} of '
              '{} iterations more than 5 % worse.'.format(
                  _fmt(summary['worst_step'], True), summary['steps_worse_than_5pct'],
                  summary['learning_steps']),
              '', '## Goals (issue 12)', '', '| goal | target | value | met |',
              '|---|---|---|---|']
    for name, goal in summary['goals'].items():
        met = 'n/a' if goal['met'] is None else ('yes' if goal['met'] else 'no')
        lines.append('| {} | {} | {} | {} |'.format(
            name, _fmt(goal['target'], True), _fmt(goal['value'], True), met))
    lines += ['', '## Failed flights', '']
    failures = [(entry['index'], failure) for entry in document['trials']
                for failure in entry['failed']]
    if not failures:
        lines.append('None.')
    for index, failure in failures:
        k = ' k = {}'.format(failure['k']) if 'k' in failure else ''
        lines.append('- trial {}, {}{}: {}'.format(index, failure['controller'], k,
                                                   failure['reason']))
    return '\n'.join(lines) + '\n'


def write_report(document: dict[str, Any], out: Path, *, overwrite: bool) -> list[Path]:
    """Write the JSON, the Markdown and both figures into ``out``; return their paths."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    written = []

    def text(name: str, content: str) -> None:
        def dump(path: Path) -> None:
            path.write_text(content, encoding='utf-8')
        write_atomically(out / name, dump, overwrite=overwrite)
        written.append(out / name)

    def figure(fig: Any, name: str) -> None:
        try:
            write_atomically(out / name, lambda p: fig.savefig(p, format='png', dpi=110),
                             overwrite=overwrite)
        finally:
            plt.close(fig)
        written.append(out / name)

    iterations = int(document['settings']['iterations'])
    table = totals(document['trials'], iterations)
    text(JSON_NAME, json.dumps(document, indent=1) + '\n')
    text(MARKDOWN_NAME, markdown(document))

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    names = list(table)
    for axis, kind, unit in ((axes[0], 'mae', 'total MAE [m + deg]'),
                             (axes[1], 'mse', 'total MSE [m^2 + deg^2]')):
        boxes = axis.boxplot([table[n][kind] for n in names], patch_artist=True)
        axis.set_xticks(range(1, len(names) + 1), names, rotation=30)
        for patch, name in zip(boxes['boxes'], names, strict=True):
            patch.set_facecolor(_color(name))
            patch.set_alpha(0.6)
        axis.set_ylabel(unit)
        axis.set_yscale('log')
        axis.grid(axis='y', alpha=0.3)
    trials = document['summary']['trials']
    fig.suptitle(f'Totals over {trials} trials')
    fig.tight_layout()
    figure(fig, TOTALS_FIGURE)

    import numpy as np
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    curve = ['ARC', *(f'LARC k={k}' for k in range(1, iterations + 1))]
    present = [(k, name) for k, name in enumerate(curve) if name in table]
    for axis, kind in ((axes[0], 'mae'), (axes[1], 'mse')):
        ks = [k for k, _ in present]
        quantiles = np.array([np.percentile(table[name][kind], [25, 50, 75])
                              for _, name in present]).reshape(-1, 3)
        axis.fill_between(ks, quantiles[:, 0], quantiles[:, 2], color=COLORS['LARC'],
                          alpha=0.25, label='25-75 %')
        axis.plot(ks, quantiles[:, 1], 'o-', color=COLORS['LARC'], label='median')
        axis.set_xticks(ks, [('0 (ARC)' if k == 0 else str(k)) for k in ks])
        axis.set_xlabel('learning iteration k')
        axis.set_ylabel(f'total {kind.upper()}')
        axis.grid(alpha=0.3)
        axis.legend()
    fig.suptitle('Learning curve')
    fig.tight_layout()
    figure(fig, LEARNING_FIGURE)
    return written
