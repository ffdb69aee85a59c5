"""
The ILC feedforward profile file, shared by guidance (reader) and the learner (writer).

A profile is the feedforward ``eta_ILC(t)`` of seed eq. (4): three Serret-Frenet offsets
(along-track, cross-track, normal) [m] on the trial timebase [s], in a plain-text file that a
person can read and plot and that loads without pickle: the line ``# larc-ilc-profile``, YAML
metadata behind ``# `` (:class:`ProfileMetadata`), then the CSV table
``t_s,along_m,cross_m,normal_m``. Profiles are written atomically and never overwrite an
existing file unless asked. The format in full: doc/guidance.md, section 2.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
import io
from pathlib import Path
from typing import Any

from larc_common import kernels
from larc_common.errors import UserError
from larc_common.files import write_atomically
import numpy as np
import yaml

MAGIC = 'larc-ilc-profile'
FORMAT_VERSION = 1
COLUMNS = ('t_s', 'along_m', 'cross_m', 'normal_m')


class ProfileError(UserError, ValueError):
    """A profile file is unreadable, corrupt, or made for another trajectory."""


@dataclass(frozen=True)
class ProfileMetadata:
    """
    What a profile records about its origin.

    Attributes
    ----------
    iteration
        ILC iteration index j of eq. (4): the profile to apply in trial j (1 after learning
        from the first trial).
    trajectory_id
        Identity of the trajectory the profile was learned on.
    source_bag
        The bag the last update learned from.
    learning_gain
        L_s of eq. (4).
    learning_lead
        Phase lead of the learning function L(s) = L_s e^(s lead) [s].
    q_filter
        Description of the Q-filter (kind and parameters).
    created
        ISO 8601 creation time (UTC).
    metrics
        Error metrics of the source trial, by name.

    """

    iteration: int
    trajectory_id: str
    source_bag: str = ''
    learning_gain: float = 0.0
    learning_lead: float = 0.0
    q_filter: dict[str, Any] = field(default_factory=dict)
    created: str = ''
    metrics: dict[str, float] = field(default_factory=dict)


class FeedforwardProfile:
    """
    ``eta_ILC(t)`` on a strictly increasing time grid, linearly interpolated.

    Outside the grid the feedforward is zero ("no profile there"). On a uniform grid the
    lookup is O(1), which keeps it off the cost of the guidance step.
    """

    def __init__(self, times: np.ndarray, offsets: np.ndarray, metadata: ProfileMetadata):
        times = np.asarray(times, dtype=float)
        offsets = np.asarray(offsets, dtype=float)
        if times.ndim != 1 or offsets.shape != (times.size, 3) or times.size < 2:
            raise ProfileError(f'a profile needs N >= 2 times and N x 3 offsets, got '
                               f'{times.shape} and {offsets.shape}')
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(offsets))):
            raise ProfileError('profile values must be finite')
        steps = np.diff(times)
        if np.any(steps <= 0.0):
            raise ProfileError('profile times must increase strictly')
        self.times = times
        self.offsets = offsets
        self.metadata = metadata
        # As floats and tuples for the lookups of one step, made at the first (a flight as
        # one kernel reads the arrays: kernel_terms()).
        self._lists: tuple[list[float], list[tuple[float, ...]]] | None = None
        spacing = float(steps.mean())
        self._uniform = bool(np.allclose(steps, spacing, rtol=1e-9, atol=1e-12))
        self._t0, self._dt = float(times[0]), spacing

    @property
    def trajectory_id(self) -> str:
        """Identity of the trajectory the profile was learned on."""
        return self.metadata.trajectory_id

    def _segment(self, t: float) -> int:
        """Return the index of the grid segment holding ``t``, or -1 outside the grid."""
        return profile_segment(self._grid()[0], self._uniform, self._t0, self._dt, t)

    def offset_at(self, t: float) -> tuple[float, float, float]:
        """Return ``eta_ILC(t)`` [m] (along, cross, normal), zero outside the profile."""
        times, rows = self._grid()
        return profile_offset(times, rows, self._segment(t), t)

    def rate_at(self, t: float) -> tuple[float, float, float]:
        """Return ``d eta_ILC / dt`` at ``t`` [m/s]: the slope of the interpolated segment."""
        times, rows = self._grid()
        return profile_rate(times, rows, self._segment(t))

    def _grid(self) -> tuple[list[float], list[tuple[float, ...]]]:
        lists = self._lists
        if lists is None:
            lists = self._lists = (self.times.tolist(),
                                   [tuple(row) for row in self.offsets.tolist()])
        return lists

    def kernel_terms(self) -> tuple[np.ndarray, np.ndarray, bool, float, float]:
        """
        Return the grid as :func:`profile_segment` and the others take it, as arrays.

        The times [s], the offsets [m] (N x 3), whether the grid is uniform, its first time
        and its spacing [s].
        """
        return self.times, self.offsets, self._uniform, self._t0, self._dt

    def require_trajectory(self, trajectory_id: str, *, source: str) -> None:
        """Raise ProfileError unless the profile was made for ``trajectory_id``."""
        if self.trajectory_id != trajectory_id:
            raise ProfileError(
                f'{source} was learned on trajectory {self.trajectory_id}, but the current '
                f'trajectory is {trajectory_id}: a feedforward only fits the route it was '
                'learned on; learn a new profile for this route or start without one')


@kernels.helper
def profile_segment(times: Sequence[float], uniform: bool, t0: float, spacing: float,
                    t: float) -> int:
    """
    Return the index of the grid segment of ``times`` holding ``t``, or -1 outside the grid.

    On a uniform grid (first time ``t0``, step ``spacing``) by division, else by bisection
    (:func:`bisect.bisect_right`'s); the last segment holds the grid's end.
    """
    n = len(times)
    if not times[0] <= t <= times[n - 1]:
        return -1
    if uniform:
        index = int((t - t0) / spacing)
    else:
        lo, hi = 0, n
        while lo < hi:
            mid = (lo + hi) // 2
            if t < times[mid]:
                hi = mid
            else:
                lo = mid + 1
        index = lo - 1
    return index if index < n - 2 else n - 2


@kernels.helper
def profile_offset(times: Sequence[float], rows: Sequence[Sequence[float]], index: int,
                   t: float) -> tuple[float, float, float]:
    """Return the offset interpolated at ``t`` in segment ``index`` (-1: zero) [m]."""
    if index < 0:
        return (0.0, 0.0, 0.0)
    t_a, t_b = times[index], times[index + 1]
    w = (t - t_a) / (t_b - t_a)
    a, b = rows[index], rows[index + 1]
    return (a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2]))


@kernels.helper
def profile_rate(times: Sequence[float], rows: Sequence[Sequence[float]],
                 index: int) -> tuple[float, float, float]:
    """Return the slope of segment ``index`` (-1: zero) [m/s]."""
    if index < 0:
        return (0.0, 0.0, 0.0)
    span = times[index + 1] - times[index]
    a, b = rows[index], rows[index + 1]
    return ((b[0] - a[0]) / span, (b[1] - a[1]) / span, (b[2] - a[2]) / span)


def save_profile(path: str | Path, profile: FeedforwardProfile, *,
                 overwrite: bool = False) -> None:
    """
    Write ``profile`` to ``path`` atomically (the format: doc/guidance.md, section 2).

    Raises
    ------
    larc_common.files.OutputExistsError
        If ``path`` exists and ``overwrite`` is false.

    """
    meta = profile.metadata
    document = {'format_version': FORMAT_VERSION, 'iteration': meta.iteration,
                'trajectory_id': meta.trajectory_id, 'source_bag': meta.source_bag,
                'learning_gain': meta.learning_gain, 'learning_lead': meta.learning_lead,
                'q_filter': meta.q_filter,
                'created': meta.created, 'metrics': meta.metrics}
    text = io.StringIO()
    text.write(f'# {MAGIC}\n')
    for line in yaml.safe_dump(document, sort_keys=False).splitlines():
        text.write(f'# {line}\n')
    text.write(','.join(COLUMNS) + '\n')
    np.savetxt(text, np.column_stack([profile.times, profile.offsets]), delimiter=',',
               fmt='%.9g')

    def write(target: Path) -> None:
        target.write_text(text.getvalue(), encoding='utf-8')

    write_atomically(Path(path), write, overwrite=overwrite)


def load_profile(path: str | Path) -> FeedforwardProfile:
    """
    Read a profile file.

    Raises
    ------
    ProfileError
        If the file is missing, is not a profile, has an unsupported version, or its table
        is malformed.

    """
    path = Path(path)
    try:
        lines = path.read_text(encoding='utf-8').splitlines()
    except OSError as exc:
        raise ProfileError(f'cannot read profile {path}: {exc.strerror}; give a profile file '
                           'that learn or campaign.sh wrote') from exc
    except UnicodeDecodeError as exc:
        raise ProfileError(f'cannot read profile {path}: not UTF-8 text ({exc.reason}); give '
                           'a profile file that learn or campaign.sh wrote') from exc
    if not lines or lines[0].strip() != f'# {MAGIC}':
        raise ProfileError(f'{path} is not an ILC profile (its first line must be '
                           f'"# {MAGIC}")')
    header_end = next((i for i, line in enumerate(lines) if not line.startswith('#')), None)
    if header_end is None or lines[header_end].strip() != ','.join(COLUMNS):
        raise ProfileError(f'{path}: the table must start with the header '
                           + ','.join(COLUMNS))
    try:
        document = yaml.safe_load('\n'.join(line[2:] for line in lines[1:header_end]))
    except yaml.YAMLError as exc:
        raise ProfileError(f'{path}: corrupt metadata ({exc})') from exc
    if not isinstance(document, dict):
        raise ProfileError(f'{path}: corrupt metadata (expected a mapping)')
    version = document.get('format_version')
    if version != FORMAT_VERSION:
        raise ProfileError(f'{path}: format version {version!r} is not supported (this '
                           f'software reads version {FORMAT_VERSION})')
    try:
        metadata = ProfileMetadata(
            iteration=int(document['iteration']),
            trajectory_id=str(document['trajectory_id']),
            source_bag=str(document.get('source_bag', '')),
            learning_gain=float(document.get('learning_gain', 0.0)),
            learning_lead=float(document.get('learning_lead', 0.0)),
            q_filter=dict(document.get('q_filter') or {}),
            created=str(document.get('created', '')),
            metrics={str(k): float(v) for k, v in (document.get('metrics') or {}).items()})
    except (KeyError, TypeError, ValueError) as exc:
        raise ProfileError(f'{path}: corrupt metadata ({exc!r})') from exc
    body = '\n'.join(lines[header_end + 1:])
    try:
        table = np.loadtxt(io.StringIO(body), delimiter=',', ndmin=2)
    except ValueError as exc:
        raise ProfileError(f'{path}: corrupt table ({exc})') from exc
    if table.shape[1:] != (4,):
        raise ProfileError(f'{path}: corrupt table (every row needs 4 numbers)')
    try:
        return FeedforwardProfile(table[:, 0], table[:, 1:], metadata)
    except ProfileError as exc:
        raise ProfileError(f'{path}: {exc}') from exc
