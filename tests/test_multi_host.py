"""Robots on separate hosts: the planner, the simulator, each robot and the
observer each in its own network namespace (its own interface and address,
joined by a bridge), DDS discovery across them over UDP multicast, no shared
memory. The transport completes; cutting one robot's link mid-run stops the
team safely (the object stays in its cell), and restoring it resumes the run
to the goal. Needs root (``ip netns``); skipped, saying why, without it."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from ros_harness import NodeProcess, executable
from scenario_fixtures import SCENARIOS
from transport_common.scenario import load_scenario
from transport_common.system import system_nodes
from transport_robot.controller import ControlGains
from transport_system.metrics import compute_metrics, measured_span
from transport_system.recording import read_recording

SCENARIO = SCENARIOS / 'open_room.yaml'
HOSTS = ['planner', 'sim', 'robot_0', 'robot_1', 'observer']


def _ip(*args: str) -> None:
    subprocess.run(['ip', *args], check=True, capture_output=True, text=True)


class Network:
    """A switch namespace with a bridge, and one namespace per host with
    ``eth0`` at 10.77.<n>.<i+1>/24 plugged into it."""

    def __init__(self, tag: str, hosts: list[str]):
        self.tag, self.hosts = tag, hosts
        self.switch = f'{tag}sw'
        self.created: list[str] = []

    def ns(self, host: str) -> str:
        return f'{self.tag}{self.hosts.index(host)}'

    def port(self, host: str) -> str:
        return f'p{self.hosts.index(host)}'

    def create(self) -> None:
        _ip('netns', 'add', self.switch)
        self.created.append(self.switch)
        _ip('-n', self.switch, 'link', 'add', 'br0', 'type', 'bridge', 'mcast_snooping', '0')
        _ip('-n', self.switch, 'link', 'set', 'br0', 'up')
        for i, host in enumerate(self.hosts):
            ns = self.ns(host)
            _ip('netns', 'add', ns)
            self.created.append(ns)
            _ip('-n', ns, 'link', 'add', 'eth0', 'type', 'veth', 'peer', 'name',
                self.port(host), 'netns', self.switch)
            _ip('-n', ns, 'addr', 'add', f'10.77.0.{i + 1}/24', 'dev', 'eth0')
            _ip('-n', ns, 'link', 'set', 'lo', 'up')
            _ip('-n', ns, 'link', 'set', 'eth0', 'up')
            _ip('-n', ns, 'route', 'add', 'default', 'dev', 'eth0')  # multicast goes out there
            _ip('-n', self.switch, 'link', 'set', self.port(host), 'master', 'br0')
            _ip('-n', self.switch, 'link', 'set', self.port(host), 'up')

    def cut(self, host: str) -> None:
        _ip('-n', self.switch, 'link', 'set', self.port(host), 'down')

    def restore(self, host: str) -> None:
        _ip('-n', self.switch, 'link', 'set', self.port(host), 'up')

    def destroy(self) -> None:
        for ns in reversed(self.created):
            subprocess.run(['ip', 'netns', 'del', ns], capture_output=True)


@pytest.fixture
def network():
    if os.geteuid() != 0:
        pytest.skip('needs root for ip netns')
    net = Network(f'ct{os.getpid() % 100000}_', HOSTS)
    try:
        net.create()
    except (subprocess.CalledProcessError, FileNotFoundError) as exc:
        net.destroy()
        pytest.skip(f'cannot create network namespaces here: {getattr(exc, "stderr", exc)}')
    yield net
    net.destroy()


class Observer:
    def __init__(self, proc: NodeProcess):
        self.proc = proc

    def last(self) -> dict:
        text = self.proc.output()
        complete = text[:text.rfind('\n') + 1]   # not a line the observer is still writing
        lines = [ln for ln in complete.splitlines() if ln.startswith('{')]
        return json.loads(lines[-1]) if lines else {'t': None, 'goal': False}

    def wait(self, condition, timeout: float, what: str) -> dict:
        import time
        deadline = time.monotonic() + timeout
        while True:
            state = self.last()
            if condition(state):
                return state
            assert self.proc.popen.poll() is None, self.proc.output()[-2000:]
            assert time.monotonic() < deadline, f'timed out after {timeout} s waiting for {what}'
            time.sleep(0.1)


def test_hosts_in_network_namespaces_transport_and_survive_a_cut_link(network, ros_domain,
                                                                      tmp_path):
    env = dict(ros_domain.env, FASTDDS_BUILTIN_TRANSPORTS='UDPv4')
    env.pop('ROS_AUTOMATIC_DISCOVERY_RANGE')           # SUBNET, the default: a real network
    record = tmp_path / 'run.mcap'
    specs = {s.label: s for s in system_nodes(str(SCENARIO), 2, record=str(record))}
    procs = {}
    for host in HOSTS:
        if host == 'observer':
            cmd = [sys.executable, str(Path(__file__).with_name('netns_observer.py')),
                   str(SCENARIO)]
        else:
            cmd = [executable(specs[host].executable), *specs[host].ros_arguments()]
        procs[host] = NodeProcess.start(['ip', 'netns', 'exec', network.ns(host), *cmd], env,
                                        tmp_path / f'{host}.log')
    observer = Observer(procs['observer'])
    try:
        observer.wait(lambda s: s['t'] is not None and s['t'] >= 1.0, 300,
                      'the transport to run across the namespaces')
        network.cut('robot_1')
        # The lock-step simulator no longer hears robot_1: it waits, nothing moves.
        sim = procs['sim']
        observer.wait(lambda s: re.search(r'waiting at t = (?!0\.000)[0-9.]+ s for the effort '
                                          r'command of robot_1', sim.output()), 60,
                      'the simulator to wait for robot_1')
        procs['robot_1'].wait_for_output('no state for', timeout=30)
        frozen = observer.last()['t']
        assert observer.last()['t'] - frozen < 0.002   # still frozen
        network.restore('robot_1')
        final = observer.wait(lambda s: s['goal'], 300, 'the object at the goal after the cut')
        assert final['t'] > frozen
    finally:
        for host in ('robot_0', 'robot_1', 'sim', 'planner', 'observer'):
            procs[host].stop()
    scenario = load_scenario(SCENARIO)
    rec = read_recording(record, 2)
    from transport_common.ros.plan_msgs import plan_from_msg
    plan = plan_from_msg(rec.plan_msgs[0])
    span = measured_span(rec, plan, scenario, ControlGains().ready_delay)
    m = compute_metrics(rec, plan, scenario, span, ready_messages=0, wall_time=0.0)
    assert m.reached_goal and m.collisions == 0 and m.invariance_violations == 0, m
