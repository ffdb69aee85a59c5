"""The simulator's account of the loop: latencies, percentiles, late steps, the report."""

from pathlib import Path

from auv_sim_node.loop_timing import LoopTiming, LoopTimingSummary
import numpy as np
import pytest

DT_NS = 10_000_000


def test_latency_is_publication_to_first_command_of_the_same_stamp() -> None:
    timing = LoopTiming()
    latencies = np.linspace(0.001, 0.1, 100)  # 1 ms to 100 ms, uniform
    for k, latency in enumerate(latencies):
        sent = 10.0 + 0.01 * k
        timing.published(k * DT_NS, sent)
        timing.command(k * DT_NS, sent + latency)
        timing.command(k * DT_NS, sent + latency + 1.0)  # a duplicate counts once
        timing.stepped(k * DT_NS)
    summary = timing.summary()
    assert summary.answered == 100 and summary.steps == 100 and summary.late_steps == 0
    assert summary.latency_p50 == pytest.approx(np.percentile(latencies, 50.0), abs=1e-12)
    assert summary.latency_p99 == pytest.approx(np.percentile(latencies, 99.0), abs=1e-12)
    assert summary.latency_max == pytest.approx(0.1)


def test_a_step_with_an_older_command_or_none_is_late() -> None:
    timing = LoopTiming()
    timing.published(0, 0.0)
    timing.stepped(0)  # no command yet: late
    timing.published(DT_NS, 0.01)
    timing.command(0, 0.012)  # the answer to t = 0 arrives after t = 0.01 went out
    timing.stepped(DT_NS)  # late: the command is for t = 0
    timing.command(DT_NS, 0.013)
    timing.published(2 * DT_NS, 0.02)
    timing.stepped(2 * DT_NS)  # late again: the command for t = 0.02 is not in
    timing.command(2 * DT_NS, 0.021)
    timing.stepped(2 * DT_NS)  # in lockstep the step waits for it: on time
    summary = timing.summary()
    assert (summary.steps, summary.late_steps, summary.answered) == (4, 3, 3)
    assert summary.late_fraction == 0.75
    assert summary.latency_max == pytest.approx(0.012)
    assert 'late steps 3 of 4 (75.00 %)' in summary.line()


def test_a_step_from_a_withheld_state_is_late_even_on_a_command_of_its_stamp() -> None:
    timing = LoopTiming()
    # The state of t = 0.05 is withheld (an odometry fault); the controller's watchdog
    # sends a zero stamped 0.05 from the clock before the free step: no answer to it.
    timing.command(5 * DT_NS, 1.0)
    timing.stepped(5 * DT_NS, published=False)
    timing.published(6 * DT_NS, 1.01)
    timing.command(6 * DT_NS, 1.011)
    timing.stepped(6 * DT_NS)
    summary = timing.summary()
    assert (summary.steps, summary.late_steps, summary.answered) == (2, 1, 1)


def test_commands_for_odometry_never_published_or_long_gone_have_no_latency() -> None:
    timing = LoopTiming()
    timing.command(5 * DT_NS, 1.0)  # a watchdog's zero wrench, stamped on the node clock
    for k in range(1500):
        timing.published(k * DT_NS, 0.01 * k)
    timing.command(0, 20.0)  # beyond the 1000 kept stamps: forgotten, not a 20 s latency
    timing.command(1499 * DT_NS, 15.0)
    summary = timing.summary()
    assert summary.answered == 1 and summary.latency_max == pytest.approx(0.01)
    assert summary.odometry_published == 1500  # counted past the stamps kept for latency


def test_a_loop_without_answers_says_so() -> None:
    timing = LoopTiming()
    timing.published(0, 0.0)
    timing.stepped(0)
    summary = timing.summary()
    assert summary.latency_p50 is None
    assert summary.odometry_published == 1
    assert summary.line() == ('odometry-to-wrench latency: no command answered; late steps 1 '
                              'of 1 (100.00 %)')


def test_the_report_round_trips_and_is_written_whole(tmp_path: Path) -> None:
    summary = LoopTimingSummary(steps=6000, late_steps=12, answered=5990, latency_p50=0.002,
                                latency_p99=0.009, latency_max=0.03,
                                odometry_published=6001)
    path = tmp_path / 'timing.json'
    summary.write(path)
    assert LoopTimingSummary.read(path) == summary
    assert [p.name for p in tmp_path.iterdir()] == ['timing.json']
