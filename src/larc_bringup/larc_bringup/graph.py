"""
Fly one trial through the ROS 2 node graph: every node its own OS process.

What ``run_sil.sh --backend ros`` does, for machines without ``ros2 launch`` (the Jazzy
wheels from the Python package registry have no launch or ros2cli): start the processes of
:func:`larc_bringup.stack.plan_stack`, each with its log in ``OUT/logs/<node>.log``; end
the trial when the trajectory publisher reports the route complete; stop the simulator
first, then the nodes with SIGINT (then SIGTERM, then SIGKILL) and the recorder last; name
every process that failed; and check that the bag holds every odometry message the
simulator published (a recorder that lost one fails the trial). A recorder killed by a
signal leaves a cut MCAP file in its staging directory: the complete chunks are recovered
into the trial's bag path (:mod:`larc_recording.recover`), and the failed trial says what
they hold. No ROS import: it only manages processes.
How the graph starts, steps and stops, and what a step costs: doc/graph.md.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
import importlib.util
import os
from pathlib import Path
import shlex
import shutil
import signal
import subprocess
import sys
import time
from typing import IO
import uuid

from auv_sim_node.loop_timing import LoopTimingSummary
from larc_bringup.stack import (
    CONFIG_FILES,
    NodeProcess,
    overrides_document,
    plan_stack,
    StackSettings,
)
from larc_common import topics
from larc_common.errors import UserError
from larc_common.files import OutputExistsError
from larc_recording.recover import BagRecoveryError, recover_bag
import yaml

_POLL_S = 0.05
_STOP_WAITS_S = (5.0, 3.0)  # after SIGINT, after SIGTERM; then SIGKILL
# After SIGINT: the recorder's drain (at most larc_recorder's DRAIN_LIMIT_S, 30 s) and
# closing a long trial's bag, which takes a while.
_RECORDER_STOP_WAITS_S = (45.0, 5.0)
_DRAIN_S = 0.3  # lets the recorder take the last messages in flight before it stops
TIMING_REPORT = 'auv_sim_node.timing.json'
"""The simulator's report of the loop's latency and late steps, beside the trial's logs."""


class GraphError(UserError, RuntimeError):
    """The trial in the graph failed; the message names each failed process and its log."""


@dataclass(frozen=True)
class GraphResult:
    """
    What a graph trial produced.

    Attributes
    ----------
    bag, logs
        The bag directory and the directory of the processes' logs.
    wall_s
        Wall-clock time from the first start to the last stop [s].
    cpu_s
        CPU time (user + system) of each process up to the route's end, by node name [s];
        where the time of a lockstep trial goes. Empty where ``/proc`` is not there.
    timing
        The loop's latency and late steps as the simulator saw them; None without the
        simulator (a vehicle trial).

    """

    bag: Path
    logs: Path
    wall_s: float
    cpu_s: dict[str, float]
    timing: LoopTimingSummary | None = None


def cpu_seconds(pid: int) -> float | None:
    """Return the user + system CPU time of process ``pid`` from ``/proc`` [s], or None."""
    try:
        fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    except (OSError, IndexError):
        return None
    # utime and stime are fields 14 and 15 of stat(5), 12 and 13 after the command name.
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def find_executable(process: NodeProcess) -> Path:
    """
    Return the program of ``process``: a console script beside this Python, or ``ros2 run``'s.

    Raises
    ------
    GraphError
        If neither place has it.

    """
    beside = Path(sys.executable).with_name(process.executable)
    if beside.is_file() and os.access(beside, os.X_OK):
        return beside
    for prefix in filter(None, os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)):
        candidate = Path(prefix) / 'lib' / process.package / process.executable
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return candidate
    raise GraphError(f'cannot find {process.package}/{process.executable}: run '
                     'scripts/setup.sh, or build and source the colcon workspace')


def command_line(process: NodeProcess, executable: Path, overrides: Path | None) -> list[str]:
    """Return the argv that starts ``process`` with its parameter files."""
    argv = [str(executable), *process.arguments, '--ros-args', '-r',
            f'__node:={process.name}']
    for path in process.params_files:
        argv += ['--params-file', str(path)]
    if overrides is not None:
        argv += ['--params-file', str(overrides)]
    return argv


