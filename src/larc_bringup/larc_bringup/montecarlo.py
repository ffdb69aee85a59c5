"""
Monte Carlo robustness campaigns: many drawn trials, each ARC, LARC k = 1..K, RC and PID.

A trial (:func:`fly_trial_set`) draws its vehicle, sea, sensor, latency, start and cage
(:mod:`larc_bringup.draws`), then flies on the embedded runner: ARC (LARC at k = 0), LARC
at k = 1..K, each learning in memory from the previous trial's record, then RC and PID.
Each flight is scored by its Table 3 totals over the window from ``window_start`` to the
route's end. A flight that leaves the model's domain (diverged), saturates an actuator in
nearly every step, or whose inputs are refused is reported with its reason, never dropped.

Trials are independent jobs on a :class:`concurrent.futures.Executor`: a local process pool
or a Dask cluster's (:mod:`larc_bringup.executors`); results are gathered by index, so the
numbers depend on the seed only. Bags stay off disk unless asked for.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import as_completed, Executor
from dataclasses import dataclass, field
import functools
import math
from pathlib import Path
import time
from typing import Any

from auv_sim_node.config import NODE_NAME as SIM_NODE
from auv_sim_node.config import SCHEMA as SIM_SCHEMA
from auv_sim_node.plant import PlantError
from ilc_learner.learning import learn_from_trial
from ilc_learner.metrics import trial_metrics
from ilc_learner.trial import Trial
from ilc_learner.update import DEFAULT_LEAD_S, QFilter
from larc_bringup.draws import (
    BaseScenario,
    check_envelope,
    draw_trial,
    DrawRanges,
    FLIGHTS,
    TrialDraw,
)
from larc_bringup.lockstep_runner import run_trial, TrialResult
from larc_bringup.stack import CONFIG_FILES, CONTROLLER_PARAMS, GUIDANCE_PARAMS, SIM_PARAMS
from larc_bringup.trial_inputs import load_all_parameters, load_trial_inputs, TrialSettings
from larc_common import kernels
from larc_common.errors import UserError
from larc_common.files import write_atomically
from larc_common.params import ParameterError, ParamValue
from larc_dynamics_ctrl.config import NODE_NAME as CONTROLLER_NODE
from larc_dynamics_ctrl.config import SCHEMA as CONTROLLER_SCHEMA
from larc_guidance.config import GUIDANCE_NODE, GUIDANCE_SCHEMA
from larc_guidance.profile import FeedforwardProfile, save_profile
from larc_guidance.trajectory import Trajectory
import numpy as np
import yaml

CONTROLLERS = ('larc', 'arc', 'rc', 'pid')
"""What a campaign can fly; LARC needs ARC (k = 0 is the trial it first learns from)."""
LEARNING_GAIN = 1.0
"""``L_s`` of the campaigns: the largest gain that overshoots no error component the loop
answers one to one. Guidance adds the feedforward to the path error, so on any route a slow
offset comes back as the same error (gain 1 at DC, whatever the speed or curvature); with
the phase lead aligning the disturbance band, the loop there answers with a gain ``g`` in
(0, 1], and one iteration leaves ``|1 - L_s g|`` of each repeatable component: 0 at DC and
at most ``1 - g`` elsewhere for ``L_s`` = 1, against ``1 - 0.7 g`` for the seed
reproduction's 0.7 (``ilc_learner.update.DEFAULT_GAIN``, kept there for Table 3). Above 1,
slow components overshoot and alternate from run to run, and noise is amplified.
Measured across drawn vehicles, seas, sensors, latencies and cages: doc/montecarlo.md."""
SATURATED_FRACTION = 0.95
"""An actuator saturated in at least this fraction of a flight's steps: "saturated
throughout", the flight is reported failed (its error measures the limit, not the law)."""


