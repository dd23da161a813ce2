"""Real-time mode with the real nodes (`./transport run --mode realtime`,
100 Hz): the transport completes with no collision and no state outside its
cell, metrics.json reports the achieved control rate and the state ages; and
a robot or the simulator frozen (SIGSTOP) for 300 ms mid-transport, then
continued, leaves it safe and complete."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from domain_coordinator import domain_id

from ros_harness import node_processes
from scenario_fixtures import SCENARIOS, TWO_CELLS_FLAGS
from transport_common.parameters import node_defaults

SCENARIO = SCENARIOS / 'open_room.yaml'
FREEZE = 0.3   # s


def _node_pid(did: int, label: str) -> int | None:
    """The PID of node ``label`` (sim, robot_1, ...) running in ROS domain ``did``."""
    want = b'__ns:=/' + label.encode() if label.startswith('robot_') else b'lib/coop_transport/sim'
    return next((pid for pid, cmdline in node_processes(did).items() if want in cmdline), None)


def _run(tmp_path: Path, freeze: str | None = None) -> dict:
    """One real-time run of open_room; with ``freeze``, that node is stopped
    for FREEZE s of wall time when robot_0 announces the first transition."""
    out = tmp_path / 'out'
    with domain_id() as did:
        runner = subprocess.Popen(
            [sys.executable, '-m', 'transport_system.run', str(SCENARIO), '--out', str(out),
             '--mode', 'realtime', '--time-limit', '60', '--domain-id', str(did), '--quiet',
             '--no-video',
             *TWO_CELLS_FLAGS],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env=dict(os.environ, PYTHONUNBUFFERED='1'))
        try:
            if freeze is not None:
                # Mid-transport: the moment robot_0 announces the first transition.
                robot_log = out / 'logs' / 'robot_0.log'
                deadline = time.monotonic() + 120
                while not (robot_log.exists() and 'ready for cell 1 at' in robot_log.read_text()):
                    assert time.monotonic() < deadline and runner.poll() is None, \
                        'the real-time run reached no transition'
                    time.sleep(0.05)
                pid = _node_pid(did, freeze)
                assert pid is not None, f'no {freeze} process'
                os.kill(pid, signal.SIGSTOP)
                time.sleep(FREEZE)
                os.kill(pid, signal.SIGCONT)
            stdout, stderr = runner.communicate(timeout=600)
        finally:
            if runner.poll() is None:
                runner.kill()
    assert runner.returncode == 0, stderr
    return json.loads((out / 'metrics.json').read_text())


def _safe_and_done(metrics: dict, max_internal_force: float = 50.0) -> None:
    assert metrics['reached_goal'] and metrics['outcome'] == 'goal'
    assert metrics['collisions'] == 0 and metrics['invariance_violations'] == 0
    assert metrics['max_internal_force'] < max_internal_force


#: s: states answered at most this late mean the machine kept up with the run:
#: every command took effect at its instant (the simulator's command_delay)
KEPT_UP = node_defaults('sim')['command_delay']


def test_realtime_reaches_the_goal_and_reports_its_timing(tmp_path):
    metrics = _run(tmp_path)
    # Each command takes effect command_delay after the state it answers,
    # computed for that instant: while every answer comes within it, the
    # team's commands agree as in lock-step (1-3.5 N, idle or loaded:
    # bench/realtime.py, docs/robustness.md). A machine that stalled longer
    # (answers 70 ms late once in CI) skews them, as a frozen node does: the
    # frozen-node test's bound then; safety and the goal either way.
    kept_up = metrics['state_age']['max'] <= KEPT_UP + 1e-9
    _safe_and_done(metrics, max_internal_force=10.0 if kept_up else 500.0)
    assert metrics['mode'] == 'realtime'
    assert 50.0 < metrics['control_rate'] <= 100.0   # Hz: a state every 10 ms, most answered
    ages = metrics['state_age']   # s, in steps of the 10 ms control period
    # 99 % of the states answered within ten periods. The largest age is the
    # machine's worst moment (110 ms once in CI on a loaded day, the run
    # otherwise safe): bench/realtime.py reports it, a test cannot bound it.
    assert 0.0 <= ages['median'] <= ages['p99'] <= ages['max']
    assert ages['p99'] < 0.1


@pytest.mark.parametrize('frozen', ['robot_1', 'sim'])
def test_a_node_frozen_for_300_ms_keeps_the_transport_safe(tmp_path, frozen):
    # A frozen robot's drives brake; the other brakes too if it notices the
    # object stop against its commands (the team brake, measured in
    # bench/freeze.py: it depends on how fast the object moved when the node
    # froze, which this test does not control). Nothing leaves its cell.
    _safe_and_done(_run(tmp_path, freeze=frozen), max_internal_force=500.0)
