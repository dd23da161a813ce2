"""`./transport run` never leaves its nodes behind: SIGKILL, SIGTERM or a
double Ctrl-C to the runner, and within seconds no node of its ROS domain is
left; and it never starts in a domain where other participants are alive."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from domain_coordinator import domain_id

from ros_harness import node_processes
from scenario_fixtures import SCENARIOS

SCENARIO = SCENARIOS / 'open_room.yaml'


def _nodes_in_domain(did: int) -> list[int]:
    """PIDs of coop_transport node processes running in ROS domain ``did``."""
    return list(node_processes(did))


def _wait(condition, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f'timed out after {timeout} s waiting for {what}')
        time.sleep(0.05)


def _start_run(tmp_path, did: int, scenario=SCENARIO, extra=()) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, '-m', 'transport_system.run', str(scenario), '--out',
         str(tmp_path / 'out'), '--domain-id', str(did), '--quiet', '--no-video', *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=dict(os.environ, PYTHONUNBUFFERED='1'))


@pytest.mark.parametrize('how', ['SIGKILL', 'SIGTERM', 'double SIGINT'])
def test_killing_the_runner_leaves_no_node_behind(tmp_path, how):
    with domain_id() as did:
        runner = _start_run(tmp_path, did)
        try:
            _wait(lambda: len(_nodes_in_domain(did)) == 4, 60, 'the four nodes')
            recording = tmp_path / 'out' / 'run.mcap.part'   # growing while it transports
            _wait(lambda: recording.exists() and recording.stat().st_size > 200_000, 120,
                  'the transport to be under way')
            if how == 'SIGKILL':
                runner.kill()
            elif how == 'SIGTERM':
                runner.terminate()
            else:
                runner.send_signal(signal.SIGINT)
                time.sleep(0.3)
                runner.send_signal(signal.SIGINT)
            # SIGKILL: the kernel's parent-death signal stops the nodes at once;
            # otherwise the runner stops them in order (robots first).
            _wait(lambda: not _nodes_in_domain(did), 2.0 if how == 'SIGKILL' else 30.0,
                  'no node left in the domain')
            _, stderr = runner.communicate(timeout=120)
        finally:
            if runner.poll() is None:
                runner.kill()
                runner.wait()
            for pid in _nodes_in_domain(did):
                os.kill(pid, signal.SIGKILL)
        if how == 'SIGKILL':
            assert runner.returncode == -signal.SIGKILL
        else:
            assert 'Traceback' not in stderr, stderr
            assert 'interrupted: stopping the nodes' in stderr, stderr
            assert runner.returncode == 1, stderr


SQUATTER = """
import rclpy
rclpy.init()
node = rclpy.create_node('squatter')
print('squatting', flush=True)
rclpy.spin(node)
"""


def test_a_run_refuses_a_domain_with_live_participants(tmp_path, ros_domain):
    # Something else is alive in the requested domain: another process, as a
    # user's would be (a node of this test process would be one participant
    # among the many the suite has made, which a new process finds later).
    squatter = ros_domain.start([sys.executable, '-c', SQUATTER], 'squatter', tmp_path)
    squatter.wait_for_output('squatting', timeout=60)
    proc = subprocess.run(
        [sys.executable, '-m', 'transport_system.run', str(SCENARIO), '--out',
         str(tmp_path / 'out'), '--domain-id', str(ros_domain.domain_id), '--quiet'],
        capture_output=True, text=True, timeout=120, env=ros_domain.env)
    assert proc.returncode == 2, proc.stderr
    assert f'ROS domain {ros_domain.domain_id} is in use by' in proc.stderr
    assert 'squatter' in proc.stderr
    assert not _nodes_in_domain(ros_domain.domain_id)


def _node_pid(did: int, executable: str) -> int:
    return next(pid for pid, cmd in node_processes(did).items()
                if f'lib/coop_transport/{executable}\0'.encode() in cmd)


def test_the_planner_leaving_goes_on_and_a_dead_simulator_still_gives_metrics(tmp_path):
    """The planner SIGKILLed once the robots hold the plan: the transport goes
    on. Then the simulator SIGKILLed: the run ends ``crashed``, says it was
    killed (not its stale last log line), salvages the unfinished recording
    into run.mcap and writes metrics.json from it."""
    import json
    out = tmp_path / 'out'
    with domain_id() as did:
        # The warehouse with the governor held to 0.2 m/s: a transport long
        # enough (about 50 s simulated for its 9.8 m) to outlive both kills.
        runner = _start_run(tmp_path, did, SCENARIOS / 'warehouse.yaml',
                            ('--robot-param', 'governor_max_speed=0.2'))
        try:
            _wait(lambda: len(_nodes_in_domain(did)) == 4, 60, 'the four nodes')
            recording = out / 'run.mcap.part'
            _wait(lambda: recording.exists() and recording.stat().st_size > 100_000, 180,
                  'the transport to be under way')
            os.kill(_node_pid(did, 'planner'), signal.SIGKILL)
            size = recording.stat().st_size
            _wait(lambda: recording.stat().st_size > size + 1_500_000, 120,
                  'the transport to go on without the planner')
            assert runner.poll() is None
            os.kill(_node_pid(did, 'sim'), signal.SIGKILL)
            _, stderr = runner.communicate(timeout=120)
        finally:
            if runner.poll() is None:
                runner.kill()
                runner.wait()
    assert runner.returncode == 1 and 'Traceback' not in stderr, stderr
    assert 'the planner left (planner was killed by SIGKILL)' in stderr, stderr
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['outcome'] == 'crashed'
    assert metrics['outcome_detail'] == 'sim was killed by SIGKILL'
    assert metrics['collisions'] == 0 and metrics['sim_time'] > 1.0
    assert (out / 'run.mcap').exists() and not recording.exists()


def test_two_runs_with_one_domain_id_the_second_is_refused(tmp_path):
    """Started together, neither run sees a node of the other yet: the
    domain is held by the first for its whole life."""
    with domain_id() as did:
        first = _start_run(tmp_path / 'a', did)
        try:
            # Its first line comes once it holds the domain (not a node that may
            # be another test's, leaving).
            assert f'ROS domain {did}' in first.stderr.readline()
            second = subprocess.run(
                [sys.executable, '-m', 'transport_system.run', str(SCENARIO), '--out',
                 str(tmp_path / 'b'), '--domain-id', str(did), '--quiet'],
                capture_output=True, text=True, timeout=120)
            assert second.returncode == 2, second.stderr
            assert f'ROS domain {did} is in use by another ./transport run (pid ' \
                   f'{first.pid})' in second.stderr
            assert 'Traceback' not in second.stderr
            assert first.poll() is None
        finally:
            first.terminate()
            first.communicate(timeout=120)
