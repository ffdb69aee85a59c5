"""The trajectory publisher's trial clock."""

from larc_guidance.trial_clock import TrialClock
import pytest


def test_trial_time_runs_from_the_start_to_the_end() -> None:
    clock = TrialClock(600.0, start=0.0)
    assert clock.tick(0.0) == 0.0
    assert clock.tick(600.0 + 1e-9) == 600.0  # rounding past the end keeps the last sample
    assert not clock.complete
    assert clock.tick(600.01) is None and clock.complete


def test_first_tick_starts_the_trial_and_earlier_times_wait() -> None:
    clock = TrialClock(10.0)
    assert clock.tick(1234.5) == 0.0
    assert clock.tick(1239.5) == pytest.approx(5.0)
    late = TrialClock(10.0, start=100.0)
    assert late.tick(99.0) is None and not late.complete


def test_without_a_start_the_first_ready_tick_starts_the_trial() -> None:
    # A vehicle without sim time: the trial starts once the recorder listens.
    clock = TrialClock(10.0)
    assert clock.tick(50.0, ready=False) is None and clock.start is None
    assert clock.tick(51.0, ready=True) == 0.0
    assert clock.tick(52.0, ready=False) == pytest.approx(1.0)  # started: readiness is moot
    fixed = TrialClock(10.0, start=100.0)
    assert fixed.tick(101.0, ready=False) == pytest.approx(1.0)


def test_a_route_needs_a_duration() -> None:
    with pytest.raises(ValueError, match='positive'):
        TrialClock(0.0)