@dataclass(frozen=True)
class CampaignSpec:
    """
    What every trial of a campaign shares.

    Attributes
    ----------
    config_dir
        Directory with the three parameter files the draws vary around.
    seed
        The campaign's seed ``S``.
    iterations
        Learning iterations ``K``.
    controllers
        Subset of :data:`CONTROLLERS`, in any order.
    window_start
        Start of the metrics window [s]; it ends with the route.
    ranges
        The draws' spread.
    gain, lead, q_filter
        The learning function of eq. (4).
    bags
        Directory for each trial's bags and profiles, or None to keep nothing on disk.
    dt
        Profile grid spacing [s] (the control step).
    latency_known
        Configure the controllers for each trial's drawn latency (ARC and RC predict it,
        PID is rated for it), as a vehicle's are for its measured one; False (the default)
        leaves it unknown to them, like the drawn damping.
    kernels
        The cores' backend in each worker (:func:`larc_common.kernels.use`): ``interpreted``
        or ``compiled``, which give the same numbers.

    """

    config_dir: Path
    seed: int
    iterations: int
    controllers: tuple[str, ...] = CONTROLLERS
    window_start: float = 100.0
    ranges: DrawRanges = field(default_factory=DrawRanges)
    gain: float = LEARNING_GAIN
    lead: float = DEFAULT_LEAD_S
    q_filter: str = 'unity'
    bags: Path | None = None
    dt: float = 0.01
    latency_known: bool = False
    kernels: str = 'interpreted'

    def __post_init__(self) -> None:
        if self.kernels not in kernels.BACKENDS:
            raise ValueError(f'kernels must be one of {kernels.BACKENDS}, got {self.kernels!r}')
        unknown = set(self.controllers) - set(CONTROLLERS)
        if unknown or not self.controllers:
            raise ValueError(f'controllers must be a subset of {CONTROLLERS}, got '
                             f'{self.controllers}')
        if self.iterations < 0:
            raise ValueError(f'iterations must be >= 0, got {self.iterations}')

    @property
    def flies(self) -> tuple[str, ...]:
        """Return the controllers flown, in flight order (LARC implies ARC)."""
        chosen = set(self.controllers) | ({'arc'} if 'larc' in self.controllers else set())
        return tuple(name for name in ('arc', 'larc', 'rc', 'pid') if name in chosen)

    def describe(self) -> dict[str, Any]:
        """Return the settings as a JSON object, for the campaign's record."""
        return {'config_dir': str(self.config_dir), 'iterations': self.iterations,
                'controllers': list(self.flies), 'window_start_s': self.window_start,
                'ranges': self.ranges.describe(),
                'learning': {'gain': self.gain, 'lead_s': self.lead,
                             'q_filter': self.q_filter},
                'bags': None if self.bags is None else str(self.bags),
                'latency_known': self.latency_known, 'kernels': self.kernels}


@functools.lru_cache(maxsize=4)
def base_scenario(config_dir: Path) -> BaseScenario:
    """Return what the draws vary around, from ``config_dir``'s files (cached per process)."""
    sim, guidance, controller = load_all_parameters(
        (SIM_SCHEMA, config_dir / SIM_PARAMS, SIM_NODE),
        (GUIDANCE_SCHEMA, config_dir / GUIDANCE_PARAMS, GUIDANCE_NODE),
        (CONTROLLER_SCHEMA, config_dir / CONTROLLER_PARAMS, CONTROLLER_NODE))
    return BaseScenario.from_values(sim, guidance, controller)


def check_campaign(spec: CampaignSpec) -> float:
    """
    Refuse a campaign whose files no trial can fly; return the route's duration [s].

    Raises
    ------
    larc_common.params.ParameterError
        For a bad parameter file, or a metrics window that starts after the route ends.

    """
    missing = [name for name in CONFIG_FILES if not (spec.config_dir / name).is_file()]
    if missing:
        raise ParameterError(f'--config-dir {spec.config_dir} lacks ' + ', '.join(missing)
                             + '; pass a directory with ' + ', '.join(CONFIG_FILES))
    base = base_scenario(spec.config_dir)
    try:
        check_envelope(spec.ranges, base.nominal, base.amplitudes, base.thrust_max)
    except ValueError as exc:
        raise ParameterError(f'{spec.config_dir}: {exc}') from exc
    inputs = load_trial_inputs(_settings(spec, draw_trial(spec.seed, 0, base, spec.ranges),
                                         'arc'))
    duration = inputs.trajectory.duration
    if spec.window_start >= duration:
        raise ParameterError(f'the metrics window starts at {spec.window_start:g} s, after '
                             f'the route ends ({duration:.1f} s); choose an earlier start')
    return duration


def _settings(spec: CampaignSpec, draw: TrialDraw, controller: str,
              profile: FeedforwardProfile | None = None, bag: Path | None = None,
              iteration: int = 0) -> TrialSettings:
    config = spec.config_dir
    flight = FLIGHTS[controller] if controller != 'larc' else FLIGHTS['pid'] + iteration
    return TrialSettings(
        sim_config=config / SIM_PARAMS, guidance_config=config / GUIDANCE_PARAMS,
        controller_config=config / CONTROLLER_PARAMS,
        controller_type='arc' if controller == 'larc' else controller, profile=profile,
        bag=bag, sim_overrides=draw.sim_overrides(flight),
        guidance_overrides=draw.guidance_overrides(),
        command_delay_steps=draw.command_delay_steps,
        actuator_time_constant=draw.actuator_time_constant,
        latency_known=spec.latency_known)