class _Running:
    """A started process, its log file and what became of it."""

    def __init__(self, process: NodeProcess, popen: subprocess.Popen[bytes], log: Path,
                 log_file: IO[bytes]) -> None:
        self.process = process
        self.popen = popen
        self.log = log
        self.log_file = log_file
        self.escalated = ''

    def describe(self, logs_shown: Path) -> str:
        """One line: the process, its exit status and the last line of its log."""
        status = self.popen.returncode
        how = (f'was killed by {signal.Signals(-status).name}' if status is not None
               and status < 0 else f'exited with status {status}')
        if self.escalated:
            how += f' (it ignored {self.escalated})'
        last = _last_line(logs_shown / self.log.name)
        return (f'{self.process.name} {how}' + (f': {last}' if last else '')
                + f' (log: {logs_shown / self.log.name})')


def _last_line(path: Path) -> str:
    try:
        lines = path.read_text(encoding='utf-8', errors='replace').strip().splitlines()
    except OSError:
        return ''
    return lines[-1].strip() if lines else ''


def _stop(running: _Running, waits: Sequence[float], *, interrupted: bool = False) -> None:
    """Stop a process: SIGINT (unless sent already), SIGTERM, SIGKILL, waiting between."""
    popen = running.popen
    for sig, wait in zip((signal.SIGINT, signal.SIGTERM), waits, strict=True):
        if popen.poll() is not None:
            return
        # A second SIGINT would interrupt the node's own clean-up (rclpy passes it on as
        # KeyboardInterrupt), so each signal is sent once.
        if not (sig == signal.SIGINT and interrupted):
            popen.send_signal(sig)
        try:
            popen.wait(timeout=wait)
            return
        except subprocess.TimeoutExpired:
            running.escalated = sig.name
    if popen.poll() is None:
        popen.kill()
        popen.wait()
        running.escalated = 'SIGINT and SIGTERM'


def recover_killed_recorder(bag: Path, signal_name: str, since: float) -> str:
    """
    Recover the bag of a recorder killed by ``signal_name`` into ``bag``; return one line.

    The recorder's staging directory (``.NAME.partial-*`` beside ``bag``, the newest made at
    or after ``since`` [s, system clock]) is removed once its chunks are in ``bag``; when
    nothing can be recovered it is kept and the line says why the bag is lost.
    """
    head = f'recorder killed by {signal_name}'
    partials = [path for path in bag.parent.glob(f'.{bag.name}.partial-*')
                if path.stat().st_mtime >= since - 1.0]
    if not partials:
        return f'{head}; the bag is lost: it left no staging directory beside {bag}'
    partial = max(partials, key=lambda path: path.stat().st_mtime)
    try:
        recovered = recover_bag(partial, bag)
    except BagRecoveryError as exc:
        return f'{head}; {exc} (kept in {partial})'
    shutil.rmtree(partial)
    return f'{head}; {recovered.summary()}'


def bag_message_count(bag: Path, topic: str) -> int:
    """Return the count of ``topic`` (relative to /) in a bag's metadata; 0 if it is absent."""
    name = topic if topic.startswith('/') else f'/{topic}'
    info = yaml.safe_load((bag / 'metadata.yaml').read_text(encoding='utf-8'))
    for entry in info['rosbag2_bagfile_information']['topics_with_message_count']:
        if entry['topic_metadata']['name'] == name:
            return int(entry['message_count'])
    return 0


def check_odometry_recorded(bag: Path, published: int, logs: Path) -> None:
    """
    Raise unless the bag holds each of the ``published`` odometry messages.

    DDS may drop a sample on a loaded machine and repair it later; a repair that never
    came (its writer gone) or a recorder queue that overflowed would otherwise shorten
    the trial without a word, and the learner would learn from a gap.

    Raises
    ------
    GraphError
        Naming both counts and the recorder's log.

    """
    recorded = bag_message_count(bag, topics.ODOMETRY.name)
    log = logs / 'larc_recorder.log'
    if recorded != published:
        raise GraphError(f'the bag at {bag} holds {recorded} of the {published} odometry '
                         'messages the simulator published: the recorder lost '
                         f'{published - recorded} (see {log}); fly the trial again')


