"""Trial progress: one line in place on a terminal, one line per 10 % of the route in a log."""

import io
from pathlib import Path

from larc_bringup.lockstep_runner import run_trial
from larc_bringup.progress import TrialProgress
from larc_bringup.trial_inputs import TrialSettings
import pytest

CONFIG = Path(__file__).resolve().parents[3] / 'config'


class FakeStream(io.StringIO):
    """A text stream that says whether it is a terminal."""

    def __init__(self, tty: bool) -> None:
        super().__init__()
        self.tty = tty

    def isatty(self) -> bool:
        return self.tty


def _report_like_the_runner(progress: TrialProgress, duration: float, steps: int) -> None:
    """Call ``progress`` as run_trial does for a route of ``steps`` steps of 0.01 s."""
    every = max(1, steps // 100)
    for k in range(1, steps + 1):
        if k % every == 0 or k == steps:
            progress(k * 0.01, duration)


def test_a_log_gets_one_line_per_tenth_of_the_route() -> None:
    stream = FakeStream(tty=False)
    with TrialProgress('ARC', stream) as progress:
        _report_like_the_runner(progress, 600.0, 60_000)
    lines = stream.getvalue().splitlines()
    assert lines == [f'  ARC: {60.0 * n:6.1f} / 600.0 s ({10 * n:3d} %)' for n in range(1, 11)]
    assert '\r' not in stream.getvalue()


@pytest.mark.parametrize('steps', [6000, 1234, 50])
def test_a_log_gets_ten_lines_whatever_the_route(steps: int) -> None:
    stream = FakeStream(tty=False)
    with TrialProgress('RC', stream) as progress:
        _report_like_the_runner(progress, steps * 0.01, steps)
    lines = stream.getvalue().splitlines()
    assert len(lines) == 10
    assert lines[-1].endswith('(100 %)')


def test_a_terminal_gets_one_line_updated_in_place_and_cleared() -> None:
    stream = FakeStream(tty=True)
    with TrialProgress('LARC', stream) as progress:
        _report_like_the_runner(progress, 600.0, 60_000)
        shown = stream.getvalue().split('\r')
        assert shown[0] == '' and len(shown) == 101  # 100 updates, no newline
        assert shown[50] == '  LARC:  300.0 / 600.0 s ( 50 %)'
        assert shown[-1] == '  LARC:  600.0 / 600.0 s (100 %)'
    written = stream.getvalue()
    assert '\n' not in written
    # The clearing blanks the longest line and returns to the start of the line.
    assert written.endswith('\r' + ' ' * len(shown[-1]) + '\r')


def test_a_terminal_line_that_shrinks_leaves_no_stale_characters() -> None:
    stream = FakeStream(tty=True)
    progress = TrialProgress('ARC', stream)
    progress(95.0, 100.0)
    progress(100.0, 1000.0)
    progress.close()
    first, second = stream.getvalue().split('\r')[1:3]
    assert len(second) >= len(first)
    assert second.rstrip() == '  ARC:  100.0 / 1000.0 s ( 10 %)'


def test_parallel_trials_on_a_terminal_write_lines() -> None:
    stream = FakeStream(tty=True)
    with TrialProgress('PID', stream, in_place=False) as progress:
        _report_like_the_runner(progress, 60.0, 6000)
    assert len(stream.getvalue().splitlines()) == 10 and '\r' not in stream.getvalue()


def test_run_trial_reports_every_hundredth_of_the_route_and_its_end(tmp_path: Path) -> None:
    guidance = (CONFIG / 'larc_guidance.yaml').read_text()
    for old, new in (('spiral_duration: 150.0', 'spiral_duration: 5.0'),
                     ('helix_duration: 450.0', 'helix_duration: 7.34')):
        assert old in guidance
        guidance = guidance.replace(old, new)
    (tmp_path / 'larc_guidance.yaml').write_text(guidance)
    calls: list[tuple[float, float]] = []
    result = run_trial(TrialSettings(sim_config=CONFIG / 'auv_sim.yaml',
                                     guidance_config=tmp_path / 'larc_guidance.yaml',
                                     controller_config=CONFIG / 'larc_dynamics_ctrl.yaml'),
                       progress=lambda t, duration: calls.append((t, duration)))
    assert result.steps == 1234
    times = [t for t, _ in calls]
    assert times == pytest.approx([0.12 * n for n in range(1, 103)] + [12.34])
    durations = {duration for _, duration in calls}
    assert len(durations) == 1 and durations.pop() == pytest.approx(12.34)
