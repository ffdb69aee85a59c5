"""
A live ROS 2 graph for the node tests: the nodes as processes, a probe node in this process.

Each :class:`RosGraph` runs in a DDS domain of its own, claimed through a lock file so that
two test sessions on one machine never share a domain, and restricted to this host. The
nodes run as their console scripts with ``--ros-args --params-file ...``, their output in
files under the test's ``tmp_path``; the probe node has its own rclpy Context and executor,
so nothing here touches rclpy's global context.

The test modules load this file by path (their ``test`` directories are not packages), after
``pytest.importorskip('rclpy')``: it imports rclpy at the top.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager, ExitStack
import fcntl
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Any, IO

from larc_common.rclpy_adapters import qos_profile
from larc_common.topics import TopicSpec
import pytest
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rcl_interfaces.srv import DescribeParameters
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
import yaml

__all__ = ['CONFIG', 'DISCOVERY_TIMEOUT_S', 'REPLY_TIMEOUT_S', 'DurabilityPolicy', 'Inbox',
           'NodeProcess', 'ParameterType', 'ReliabilityPolicy', 'RosGraph', 'claimed_domain',
           'executable', 'params_file', 'run_to_exit', 'shipped_parameter', 'shipped_without']

CONFIG = Path(__file__).resolve().parents[1] / 'config'
"""The shipped parameter files."""

DISCOVERY_TIMEOUT_S = 30.0
"""Wall-clock allowance for a node to start and be discovered on a loaded machine [s]."""

REPLY_TIMEOUT_S = 10.0
"""Wall-clock allowance for one answer of a running node [s]."""

_DOMAINS = range(150, 231)
_STOP_TIMEOUT_S = 10.0
_SETTLE_S = 0.3
_RESEND_PERIOD_S = 0.5


def executable(name: str) -> str:
    """Return the console script ``name``, next to this interpreter or on the PATH."""
    local = Path(sys.executable).parent / name
    found = str(local) if local.is_file() else shutil.which(name)
    if found is None:
        pytest.skip(f'{name} is not installed: run scripts/setup.sh')
    return found


@contextmanager
def claimed_domain(preferred: int) -> Iterator[int]:
    """Hold a ROS domain id of 150-230 for the block: ``preferred`` unless another holds it."""
    order = [preferred, *(d for d in _DOMAINS if d != preferred)]
    for domain in order:
        lock = (Path(tempfile.gettempdir()) / f'larc-test-ros-domain-{domain}.lock').open('w')
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            lock.close()
            continue
        try:
            yield domain
        finally:
            lock.close()
        return
    raise RuntimeError(f'every ROS domain of {_DOMAINS} is held by another test session')


@contextmanager
def _environment(values: Mapping[str, str]) -> Iterator[None]:
    saved = {name: os.environ.get(name) for name in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _ros_environment(domain: int, log_dir: Path) -> dict[str, str]:
    return {'ROS_DOMAIN_ID': str(domain), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
            'ROS_LOG_DIR': str(log_dir), 'PYTHONUNBUFFERED': '1'}


def params_file(directory: Path, node: str, values: Mapping[str, Any]) -> Path:
    """
    Write a parameter file with ``values`` in the node-qualified section ``/node``.

    Passed after a shipped file it overrides that file's ``node`` section (a ``-p`` override
    loses against a file's node section in rcl).
    """
    path = directory / f'{node}.override.yaml'
    path.write_text(yaml.safe_dump({f'/{node}': {'ros__parameters': dict(values)}}))
    return path


def shipped_without(directory: Path, file_name: str, *names: str) -> Path:
    """Write a copy of a shipped parameter file with parameters ``names`` (dotted) left out."""
    document = yaml.safe_load((CONFIG / file_name).read_text())
    for name in names:
        *parents, leaf = name.split('.')
        held = [section['ros__parameters'] for section in document.values()
                if _holds(section['ros__parameters'], parents, leaf)]
        assert len(held) == 1, f'{name} is not in exactly one section of {file_name}'
        tree = held[0]
        for key in parents:
            tree = tree[key]
        del tree[leaf]
    path = directory / f'without.{file_name}'
    path.write_text(yaml.safe_dump(document))
    return path


def _holds(tree: Any, parents: list[str], leaf: str) -> bool:
    for key in parents:
        tree = tree.get(key) if isinstance(tree, dict) else None
    return isinstance(tree, dict) and leaf in tree


def shipped_parameter(file_name: str, node: str, name: str) -> Any:
    """Return parameter ``name`` (dotted for nested) of ``node`` in a shipped file."""
    document = yaml.safe_load((CONFIG / file_name).read_text())
    for section in (node, f'/{node}', '/**'):
        value: Any = document.get(section, {}).get('ros__parameters', {})
        for key in name.split('.'):
            value = value.get(key) if isinstance(value, dict) else None
        if value is not None:
            return value
    raise KeyError(f'{name} of {node} is not in {file_name}')


def _command(name: str, param_files: Sequence[Path]) -> list[str]:
    return [executable(name), '--ros-args',
            *(arg for path in param_files for arg in ('--params-file', str(path)))]


def run_to_exit(name: str, *param_files: Path, tmp_path: Path, domain: int,
                timeout: float = DISCOVERY_TIMEOUT_S) -> subprocess.CompletedProcess[str]:
    """Run node ``name`` with ``param_files`` until it exits by itself; return the result."""
    with claimed_domain(domain) as claimed:
        env = {**os.environ, **_ros_environment(claimed, tmp_path / 'ros_log')}
        return subprocess.run(_command(name, param_files), env=env, capture_output=True,
                              text=True, timeout=timeout, check=False)


class Inbox(list[Any]):
    """The messages a probe subscription received, in order, and the subscription."""

    subscription: Any = None


def _topic_name(endpoint: Any) -> str:
    return str((endpoint.subscription if isinstance(endpoint, Inbox) else endpoint).topic_name)


class NodeProcess:
    """A node running as its console script, stdout and stderr in files."""

    def __init__(self, name: str, param_files: Sequence[Path], env: Mapping[str, str],
                 log_dir: Path) -> None:
        self.name = name
        log_dir.mkdir(parents=True, exist_ok=True)
        self._stdout_path = log_dir / f'{name}.stdout'
        self._stderr_path = log_dir / f'{name}.stderr'
        self._files: list[IO[str]] = [self._stdout_path.open('w'),
                                      self._stderr_path.open('w')]
        self.process = subprocess.Popen(_command(name, param_files), env=dict(env),
                                        stdout=self._files[0], stderr=self._files[1])

    @property
    def output(self) -> str:
        """Stdout and stderr so far (rcutils logs to stderr by default)."""
        return self._stdout_path.read_text() + self._stderr_path.read_text()

    def stop(self) -> int:
        """End the node as Ctrl-C does (kill it if it hangs); return its exit status."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=_STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        for file in self._files:
            file.close()
        return self.process.returncode


