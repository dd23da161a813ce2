"""``./transport serve`` end to end: the real nodes as processes, goals sent
over DDS to the planner's ``/transport_object`` action by a real action
client. The scenario's own goal runs first; two goals follow in sequence
(the first of them queued behind it), a goal inside an obstacle is refused,
and a third is canceled while it executes. Every result, the feedback, the
plans on /plan (numbered, a brake plan for the cancel) and the recording (no
collision) are checked; nothing restarts between goals.
(The rules alone: test_serving.py, test_agent.py.)"""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest
from rclpy.action import ActionClient
from rclpy.executors import SingleThreadedExecutor

from ros_harness import REPO
from transport_common.plan import PlanStatus
from transport_common.ros.plan_msgs import plan_from_msg
from transport_msgs.action import TransportObject
from transport_system.recording import read_recording

SCENARIO = REPO / 'config' / 'scenarios' / 'open_room.yaml'
START = (3.0, 4.5, 0.0)      # open_room's start; its goal is (7.0, 4.5, 1.0)
ELSEWHERE = (5.0, 5.5, 0.5)


# rmw_fastrtps gives up a service response when the server has not yet
# matched the client's response reader ("client will not receive response");
# rclpy's action server then logs this and never hears of the goal again, so
# the client's acceptance never comes. On a loaded machine that can happen to
# a goal sent right after wait_for_server (the likely cause of one CI failure,
# not reproduced). Sending the goal again is safe then (the serving planner
# never saw it) and is what a client should do.
RESPONSE_LOST = 'Failed to send goal response'
ACCEPTANCE_WAIT = 20.0       # s, per attempt
ATTEMPTS = 3


class Client:
    """An action client of /transport_object that keeps every feedback;
    ``planner_log`` is the serving planner's log, read to tell a lost goal
    response (sent again) from a server that does not answer (a failure)."""

    def __init__(self, node, planner_log):
        self.node = node
        self.planner_log = planner_log
        self.executor = SingleThreadedExecutor(context=node.context)
        self.executor.add_node(node)
        self.action = ActionClient(node, TransportObject, '/transport_object')

    def spin_until(self, future, timeout: float) -> bool:
        """True once ``future`` is done, False after ``timeout`` s."""
        deadline = time.monotonic() + timeout
        while not future.done():
            if time.monotonic() >= deadline:
                return False
            self.executor.spin_once(timeout_sec=0.1)
        return True

    def lost_responses(self) -> int:
        return self.planner_log.read_text().count(RESPONSE_LOST)

    def send_until_answered(self, goal, feedback: list):
        """The goal's handle (accepted or not), sending again only after the
        server logged that its answer was lost."""
        for _ in range(ATTEMPTS):
            lost = self.lost_responses()
            sent = self.action.send_goal_async(
                goal, feedback_callback=lambda m: feedback.append(m.feedback))
            if self.spin_until(sent, ACCEPTANCE_WAIT):
                return sent.result()
            assert self.lost_responses() > lost, (
                f'no answer to the goal in {ACCEPTANCE_WAIT} s, none lost; the planner\'s log:\n'
                + self.planner_log.read_text()[-3000:])
        raise AssertionError(f'the goal\'s answer lost {ATTEMPTS} times')

    def send(self, pose, timeout: float = 300.0, cancel_when=None):
        """(accepted, result message, feedback list): the goal ``pose`` to its end;
        ``cancel_when(feedback)`` True cancels it."""
        feedback: list = []
        handle = self.send_until_answered(
            TransportObject.Goal(x=pose[0], y=pose[1], theta=pose[2]), feedback)
        if not handle.accepted:
            return False, None, feedback
        result = handle.get_result_async()
        canceled = False
        deadline = time.monotonic() + timeout
        while not result.done():
            assert time.monotonic() < deadline, f'goal {pose}: no result after {timeout} s'
            self.executor.spin_once(timeout_sec=0.1)
            if cancel_when and not canceled and feedback and cancel_when(feedback[-1]):
                handle.cancel_goal_async()
                canceled = True
        return True, result.result(), feedback


