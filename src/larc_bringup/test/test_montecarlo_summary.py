"""The campaign's summary from hand-made trial entries: spreads, learning, failures, goals."""

from larc_bringup.montecarlo import GOALS, summarize, totals
from larc_bringup.montecarlo_report import markdown
import pytest


def _entry(index, arc, larc, failed=()):
    results = {} if arc is None else {'ARC': {'mae': arc, 'mse': arc * arc}}
    results['LARC'] = [{'k': k, 'mae': v, 'mse': v * v} for k, v in enumerate(larc, start=1)]
    return {'index': index, 'draw': {}, 'results': results, 'failed': list(failed),
            'wall_s': 1.0}


ENTRIES = [
    _entry(0, 2.0, [1.0, 0.5, 0.4]),  # halves, then a quarter, then 0.2 of ARC
    _entry(1, 1.0, [0.8, 0.84, 0.6]),  # k = 2 is 5 % worse than k = 1
    _entry(2, 1.0, [1.2, 0.9, 0.5]),  # k = 1 loses to ARC by 20 %
    _entry(3, None, [], [{'controller': 'ARC', 'reason': 'diverged: ...'},
                         {'controller': 'LARC', 'k': 1, 'reason': 'not flown: ...'}]),
]


def test_learning_is_measured_against_each_trials_own_arc() -> None:
    summary = summarize(ENTRIES, 3)
    k1, k2, k3 = summary['learning']
    assert k1['trials'] == 3  # the trial without ARC counts nowhere
    assert k1['median_reduction_mae'] == pytest.approx(0.2)  # of 0.5, 0.2, -0.2
    assert k1['median_reduction_mse'] == pytest.approx(1.0 - 0.64)  # of 0.75, 0.36, -0.44
    assert k1['beats_arc_fraction'] == pytest.approx(2 / 3)
    assert k2['median_reduction_mae'] == pytest.approx(0.16)  # of 0.75, 0.16, 0.1
    assert k3['median_reduction_mae'] == pytest.approx(0.5)  # of 0.8, 0.4, 0.5
    # From one iteration to the next (k = 0 is ARC): the worst is ARC -> k = 1 of trial 2.
    assert summary['worst_step'] == pytest.approx(0.2)
    assert summary['steps_worse_than_5pct'] == 1  # 0.84 / 0.8 is 5 %: not more
    assert summary['learning_steps'] == 9
    assert summary['failures'] == {'ARC': 1, 'LARC': 1}
    assert summary['totals']['ARC']['mae']['n'] == 3
    assert summary['totals']['LARC k=2']['mae']['median'] == pytest.approx(0.84)


def test_goals_say_what_was_met() -> None:
    goals = summarize(ENTRIES, 3)['goals']
    assert set(goals) == set(GOALS)
    assert goals['k1_beats_arc_fraction'] == {'target': 0.95, 'value': pytest.approx(2 / 3),
                                              'met': False}
    assert goals['k3_median_reduction_mae']['met'] is True  # 0.5 >= 0.5
    assert goals['worst_step']['met'] is False
    first = [{**entry, 'results': {**entry['results'], 'LARC': entry['results']['LARC'][:1]}}
             for entry in ENTRIES]
    only_k1 = summarize(first, 1)['goals']
    assert only_k1['k3_median_reduction_mae'] == {'target': 0.5, 'value': None, 'met': None}


def test_the_report_lists_every_failed_flight_with_its_reason() -> None:
    document = {'seed': 1, 'trials': ENTRIES, 'summary': summarize(ENTRIES, 3),
                'executor': 'a local pool of 2 worker processes', 'wall_s': 10.0,
                'settings': {'controllers': ['arc', 'larc'], 'iterations': 3,
                             'window_start_s': 100.0}}
    text = markdown(document)
    assert '- trial 3, ARC: diverged: ...' in text
    assert '- trial 3, LARC k = 1: not flown: ...' in text
    assert '| k1_beats_arc_fraction | 95.0 % | 66.7 % | no |' in text
    assert list(totals(ENTRIES, 3)) == ['ARC', 'LARC k=1', 'LARC k=2', 'LARC k=3']
