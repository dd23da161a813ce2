"""Helpers for integration tests that start the real nodes as processes.

Every test gets its own ROS domain (reserved with domain_coordinator, 1..100)
and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, so parallel runs and other
processes on the machine never see each other. Tests wait for conditions
(a message, a state, an exit), never for fixed sleeps.
"""
from __future__ import annotations

import os
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, TypeVar

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

REPO = Path(__file__).resolve().parent.parent


def executable(name: str) -> str:
    """Path of an installed executable of coop_transport (as ros2 run resolves it)."""
    from ament_index_python.packages import get_package_prefix
    return os.path.join(get_package_prefix('coop_transport'), 'lib', 'coop_transport', name)


N = TypeVar('N', bound=Node)

@dataclass
class RosDomain:
    """An isolated ROS domain: ``env`` for subprocesses, ``node()`` for the test."""

    domain_id: int
    env: dict[str, str]
    _contexts: list = field(default_factory=list)
    _procs: list = field(default_factory=list)
    _nodes: list = field(default_factory=list)

    def context(self) -> Context:
        """A fresh rclpy context in this domain, shut down by ``close()``."""
        context = Context()
        rclpy.init(context=context, domain_id=self.domain_id)
        self._contexts.append(context)
        return context

    def node(self, name: str = 'test_probe') -> 'ProbeNode':
        return self.keep(ProbeNode(name, self.context()))

    def keep(self, node: N) -> N:
        """Destroy ``node`` in ``close()``: a node left alive keeps its DDS
        participant, and its latched messages, in the domain for the next test."""
        self._nodes.append(node)
        return node

    def start(self, cmd: list[str], log_name: str, tmp_path: Path) -> 'NodeProcess':
        proc = NodeProcess.start(cmd, self.env, tmp_path / f'{log_name}.log')
        self._procs.append(proc)
        return proc

    def close(self) -> None:
        for proc in self._procs:
            proc.stop()
        for node in self._nodes:
            node.destroy_node()
        for context in self._contexts:
            rclpy.try_shutdown(context=context)


class ProbeNode(Node):
    """The test's own node, spun by hand while waiting for conditions."""

    def __init__(self, name: str, context: Context):
        super().__init__(name, context=context)
        self.executor_ = SingleThreadedExecutor(context=context)
        self.executor_.add_node(self)

    def wait_for(self, condition: Callable[[], bool], timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                raise AssertionError(f'timed out after {timeout} s waiting for {what}')
            self.executor_.spin_once(timeout_sec=0.05)


@dataclass
class NodeProcess:
    """A node started as a real process; its output goes to a log file."""

    popen: subprocess.Popen
    log_path: Path
    returncode: int | None = None

    @classmethod
    def start(cls, cmd: list[str], env: dict[str, str], log_path: Path) -> 'NodeProcess':
        log = open(log_path, 'w')
        popen = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT,
                                 start_new_session=True)
        return cls(popen=popen, log_path=log_path)

    def output(self) -> str:
        return self.log_path.read_text(errors='replace')

    def wait_for_output(self, text: str, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while text not in self.output():
            if self.popen.poll() is not None:
                raise AssertionError(f'process exited ({self.popen.returncode}) before '
                                     f'printing {text!r}:\n{self.output()}')
            if time.monotonic() > deadline:
                raise AssertionError(f'timed out waiting for {text!r}:\n{self.output()}')
            time.sleep(0.05)

    def wait(self, timeout: float) -> int:
        self.returncode = self.popen.wait(timeout=timeout)
        return self.returncode

    def stop(self, timeout: float = 15.0) -> int:
        """SIGINT, as Ctrl-C would; the exit code is returned (and kept). A
        node still there after ``timeout`` s is asked for its threads' stacks
        (SIGUSR1, transport_common/ros/runner.py), killed, and the end of its
        log printed: pytest shows it with the failure."""
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.popen.send_signal(signal.SIGUSR1)
                deadline = time.monotonic() + 2.0   # the stacks, or give up on them
                while 'most recent call first' not in self.output() and \
                        time.monotonic() < deadline:
                    time.sleep(0.05)
                os.killpg(self.popen.pid, signal.SIGKILL)
                self.popen.wait()
                print(f'{self.log_path.name}: still running {timeout} s after SIGINT, killed; '
                      f'the end of its log (stacks after SIGUSR1):\n{self.output()[-6000:]}')
        self.returncode = self.popen.returncode
        return self.returncode


def node_processes(did: int) -> dict[int, bytes]:
    """The coop_transport node processes running in ROS domain ``did``:
    PID -> command line (NUL-separated, as /proc has it)."""
    out = {}
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmdline = (entry / 'cmdline').read_bytes()
            environ = (entry / 'environ').read_bytes().split(b'\0')
        except OSError:
            continue
        if b'lib/coop_transport/' in cmdline and f'ROS_DOMAIN_ID={did}'.encode() in environ:
            out[int(entry.name)] = cmdline
    return out
