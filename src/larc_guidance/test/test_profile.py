"""The feedforward profile file: round trip, interpolation, and refusal of bad files."""

from bisect import bisect_right
from pathlib import Path

from larc_common.files import OutputExistsError
from larc_guidance.profile import (
    FeedforwardProfile,
    load_profile,
    profile_offset,
    profile_rate,
    profile_segment,
    ProfileError,
    ProfileMetadata,
    save_profile,
)
import numpy as np
import pytest

META = ProfileMetadata(iteration=2, trajectory_id='abc123', source_bag='runs/k1/bag',
                       learning_gain=0.35, q_filter={'kind': 'unity', 'cutoff_hz': 0.2},
                       created='2026-12-13T09:00:00Z', metrics={'mae_total': 1.25})


def _profile(n: int = 601) -> FeedforwardProfile:
    t = np.linspace(0.0, 60.0, n)
    return FeedforwardProfile(t, np.column_stack([np.sin(t), 0.1 * t, -np.cos(t)]), META)


def test_round_trip_keeps_values_and_metadata(tmp_path: Path) -> None:
    path = tmp_path / 'k2.profile.csv'
    save_profile(path, _profile())
    text = path.read_text()
    assert text.startswith('# larc-ilc-profile\n# format_version: 1\n')
    assert 't_s,along_m,cross_m,normal_m' in text  # human-readable table
    back = load_profile(path)
    assert back.metadata == META
    np.testing.assert_allclose(back.offsets, _profile().offsets, rtol=1e-8, atol=1e-9)


def test_linear_interpolation_and_zero_outside() -> None:
    profile = _profile()
    t = 12.345
    a, b = int(t / 0.1), int(t / 0.1) + 1
    w = (t - a * 0.1) / 0.1
    expected = (1 - w) * profile.offsets[a] + w * profile.offsets[b]
    assert profile.offset_at(t) == pytest.approx(tuple(expected), abs=1e-12)
    assert profile.offset_at(60.0) == pytest.approx(tuple(profile.offsets[-1]))
    assert profile.offset_at(60.01) == (0.0, 0.0, 0.0)
    # The slope of the segment: d/dt (sin t, 0.1 t, -cos t) to the grid's accuracy.
    assert profile.rate_at(t) == pytest.approx(
        tuple((profile.offsets[b] - profile.offsets[a]) / 0.1), abs=1e-9)
    assert profile.rate_at(t)[1] == pytest.approx(0.1, abs=1e-9)
    assert profile.rate_at(61.0) == (0.0, 0.0, 0.0)
    uneven = FeedforwardProfile(np.array([0.0, 1.0, 3.0]), np.array([[0, 0, 0], [1, 2, 3],
                                [3, 2, 1]], dtype=float), META)
    assert uneven.offset_at(2.0) == pytest.approx((2.0, 2.0, 2.0))


def test_existing_profile_is_not_overwritten_unless_asked(tmp_path: Path) -> None:
    path = tmp_path / 'p.csv'
    save_profile(path, _profile())
    with pytest.raises(OutputExistsError):
        save_profile(path, _profile(11))
    assert load_profile(path).times.size == 601
    save_profile(path, _profile(11), overwrite=True)
    assert load_profile(path).times.size == 11


@pytest.mark.parametrize('mutate, message', [
    (lambda s: 'hello\n' + s, 'not an ILC profile'),
    (lambda s: s.replace('format_version: 1', 'format_version: 9'), 'version 9'),
    (lambda s: s.replace('# iteration: 2\n', ''), 'corrupt metadata'),
    (lambda s: s.replace('t_s,along_m', 't,along'), 'must start with the header'),
    (lambda s: s + '61.0,1.0\n', 'corrupt table'),
    (lambda s: s + '1.0,1.0,1.0,1.0\n', 'increase strictly'),
    (lambda s: s[: len(s) // 2], 'corrupt table'),
])
def test_corrupt_profiles_are_refused(tmp_path: Path, mutate, message: str) -> None:
    path = tmp_path / 'p.csv'
    save_profile(path, _profile())
    path.write_text(mutate(path.read_text()))
    with pytest.raises(ProfileError, match=message):
        load_profile(path)


def test_missing_file_and_binary_garbage_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ProfileError, match='cannot read'):
        load_profile(tmp_path / 'none.csv')
    (tmp_path / 'bin').write_bytes(b'\x89PNG\xff\xfe')
    with pytest.raises(ProfileError, match=r'cannot read|not an ILC profile'):
        load_profile(tmp_path / 'bin')


def test_the_segment_of_a_grid_not_uniform_is_bisect_rights() -> None:
    rng = np.random.default_rng(4)
    times = np.cumsum(rng.uniform(0.001, 0.2, 400))
    t_list = times.tolist()
    probes = np.concatenate([rng.uniform(times[0] - 0.5, times[-1] + 0.5, 5000), times,
                             [times[0], times[-1], np.nextafter(times[-1], np.inf)]])
    for t in probes.tolist():
        expected = -1 if not t_list[0] <= t <= t_list[-1] else \
            min(bisect_right(t_list, t) - 1, len(t_list) - 2)
        assert profile_segment(t_list, False, t_list[0], 0.1, t) == expected
    # Each segment's value and slope: those of its two ends.
    offsets = rng.normal(size=(times.size, 3))
    rows = [tuple(row) for row in offsets.tolist()]
    index = profile_segment(t_list, False, t_list[0], 0.1, float(times[7] + 1e-4))
    assert index == 7
    assert profile_offset(t_list, rows, index, t_list[7]) == rows[7]
    span = t_list[8] - t_list[7]
    assert profile_rate(t_list, rows, index) == tuple(
        (b - a) / span for a, b in zip(rows[7], rows[8], strict=True))
    assert profile_offset(t_list, rows, -1, 0.0) == profile_rate(t_list, rows, -1) == (0.0,) * 3
