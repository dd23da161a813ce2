"""Faults survived, with the real nodes over DDS in lock-step mode: a robot
killed (SIGKILL) mid-transport and restarted; the simulator killed and
restarted from its checkpoint; the planner restarted after publishing. Each
run must still reach the goal with no collision and no state outside its
cell."""
from __future__ import annotations

import os
import re
import signal
import time
from dataclasses import replace

import pytest

from scenario_fixtures import SCENARIOS, TWO_CELLS
from system_harness import System

SCENARIO = SCENARIOS / 'open_room.yaml'   # 2 cells (TWO_CELLS); the transition at about 2 s


def _assert_safe_and_at_goal(system: System) -> None:
    system.spin_until(system.at_goal, 300, 'the object at the goal')
    system.stop_all()
    m = system.metrics()
    assert m.reached_goal and m.collisions == 0, m
    assert m.invariance_violations == 0, m.first_violations


def _waiting_for(sim_output: str, robot: str) -> bool:
    # The simulator's warning while it waits, at a time after the start.
    return any(float(t) > 0.0 for t in re.findall(
        r'waiting at t = ([0-9.]+) s for the effort command of ' + robot, sim_output))


@pytest.mark.parametrize('kill_at', [1.0, 3.0], ids=['in-the-first-cell', 'after-the-transition'])
def test_robot_killed_and_restarted_resumes_the_transport(ros_domain, tmp_path, kill_at):
    system = System(ros_domain, tmp_path, SCENARIO, planner_parameters=TWO_CELLS)
    system.start_in_order(['planner', 'sim', 'robot_0', 'robot_1'])
    system.sim_time_at_least(kill_at)
    victim = system.procs['robot_1']
    os.killpg(victim.popen.pid, signal.SIGKILL)
    victim.popen.wait()
    # While it is down the lock-step simulator waits for it: nothing moves, and no
    # other robot can start a transition (no new state reaches them).
    sim = system.procs['sim']
    system.spin_until(lambda: _waiting_for(sim.output(), 'robot_1'), 60,
                      'the simulator to wait for robot_1')
    frozen = system.monitor.t
    system.observe(1.0)
    assert system.monitor.t - frozen < 0.002  # (at most the step in flight)
    restarted = system.start('robot_1')
    restarted.wait_for_output('controller ready', timeout=120)
    if kill_at > 2.1:
        # The other's latest announcement (transient local) tells it the current
        # cell; it may arrive before the plan (kept until the plan comes) or just
        # after the controller is prepared (the robot waits for it before its
        # first step): either way the robot starts in cell 2.
        restarted.wait_for_output('executing cell 2 of 2', timeout=60)
        assert 'executing cell 1 of 2' not in restarted.output()
    _assert_safe_and_at_goal(system)


def test_planner_restarted_after_publishing_changes_nothing(ros_domain, tmp_path):
    system = System(ros_domain, tmp_path, SCENARIO, planner_parameters=TWO_CELLS)
    system.start_in_order(['planner', 'sim', 'robot_0', 'robot_1'])
    system.sim_time_at_least(1.0)
    assert system.procs['planner'].stop() == 0
    system.start('planner')
    for k in range(2):
        robot = system.procs[f'robot_{k}']
        system.spin_until(lambda: 'the same plan again' in robot.output(), 120,
                          f'robot_{k} to receive the replanned plan')
    _assert_safe_and_at_goal(system)


def test_simulator_restarted_robots_stop_then_resume(ros_domain, tmp_path):
    checkpoint = tmp_path / 'sim.checkpoint'
    system = System(ros_domain, tmp_path, SCENARIO, sim_parameters={
        'checkpoint': str(checkpoint)})
    system.start_in_order(['planner', 'sim', 'robot_0', 'robot_1'])
    system.sim_time_at_least(1.5)
    sim = system.procs['sim']
    os.killpg(sim.popen.pid, signal.SIGKILL)
    sim.popen.wait()
    # The robots notice the stale state and stop (zero effort), saying so.
    for k in range(2):
        system.procs[f'robot_{k}'].wait_for_output('no state for', timeout=30)
    killed_at = system.monitor.t
    system.record = tmp_path / 'after_restart.mcap'   # the first recording died with it
    system.specs['sim'] = replace(system.specs['sim'], parameters={
        **system.specs['sim'].parameters, 'record': str(system.record)})
    restarted = system.start('sim')
    restarted.wait_for_output('resumed from checkpoint', timeout=60)
    resumed_at = float(re.search(r'resumed from checkpoint .* at t = ([0-9.]+) s',
                                 restarted.output())[1])
    # At most one checkpoint period back (the observer may have missed the last states).
    assert killed_at - 0.06 <= resumed_at <= killed_at + 0.02
    system.spin_until(system.at_goal, 300, 'the object at the goal')
    system.stop_all()
    m = system.metrics()   # of the resumed part
    assert m.reached_goal and m.collisions == 0, m
    assert m.invariance_violations == 0, m.first_violations