class FlightFailedError(UserError, RuntimeError):
    """A flight that yields no score; the message is the reason the campaign records."""


def _score(result: TrialResult, window: tuple[float, float]) -> dict[str, float]:
    steps = result.steps + 1
    worst = max(result.saturated_steps)
    if worst >= SATURATED_FRACTION * steps:
        channel = ('surge', 'pitch', 'yaw')[result.saturated_steps.index(worst)]
        share = 100.0 * worst / steps
        raise FlightFailedError(f'saturated throughout: the {channel} actuator was on its '
                                f'limit in {share:.1f} % of the steps')
    assert result.trial is not None
    metrics = trial_metrics(result.trial, window)
    mae, mse = float(metrics['mae']['total']), float(metrics['mse']['total'])
    if not (math.isfinite(mae) and math.isfinite(mse)):
        raise FlightFailedError('diverged: the tracking error is not finite')
    return {'mae': mae, 'mse': mse}


def _fly(settings: TrialSettings, window: tuple[float, float]
         ) -> tuple[Trial, dict[str, float]]:
    try:
        result = run_trial(settings, collect=True)
    except UserError as exc:
        kind = 'diverged' if isinstance(exc, PlantError) else 'refused'
        raise FlightFailedError(f'{kind}: {exc}') from exc
    assert result.trial is not None
    return result.trial, _score(result, window)


def fly_trial_set(spec: CampaignSpec, index: int) -> dict[str, Any]:
    """
    Fly trial ``index`` of the campaign: every controller, LARC at each iteration.

    Returns the trial's entry of ``montecarlo.json``: ``index``, ``draw``, ``results``
    (``ARC``, ``RC``, ``PID``: ``{"mae", "mse"}`` totals; ``LARC``: a list of ``{"k",
    "mae", "mse"}``), ``failed`` (``{"controller", "reason"}``, LARC's with its ``k``) and
    the wall time ``wall_s``.
    """
    # In this worker, whichever executor started it. The worker keeps the backend: a
    # campaign's trials share it, and a process runs one backend at a time.
    kernels.use(spec.kernels)
    start = time.perf_counter()
    draw = draw_trial(spec.seed, index, base_scenario(spec.config_dir), spec.ranges)
    results: dict[str, Any] = {}
    failed: list[dict[str, Any]] = []
    trial_dir = None if spec.bags is None else spec.bags / f'trial_{index:04d}'
    if trial_dir is not None:
        write_trial_parameters(spec.config_dir, draw, trial_dir / 'params',
                               latency_known=spec.latency_known)

    def bag(label: str) -> Path | None:
        return None if trial_dir is None else trial_dir / label

    trajectory: Trajectory | None = None  # the drawn route, as every flight flies it
    arc_trial: Trial | None = None
    for controller in spec.flies:
        if controller == 'larc':
            continue
        settings = _settings(spec, draw, controller, bag=bag(controller))
        try:
            if trajectory is None:
                trajectory = load_trial_inputs(settings).trajectory
            trial, score = _fly(settings, (spec.window_start, trajectory.duration))
        except (FlightFailedError, UserError) as exc:
            failed.append({'controller': controller.upper(), 'reason': _reason(exc)})
            continue
        results[controller.upper()] = score
        if controller == 'arc':
            arc_trial = trial
            if 'larc' in spec.flies:
                results['LARC'] = _learning(spec, draw, arc_trial, trajectory, bag,
                                            trial_dir, failed)
    if 'larc' in spec.flies and arc_trial is None:
        results['LARC'] = []
        failed.append({'controller': 'LARC', 'k': 1,
                       'reason': 'not flown: no ARC trial to learn from'})
    order = {'ARC': 0, 'LARC': 1, 'RC': 2, 'PID': 3}
    return {'index': index, 'draw': draw.describe(),
            'results': dict(sorted(results.items(), key=lambda item: order[item[0]])),
            'failed': failed, 'wall_s': time.perf_counter() - start}


def _set(parameters: dict[str, Any], name: str, value: ParamValue) -> None:
    *sections, key = name.split('.')
    for section in sections:
        parameters = parameters.setdefault(section, {})
    parameters[key] = list(value) if isinstance(value, tuple) else value