class RosGraph:
    """
    A domain of its own with a probe node in this process, and the node processes started.

    Use as a context manager: on exit every node process is stopped, the probe's context shut
    down and the environment and the domain restored.
    """

    def __init__(self, tmp_path: Path, domain: int) -> None:
        self.tmp_path = tmp_path
        self._preferred_domain = domain
        self._processes: list[NodeProcess] = []
        self._stack = ExitStack()

    def __enter__(self) -> RosGraph:
        with ExitStack() as stack:
            self.domain = stack.enter_context(claimed_domain(self._preferred_domain))
            stack.enter_context(_environment(_ros_environment(self.domain,
                                                              self.tmp_path / 'ros_log')))
            self.context = rclpy.Context()
            rclpy.init(context=self.context, domain_id=self.domain,
                       signal_handler_options=SignalHandlerOptions.NO)
            stack.callback(rclpy.try_shutdown, context=self.context)
            self.node = rclpy.create_node('graph_test_probe', context=self.context)
            stack.callback(self.node.destroy_node)
            self.executor = SingleThreadedExecutor(context=self.context)
            self.executor.add_node(self.node)
            stack.callback(self.executor.shutdown, timeout_sec=0.0)
            stack.callback(self._stop_processes)
            self._stack = stack.pop_all()
        return self

    def __exit__(self, *exc_info: object) -> None:
        self._stack.close()

    def _stop_processes(self) -> None:
        for process in self._processes:
            process.stop()

    def start(self, name: str, *param_files: Path) -> NodeProcess:
        """Start node ``name`` with ``param_files``, in this graph's domain."""
        process = NodeProcess(name, param_files, os.environ, self.tmp_path / 'nodes')
        self._processes.append(process)
        return process

    def publisher(self, spec: TopicSpec, msg_type: type) -> Any:
        """Return a publisher of the probe on the contract topic ``spec``, with its QoS."""
        return self.node.create_publisher(msg_type, spec.name, qos_profile(spec.qos))

    def subscribe(self, spec: TopicSpec, msg_type: type) -> Inbox:
        """Subscribe the probe to ``spec`` with its QoS; return the list messages go to."""
        inbox = Inbox()
        inbox.subscription = self.node.create_subscription(msg_type, spec.name, inbox.append,
                                                           qos_profile(spec.qos))
        return inbox

    def wait_matched(self, *endpoints: Any, minimum: int = 1) -> None:
        """
        Wait until each probe publisher or :class:`Inbox` has ``minimum`` matched peers.

        A count is what the probe's side has matched; the node's side matches in the same
        discovery round, and a short settling time covers the gap, so that a volatile message
        sent next is not lost to a peer that is half connected.
        """
        def count(endpoint: Any) -> int:
            if isinstance(endpoint, Inbox):
                return int(endpoint.subscription.get_publisher_count())
            return int(endpoint.get_subscription_count())

        self.spin_until(lambda: all(count(e) >= minimum for e in endpoints),
                        f'{minimum} matched peer(s) on '
                        + ', '.join(_topic_name(e) for e in endpoints))
        self.spin_for(_SETTLE_S)

    def spin_until(self, condition: Callable[[], bool], what: str,
                   timeout: float = DISCOVERY_TIMEOUT_S) -> None:
        """Spin the probe until ``condition()``; fail naming ``what`` after ``timeout`` [s]."""
        deadline = time.monotonic() + timeout
        while not condition():
            ended = [p for p in self._processes if p.process.poll() is not None]
            if ended or time.monotonic() > deadline:
                logs = ''.join(f'\n--- {p.name} (exit {p.process.poll()}):\n{p.output[-2000:]}'
                               for p in self._processes)
                problem = (f'{", ".join(p.name for p in ended)} exited' if ended
                           else f'not within {timeout:g} s')
                raise AssertionError(f'waiting for {what}: {problem}{logs}')
            self.executor.spin_once(timeout_sec=0.01)

    def publish_until(self, sends: Sequence[tuple[Any, Any]], condition: Callable[[], bool],
                      what: str, timeout: float = REPLY_TIMEOUT_S,
                      period: float = _RESEND_PERIOD_S) -> None:
        """
        Publish each ``(publisher, message)`` every ``period`` [s] until ``condition()``.

        For the first message to a node just started: the probe's side of a connection can
        match before the node's does, and a volatile message sent in between never reaches
        it. Resending costs nothing where the node drops what it already has (a repeated
        stamp), and fails naming ``what`` after ``timeout`` [s] like :meth:`spin_until`.
        """
        resend = 0.0
        deadline = time.monotonic() + timeout

        def sent_or_done() -> bool:
            nonlocal resend
            if condition():
                return True
            if time.monotonic() >= resend:
                for publisher, message in sends:
                    publisher.publish(message)
                resend = time.monotonic() + period
            return False

        self.spin_until(sent_or_done, what, deadline - time.monotonic())

    def spin_for(self, seconds: float) -> None:
        """Spin the probe for ``seconds`` of wall time."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=min(0.01, seconds))

    def call(self, srv_type: type, name: str, request: Any) -> Any:
        """Call service ``name`` once it is up; return the response."""
        client = self.node.create_client(srv_type, name)
        try:
            self.spin_until(client.service_is_ready, f'service {name}')
            future = client.call_async(request)
            self.spin_until(future.done, f'the answer of {name}', REPLY_TIMEOUT_S)
            return future.result()
        finally:
            self.node.destroy_client(client)

    def describe_parameters(self, node: str, names: Sequence[str]) -> dict[str, Any]:
        """Return the descriptors node ``node`` gives for ``names``, by name."""
        response = self.call(DescribeParameters, f'/{node}/describe_parameters',
                             DescribeParameters.Request(names=list(names)))
        descriptors: list[ParameterDescriptor] = list(response.descriptors)
        return {d.name: d for d in descriptors}