@pytest.fixture
def serving(ros_domain, tmp_path):
    out = tmp_path / 'serve'
    log = open(tmp_path / 'serve.log', 'w+')
    proc = subprocess.Popen([sys.executable, '-m', 'transport_system.serve', str(SCENARIO),
                             '--out', str(out), '--domain-id', str(ros_domain.domain_id),
                             '--quiet'], env=ros_domain.env, cwd=REPO, stdout=log,
                            stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 60.0
    while 'Ctrl-C stops' not in (tmp_path / 'serve.log').read_text():
        assert proc.poll() is None, (tmp_path / 'serve.log').read_text()
        assert time.monotonic() < deadline, 'serve did not start'
        time.sleep(0.2)
    try:
        yield proc, out, tmp_path / 'serve.log'
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=90)
            except subprocess.TimeoutExpired:
                proc.kill()
        log.close()


def test_goals_in_sequence_a_refused_one_and_a_cancel_without_restarting(serving, ros_domain):
    proc, out, log = serving
    client = Client(ros_domain.node('goal_client'), out / 'logs' / 'planner.log')
    assert client.action.wait_for_server(timeout_sec=60.0)

    # 1: back to the start, sent while the scenario's own goal runs: queued first.
    accepted, first, feedback = client.send(START)
    assert accepted and first.status == 4, first      # SUCCEEDED
    assert first.result.outcome == 'goal' and first.result.position_error <= 0.01
    phases = [f.phase for f in feedback]
    assert phases[0] == 'queued' and 'planning' in phases and phases[-1] == 'executing'
    executing = [f for f in feedback if f.phase == 'executing']
    assert executing[0].cells >= 1 and executing[-1].cell == executing[-1].cells
    assert executing[-1].distance_to_goal <= 0.01 < executing[0].distance_to_goal

    # 2: elsewhere in the room, from where the object rests.
    accepted, second, _ = client.send(ELSEWHERE)
    assert accepted and second.result.outcome == 'goal', second.result.detail
    assert second.result.orientation_error <= 0.01

    # A goal inside an obstacle is refused at once (the planner says why in its log).
    accepted, _, _ = client.send((5.0, 2.0, 0.0))
    assert not accepted

    # 3: canceled while the robots carry the object: they brake and hold.
    accepted, third, feedback = client.send(
        START, cancel_when=lambda f: f.phase == 'executing' and f.distance_to_goal < 1.6)
    assert accepted and third.status == 5, third       # CANCELED
    assert third.result.outcome == 'canceled' and third.result.position_error > 0.1
    assert [f.phase for f in feedback][-1] == 'stopping'

    assert proc.poll() is None, 'serve ended while serving'
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=90) == 0, log.read_text()[-3000:]
    # One INFO line per result, from the planner that serves them (a cancel is no fault).
    results = [line for line in (out / 'logs' / 'planner.log').read_text().splitlines()
               if 'result: ' in line]
    assert sum('[INFO]' in r and ': goal (' in r for r in results) >= 2, results
    assert any('[INFO]' in r and ': canceled (' in r for r in results), results
    rec = read_recording(out / 'run.mcap', 2)
    assert int(rec.collisions[-1]) == 0
    plans = [plan_from_msg(m) for m in rec.plan_msgs]
    assert [p.plan_id for p in plans] == list(range(len(plans))) and len(plans) == 5
    assert [p.status for p in plans] == [PlanStatus.FOUND] * 4 + [PlanStatus.LIMIT]
    assert 'canceled' in plans[-1].reason
    # Each later plan went from where the object was, to the goal asked for.
    assert plans[1].task.goal_object == START and plans[2].task.goal_object == ELSEWHERE
    assert abs(plans[2].task.start_object[0] - START[0]) <= 0.01


@pytest.mark.parametrize('args, message', [
    (['--domain-id', '999'], '--domain-id: must be in 0..232'),
    (['--no-progress-time', '0'], 'parameter no_progress_time'),
    (['--robot-param', 'damping=-1'], 'parameter damping'),
])
def test_bad_serve_flags_exit_2_in_one_line_and_start_nothing(tmp_path, args, message):
    out = tmp_path / 'never'
    proc = subprocess.run([sys.executable, '-m', 'transport_system.serve', str(SCENARIO),
                           '--out', str(out), *args], capture_output=True, text=True,
                          timeout=120, cwd=REPO)
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert 'Traceback' not in proc.stderr and not out.exists()