def write_trial_parameters(config_dir: Path, draw: TrialDraw, directory: Path, *,
                           latency_known: bool = False) -> None:
    """
    Write the three parameter files of ``draw`` into ``directory``.

    The campaign's files with the draw set in them, the controllers' ``latency.*`` as the
    campaign configured them (the draw's with ``latency_known``, the file's otherwise), so
    that ``run_sil.sh --config-dir --latency-unknown`` (either backend; the option keeps that
    ``latency.*``) or ``learn --config`` reproduces a trial from its recording alone.
    """
    directory.mkdir(parents=True, exist_ok=False)
    sim_values: dict[str, ParamValue] = {
        **draw.sim_overrides(), 'command_delay_steps': draw.command_delay_steps,
        'actuator_time_constant': draw.actuator_time_constant}
    controller_values: dict[str, ParamValue] = {
        'latency.command_delay_steps': draw.command_delay_steps,
        'latency.actuator_time_constant': draw.actuator_time_constant} if latency_known else {}
    for name, node, values in ((SIM_PARAMS, SIM_NODE, sim_values),
                               (GUIDANCE_PARAMS, '/**', draw.guidance_overrides()),
                               (CONTROLLER_PARAMS, CONTROLLER_NODE, controller_values)):
        document = yaml.safe_load((config_dir / name).read_text(encoding='utf-8'))
        parameters = document[node]['ros__parameters']
        for key, value in values.items():
            _set(parameters, key, value)
        header = (f'# Monte Carlo trial {draw.index}: {config_dir / name} with the '
                  "trial's draw set in it (ARC's flight; flight f has sensor_noise.seed + f, "
                  'larc_bringup.draws.FLIGHTS).\n')
        write_atomically(directory / name, functools.partial(
            _write_text, header + yaml.safe_dump(document, sort_keys=False)))


def _write_text(text: str, path: Path) -> None:
    path.write_text(text, encoding='utf-8')


def _reason(exc: BaseException) -> str:
    if isinstance(exc, FlightFailedError):
        return str(exc)
    return f'refused: {exc}'


def _learning(spec: CampaignSpec, draw: TrialDraw, previous_trial: Trial,
              trajectory: Trajectory, bag: Callable[[str], Path | None],
              trial_dir: Path | None, failed: list[dict[str, Any]]) -> list[dict[str, Any]]:
    curve: list[dict[str, Any]] = []
    profile: FeedforwardProfile | None = None
    window = (spec.window_start, trajectory.duration)
    for k in range(1, spec.iterations + 1):
        try:
            profile, _ = learn_from_trial(
                previous_trial, trajectory, profile, gain=spec.gain,
                q_filter=QFilter(spec.q_filter), dt=spec.dt, lead=spec.lead, window=window,
                source_bag=str(bag(f'larc_k{k - 1}' if k > 1 else 'arc') or ''))
            if trial_dir is not None:
                trial_dir.mkdir(parents=True, exist_ok=True)
                save_profile(trial_dir / f'k{k}.profile.csv', profile, overwrite=False)
            previous_trial, score = _fly(
                _settings(spec, draw, 'larc', profile=profile, bag=bag(f'larc_k{k}'),
                          iteration=k), window)
        except (FlightFailedError, UserError) as exc:
            failed.append({'controller': 'LARC', 'k': k, 'reason': _reason(exc)})
            break
        curve.append({'k': k, **score})
    return curve


def run_campaign(spec: CampaignSpec, trials: int, executor: Executor, *,
                 on_trial: Callable[[dict[str, Any], int, int], None] | None = None
                 ) -> list[dict[str, Any]]:
    """
    Fly trials ``0..trials-1`` on ``executor``; return their entries sorted by index.

    ``on_trial(entry, done, trials)`` is called as each trial completes, in completion order.
    """
    futures = [executor.submit(fly_trial_set, spec, index) for index in range(trials)]
    entries = []
    for done, future in enumerate(as_completed(futures), start=1):
        entry = future.result()
        entries.append(entry)
        if on_trial is not None:
            on_trial(entry, done, trials)
    return sorted(entries, key=lambda entry: int(entry['index']))


def _percentiles(values: Sequence[float]) -> dict[str, float] | None:
    if not values:
        return None
    p10, p25, p50, p75, p90 = np.percentile(np.asarray(values), [10, 25, 50, 75, 90])
    return {'n': len(values), 'median': float(p50), 'p10': float(p10), 'p25': float(p25),
            'p75': float(p75), 'p90': float(p90)}


