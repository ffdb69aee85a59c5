"""The odometry fault model: fractions against the binomial law, seeds, the release order."""

import itertools
import math

from auv_sim_node.faults import OdometryFaultInjector, OdometryFaults
from larc_common.params import ParameterError
import pytest

N = 20000


def _fly(faults: OdometryFaults, n: int = N) -> tuple[OdometryFaultInjector, list]:
    injector: OdometryFaultInjector[int] = OdometryFaultInjector(faults, dt=0.01)
    return injector, [injector.offer(k) for k in range(n)]


def _within_binomial(count: int, n: int, p: float) -> bool:
    """Return whether ``count`` of ``n`` is within 5 standard deviations of ``n p``."""
    return abs(count - n * p) <= 5.0 * math.sqrt(n * p * (1.0 - p))


@pytest.mark.parametrize('p', [0.05, 0.1, 0.5])
def test_the_dropped_fraction_is_the_probability(p):
    injector, releases = _fly(OdometryFaults(drop=p, seed=7))
    published = [m for r in releases for m in r.messages]
    dropped = N - len(published)
    assert injector.counts.dropped == dropped
    assert _within_binomial(dropped, N, p)
    assert sorted(published) == published  # nothing delayed, nothing twice


def test_delays_and_duplicates_follow_their_probabilities():
    injector, releases = _fly(OdometryFaults(delay=0.1, duplicate=0.05, delay_steps=2, seed=3))
    counts = injector.counts
    late = sum(not r.on_time for r in releases)
    assert counts.delayed == late and _within_binomial(late, N, 0.1)
    assert _within_binomial(counts.duplicated, N, 0.05)
    published = [m for r in releases for m in r.messages]
    # A delayed state is lost when its due step's own state is late too.
    assert _within_binomial(counts.expired, counts.delayed, 0.1)
    # Every other state goes out, once or twice in a row, except those held at the end.
    assert len(set(published)) == N - counts.pending - counts.expired
    twice = sum(1 for a, b in itertools.pairwise(published) if a == b)
    assert counts.duplicated - counts.pending - counts.expired <= twice <= counts.duplicated
    assert len(published) == len(set(published)) + twice


def test_the_same_seed_gives_the_same_faults_and_another_seed_others():
    faults = OdometryFaults(drop=0.05, delay=0.05, duplicate=0.05, seed=11)
    first = [r.messages for r in _fly(faults, 2000)[1]]
    assert first == [r.messages for r in _fly(faults, 2000)[1]]
    other = OdometryFaults(drop=0.05, delay=0.05, duplicate=0.05, seed=12)
    assert first != [r.messages for r in _fly(other, 2000)[1]]


def test_duplicating_more_does_not_move_which_states_are_dropped():
    """Two draws per state, whatever the settings: one knob leaves the others' draws alone."""
    def dropped(faults: OdometryFaults) -> set[int]:
        sent = {m for r in _fly(faults, 5000)[1] for m in r.messages}
        return set(range(5000)) - sent
    assert dropped(OdometryFaults(drop=0.05, seed=5)) == dropped(
        OdometryFaults(drop=0.05, duplicate=0.5, seed=5))


@pytest.mark.parametrize('drop', [0.0, 0.2])
def test_a_delayed_state_arrives_exactly_its_steps_late_behind_that_steps_state(drop):
    steps, n = 3, 3000
    injector, releases = _fly(
        OdometryFaults(drop=drop, delay=0.3, delay_steps=steps, seed=2), n)
    released = []
    for k, release in enumerate(releases):
        if not release.on_time:
            assert release.messages == ()
            continue
        assert release.messages[0] == k  # the step's own state first
        late = list(release.messages[1:])
        # Stale data behind a newer stamp, exactly `steps` old.
        assert late == [k - steps] * len(late)
        released += late
    counts = injector.counts
    assert len(released) == counts.delayed - counts.expired - counts.pending
    assert len(released) > 300
    if drop == 0.0:
        # Every state missing on time was delayed: each is released at its due step if that
        # step's own state goes out, lost if not, held if the trial ended first.
        missing = [k for k, r in enumerate(releases) if not r.on_time]
        assert released == [k for k in missing if k + steps < n and releases[k + steps].on_time]
        assert counts.expired == sum(1 for k in missing
                                     if k + steps < n and not releases[k + steps].on_time)
        assert counts.pending == sum(1 for k in missing if k + steps >= n)


def test_duplicates_go_out_twice_in_a_row():
    _, releases = _fly(OdometryFaults(duplicate=0.3, seed=4), 1000)
    twice = [r.messages for r in releases if len(r.messages) == 2]
    assert twice and all(a == b for a, b in twice)
    assert all(r.on_time and 1 <= len(r.messages) <= 2 for r in releases)


def test_an_outage_drops_every_state_of_its_window():
    faults = OdometryFaults(outage_start=1.0, outage_duration=0.35)
    injector, releases = _fly(faults, 300)
    lost = [k for k, r in enumerate(releases) if not r.messages]
    assert lost == list(range(100, 135))
    assert injector.counts.dropped == 35
    assert injector.counts.summary() == ('odometry faults: 35 dropped, 0 delayed (0 of them '
                                         'lost, 0 still held), 0 duplicated, of 300 states')


def test_no_faults_publishes_each_state_once_on_time():
    faults = OdometryFaults()
    assert not faults.enabled
    _, releases = _fly(faults, 100)
    assert [r.messages for r in releases] == [(k,) for k in range(100)]


@pytest.mark.parametrize('settings, match', [
    ({'drop': 1.5}, 'faults.drop is a probability'),
    ({'duplicate': -0.1}, 'faults.duplicate is a probability'),
    ({'drop': 0.6, 'delay': 0.6}, 'must not exceed 1'),
    ({'delay_steps': 0}, 'delay_steps must be at least 1'),
    ({'outage_duration': math.nan}, 'outage_duration must be a time'),
])
def test_bad_settings_are_refused_in_one_line(settings, match):
    with pytest.raises(ParameterError, match=match) as raised:
        OdometryFaults(**settings)
    assert '\n' not in str(raised.value)