def test_forged_and_replayed_announcements_are_dropped_with_the_run_key(ros_domain, tmp_path):
    """With the run's key, an intruder floods /ready through the whole
    transport: exact copies of every announcement heard (authentic, but
    replays), plausible forgeries (the plan's id, real robots, the next
    cells, stamps in the run's recent past: what the robots' own rules
    cannot tell from the real ones) and random robots, cells and stamps.
    Every one is dropped: the run is as without it, each robot says so once
    per sender, and the metrics count exactly the robots' own announcements."""
    import numpy as np

    from transport_common.ros.interfaces import READY
    from transport_common.ros.qos import READY_PUB_QOS, ready_sub_qos
    from transport_msgs.msg import Ready
    system = System(ros_domain, tmp_path, SCENARIO, planner_parameters=TWO_CELLS, keyed=True)
    intruder = ros_domain.node('intruder')
    pub = intruder.create_publisher(Ready, READY, READY_PUB_QOS)
    heard: list = []   # the robots' own, signed (the monitor's node spins: it listens for it)
    system.monitor.create_subscription(Ready, READY, lambda m: heard.append(m) if m.auth else None,
                                       ready_sub_qos(2))
    rng = np.random.default_rng(3)
    system.start_in_order(['planner', 'sim', 'robot_0', 'robot_1'])
    system.sim_time_at_least(0.5)
    sent, until = 0, time.monotonic() + 10.0      # 1 kHz for 10 s, as an attacker did
    while time.monotonic() < until and not system.at_goal():
        t = system.monitor.t or 0.0
        for msg in heard[-4:]:     # replays, authenticator and all
            pub.publish(msg)
        for _ in range(8):         # plausible: the next cell, a stamp just past
            pub.publish(Ready(plan_id=0, robot_id=int(rng.integers(0, 2)), cell_index=1,
                              stamp=_stamp(max(0.0, t - rng.uniform(0.0, 0.5)))))
        for _ in range(8):
            stamp = t + rng.uniform(1.5, 30.0) if rng.random() < 0.5 else -rng.uniform(1, 30)
            pub.publish(Ready(robot_id=int(rng.integers(0, 5)),
                              cell_index=int(rng.integers(0, 6)), stamp=_stamp(stamp)))
        sent += 20
        pace = time.monotonic() + 0.02
        while time.monotonic() < pace:
            system.monitor.spin_for(max(0.0, pace - time.monotonic()))
    # The loop floods until the goal (or 10 s): through the whole transport,
    # which lock-stepped lasts about 5 s of wall time here. How many that
    # makes is the machine's; more than a thousand is a flood on any.
    assert sent > 1000
    _assert_safe_and_at_goal(system)
    assert system.monitor.dropped.total > 1000
    counted = system.monitor.counted()
    # Exactly the robots' own: one each for the second cell, nothing else.
    assert [(r.robot_id, r.cell_index) for r in counted.accepted] in (
        [(0, 1), (1, 1)], [(1, 1), (0, 1)])
    assert system.metrics().ready_messages == 2   # the recording, read with the key: the same
    for k in range(2):
        log = system.procs[f'robot_{k}'].output()
        said = re.findall(r'dropped a message on /ready claiming to be from (robot_\d)', log)
        assert said and len(said) == len(set(said)), said   # once per sender


def _stamp(seconds: float):
    from builtin_interfaces.msg import Time
    sec = int(seconds // 1)   # floor, also below zero: nanosec stays in [0, 1e9)
    return Time(sec=sec, nanosec=min(int((seconds - sec) * 1e9), 999_999_999))