def totals(entries: Iterable[Mapping[str, Any]], iterations: int
           ) -> dict[str, dict[str, list[float]]]:
    """Return the MAE and MSE totals of each controller, LARC by iteration (``LARC k=1``)."""
    table: dict[str, dict[str, list[float]]] = {}
    names = ['ARC', *(f'LARC k={k}' for k in range(1, iterations + 1)), 'RC', 'PID']
    for name in names:
        table[name] = {'mae': [], 'mse': []}
    for entry in entries:
        results = entry['results']
        for name in ('ARC', 'RC', 'PID'):
            if name in results:
                for kind in ('mae', 'mse'):
                    table[name][kind].append(float(results[name][kind]))
        for row in results.get('LARC', []):
            k = row['k']
            for kind in ('mae', 'mse'):
                table[f'LARC k={k}'][kind].append(float(row[kind]))
    return {name: values for name, values in table.items() if values['mae']}


def summarize(entries: Sequence[Mapping[str, Any]], iterations: int) -> dict[str, Any]:
    """
    Return the campaign's ``summary``: spreads of the totals, learning, failures, goals.

    ``learning`` has, per k, the median reduction of each total against ARC over the
    trials that flew both, and the fraction of trials in which LARC at k beats ARC (lower
    total MAE); ``worst_step`` is the largest increase of total MAE from one iteration to
    the next (k = 0 is ARC) over every trial, and ``steps_worse_than_5pct`` counts them.
    """
    spreads = {name: {kind: _percentiles(values[kind]) for kind in ('mae', 'mse')}
               for name, values in totals(entries, iterations).items()}
    learning = []
    worst_step, worse_steps, steps = -math.inf, 0, 0
    for k in range(1, iterations + 1):
        reductions: dict[str, list[float]] = {'mae': [], 'mse': []}
        beats = 0
        for entry in entries:
            results = entry['results']
            rows = {row['k']: row for row in results.get('LARC', [])}
            if 'ARC' not in results or k not in rows:
                continue
            for kind in ('mae', 'mse'):
                reductions[kind].append(1.0 - rows[k][kind] / results['ARC'][kind])
            beats += rows[k]['mae'] < results['ARC']['mae']
            before = results['ARC']['mae'] if k == 1 else rows[k - 1]['mae']
            change = rows[k]['mae'] / before - 1.0
            worst_step = max(worst_step, change)
            worse_steps += change > 0.05
            steps += 1
        n = len(reductions['mae'])
        learning.append({
            'k': k, 'trials': n,
            'median_reduction_mae': float(np.median(reductions['mae'])) if n else None,
            'median_reduction_mse': float(np.median(reductions['mse'])) if n else None,
            'beats_arc_fraction': beats / n if n else None})
    failures: dict[str, int] = {}
    for entry in entries:
        for failure in entry['failed']:
            failures[failure['controller']] = failures.get(failure['controller'], 0) + 1
    summary: dict[str, Any] = {
        'trials': len(entries), 'totals': spreads, 'learning': learning,
        'worst_step': None if steps == 0 else worst_step,
        'steps_worse_than_5pct': worse_steps, 'learning_steps': steps,
        'failures': failures}
    summary['goals'] = goals(summary)
    return summary


GOALS = {'k1_beats_arc_fraction': 0.95, 'k1_median_reduction_mae': 0.342,
         'k1_median_reduction_mse': 0.556, 'k3_median_reduction_mae': 0.50,
         'k3_median_reduction_mse': 0.75, 'worst_step': 0.05}
"""Issue 12's targets: LARC k = 1 beats ARC in 95 % of trials; median reductions of the seed
(34.2 % MAE, 55.6 % MSE) at k = 1 and 50 % / 75 % by k = 3; no iteration 5 % worse."""


def goals(summary: Mapping[str, Any]) -> dict[str, Any]:
    """Return each target of :data:`GOALS` with the campaign's value and whether it is met."""
    by_k = {row['k']: row for row in summary['learning']}
    values: dict[str, float | None] = {
        'k1_beats_arc_fraction': by_k.get(1, {}).get('beats_arc_fraction'),
        'k1_median_reduction_mae': by_k.get(1, {}).get('median_reduction_mae'),
        'k1_median_reduction_mse': by_k.get(1, {}).get('median_reduction_mse'),
        'k3_median_reduction_mae': by_k.get(3, {}).get('median_reduction_mae'),
        'k3_median_reduction_mse': by_k.get(3, {}).get('median_reduction_mse'),
        'worst_step': summary['worst_step']}
    result = {}
    for name, target in GOALS.items():
        value = values[name]
        if value is None:
            result[name] = {'target': target, 'value': None, 'met': None}
            continue
        met = value <= target if name == 'worst_step' else value >= target
        result[name] = {'target': target, 'value': value, 'met': bool(met)}
    return result
