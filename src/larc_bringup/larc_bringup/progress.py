"""
A trial's progress on a stream: one line updated in place on a terminal, ten lines in a log.

On a terminal the line is rewritten after a carriage return at every report and cleared at
the end; in a log, a pipe or CI a line is written each time the trial passes another 10 % of
the route.
"""

from __future__ import annotations

from types import TracebackType
from typing import TextIO, TypeVar

STEPS = 10
"""Lines a trial writes where the stream is not a terminal: one per 10 % of the route."""


_Line = TypeVar('_Line', bound='_LineInPlace')


class _LineInPlace:
    """One line on ``stream`` rewritten after a carriage return, cleared by :meth:`close`."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self._shown = 0  # characters of the line in place

    def _show(self, line: str) -> None:
        self.stream.write('\r' + line.ljust(self._shown))
        self.stream.flush()
        self._shown = len(line)

    def close(self) -> None:
        """Clear the line in place, so that what is printed next starts on a clean line."""
        if self._shown:
            self.stream.write('\r' + ' ' * self._shown + '\r')
            self.stream.flush()
            self._shown = 0

    def __enter__(self: _Line) -> _Line:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


class TrialProgress(_LineInPlace):
    """
    The ``progress(t, duration)`` callback of a trial, reporting on ``stream``.

    Parameters
    ----------
    label
        What the line names (``ARC``, ``trial k = 1``).
    stream
        Where to write (stderr).
    in_place
        Rewrite one line instead of writing ten; None: when ``stream`` is a terminal.
        Trials running in parallel on one terminal pass False, or they overwrite each
        other's line.

    """

    def __init__(self, label: str, stream: TextIO, *, in_place: bool | None = None) -> None:
        super().__init__(stream)
        self.label = label
        self.in_place = stream.isatty() if in_place is None else in_place
        self._steps_done = 0

    def __call__(self, t: float, duration: float) -> None:
        """Report trial time ``t`` of a route of ``duration`` [s]."""
        fraction = t / duration
        line = f'  {self.label}: {t:6.1f} / {duration:.1f} s ({100.0 * fraction:3.0f} %)'
        if self.in_place:
            self._show(line)
            return
        # The runner reports on its step grid: t may fall a rounding error short of a tenth.
        steps_done = int(fraction * STEPS + 1e-6)
        if steps_done > self._steps_done:
            self._steps_done = steps_done
            print(line, file=self.stream, flush=True)


class CampaignProgress(_LineInPlace):
    """
    A campaign's progress: one line in place on a terminal, one line per trial in a log.

    Parameters
    ----------
    stream
        The terminal (or pipe) for the line in place; where it is not a terminal, one line
        per completed trial is printed there instead.
    log
        A text file receiving one line per completed trial, or None.

    """

    def __init__(self, stream: TextIO, log: TextIO | None = None) -> None:
        super().__init__(stream)
        self.log = log
        self.in_place = stream.isatty()

    def trial(self, line: str, done: int, total: int, elapsed: float, failed: int) -> None:
        """Report a completed trial: its own ``line``, and the campaign's count so far."""
        if self.log is not None:
            print(line, file=self.log, flush=True)
        left = elapsed / done * (total - done)
        status = (f'  {done}/{total} trials, {failed} with failed flights, {elapsed:.0f} s, '
                  f'about {left:.0f} s left')
        if self.in_place:
            self._show(status)
        else:
            print(line, file=self.stream, flush=True)