def run_graph(settings: StackSettings, *, say: Callable[[str], None] = print,
              timeout: float | None = None) -> GraphResult:
    """
    Fly one trial in the node graph and return its bag (see the module docstring).

    Raises
    ------
    larc_common.files.OutputExistsError
        If the bag directory exists.
    GraphError
        If a parameter file or a program is missing, a process failed or ignored its
        stop, or the route did not complete within ``timeout`` [s, wall clock]; when the
        recorder was killed, after what could be recovered of its bag is in place.

    """
    out = settings.bag
    if out.exists():
        raise OutputExistsError(f'{out} exists; choose another --out or remove the old trial')
    for name in CONFIG_FILES:
        if not (settings.config_dir / name).is_file():
            raise GraphError(f'{settings.config_dir / name} is not a file: --config-dir '
                             'needs ' + ', '.join(CONFIG_FILES))
    staging = out.parent / f'.{out.name}.run-{uuid.uuid4().hex[:8]}'
    logs = staging / 'logs'
    if not settings.vehicle:
        settings = replace(settings, timing_report=logs / TIMING_REPORT)
    plan = []
    for process in plan_stack(settings):
        absent = [m for m in process.requires if importlib.util.find_spec(m) is None]
        if absent:
            names = ', '.join(absent)
            say(f'graph: not starting {process.name}: {names} is not installed (the Jazzy '
                'wheels from the Python package registry lack it)')
            continue
        plan.append((process, find_executable(process)))

    out.parent.mkdir(parents=True, exist_ok=True)
    logs.mkdir(parents=True)
    env = {**os.environ, 'PYTHONUNBUFFERED': '1', 'RCUTILS_COLORIZED_OUTPUT': '0'}
    shown = out / 'logs'  # where the logs are once the trial is over
    running: list[_Running] = []
    failures: list[_Running] = []
    cpu: dict[str, float] = {}
    recovery = ''
    started_at = time.time()
    start = time.monotonic()
    complete = False
    interrupted = False
    try:
        for process, executable in plan:
            overrides = None
            if process.overrides:
                overrides = logs / f'{process.name}.params.yaml'
                overrides.write_text(yaml.safe_dump(overrides_document(process),
                                                    sort_keys=False), encoding='utf-8')
            argv = command_line(process, executable, overrides)
            log = logs / f'{process.name}.log'
            log_file = log.open('wb')
            say('graph: ' + shlex.join(argv))
            running.append(_Running(process, subprocess.Popen(
                argv, stdout=log_file, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                env=env, start_new_session=True), log, log_file))
        say(f'graph: {len(running)} processes started; logs in {shown}')
        while not complete and not failures:
            time.sleep(_POLL_S)
            for item in running:
                # Read while the process lives: /proc forgets it once it is reaped.
                seconds = cpu_seconds(item.popen.pid)
                if seconds is not None:
                    cpu[item.process.name] = seconds
                status = item.popen.poll()
                if status is None:
                    continue
                if item.process.role == 'done' and status == 0:
                    complete = True
                else:
                    failures.append(item)
            if timeout is not None and time.monotonic() - start > timeout and not complete:
                raise GraphError(f'the route did not complete within {timeout:g} s of wall '
                                 f'clock; logs in {shown}')
    except KeyboardInterrupt:
        interrupted = True
    finally:
        # The simulator first: on the wall clock it would otherwise fly the plant on the
        # last command, open loop, while the controller stops.
        simulators = [item for item in running if item.process.role == 'simulator']
        for item in simulators:
            if item.popen.poll() is None:
                item.popen.send_signal(signal.SIGINT)
            _stop(item, _STOP_WAITS_S, interrupted=True)
        nodes = [item for item in running if item.process.role in ('node', 'done')]
        recorders = [item for item in running if item.process.role == 'recorder']
        for item in nodes:
            if item.popen.poll() is None:
                item.popen.send_signal(signal.SIGINT)
        for item in nodes:
            _stop(item, _STOP_WAITS_S, interrupted=True)
        time.sleep(_DRAIN_S if recorders else 0.0)
        for item in recorders:
            _stop(item, _RECORDER_STOP_WAITS_S)
            status = item.popen.returncode
            if status is not None and status < 0 and not out.exists():
                recovery = recover_killed_recorder(out, signal.Signals(-status).name,
                                                   started_at)
                say(f'graph: {recovery}')
        for item in running:
            item.log_file.close()
            if item not in failures and (item.popen.returncode != 0 or item.escalated):
                failures.append(item)
        if out.exists():
            logs.rename(out / 'logs')
            staging.rmdir()
        else:
            staging.rename(out)
    wall = time.monotonic() - start
    if interrupted:
        raise GraphError(f'interrupted; the stack is stopped, logs in {shown}')
    if failures:
        raise GraphError('the trial failed: ' + '; '.join(
            [item.describe(shown) for item in failures] + ([recovery] if recovery else [])))
    if not (out / 'metadata.yaml').is_file():
        raise GraphError(f'the recorder wrote no bag at {out}; see {shown}')
    report = shown / TIMING_REPORT
    timing = LoopTimingSummary.read(report) if report.is_file() else None
    if timing is None and not settings.vehicle:
        raise GraphError(f'the simulator wrote no timing report at {report}; see its log in '
                         f'{shown}')
    if timing is not None:
        check_odometry_recorded(out, timing.odometry_published, shown)
    return GraphResult(bag=out, logs=shown, wall_s=wall, cpu_s=cpu, timing=timing)
