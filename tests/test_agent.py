"""The robot agent alone (transport_robot/agent.py), with constructed inputs:
what a plan means, which states are answered, braking on stale, NaN, old or
outside-the-cell states, the delay prediction, and one answer per stamp even
from two threads. (The nodes' wiring over DDS: test_robot_node.py.)"""
import dataclasses
import math
import threading

import numpy as np
import pytest

from scenario_fixtures import TWO_CELLS
from transport_common.kinematics import base_pose
from transport_robot.agent import MeasuredState, PlanVerdict, Reason, RobotAgent
from transport_robot.controller import ControlGains


@pytest.fixture(scope='module')
def open_room(planned):
    scenario, plan = planned('open_room', **TWO_CELLS)
    assert plan.status == 'found' and len(plan.cells) >= 2   # a transition to test
    return scenario, plan


def _agent(scenario, plan, **kw) -> RobotAgent:
    agent = RobotAgent(scenario, 0, **kw)
    assert agent.consider_plan(plan)[0] is PlanVerdict.PREPARE
    agent.adopt(agent.prepare(plan))
    return agent


def _start_state(scenario, stamp=0.0, twist=(0.0, 0.0, 0.0), dz=None) -> MeasuredState:
    q = scenario.start_joints[0]
    z = np.array([*base_pose(scenario.robots[0], scenario.start_object, q), *q], float)
    dz = np.zeros_like(z) if dz is None else np.asarray(dz, float)
    return MeasuredState(stamp, np.array(scenario.start_object, float), np.asarray(twist, float),
                         z, dz)


def test_no_plan_no_answer_and_a_hold_plan_holds_still(open_room):
    scenario, plan = open_room
    agent = RobotAgent(scenario, 0)
    assert agent.answer(_start_state(scenario)) is None   # a lock-step simulator waits
    infeasible = dataclasses.replace(plan, status='infeasible', cells=[], reason='no route')
    verdict, text = agent.consider_plan(infeasible)
    assert verdict is PlanVerdict.HOLD and 'no route' in text
    answer = agent.answer(_start_state(scenario))
    assert answer.command.reason is Reason.HOLD and not answer.command.effort.any()


def test_the_same_plan_again_continues_and_a_different_one_is_ignored(open_room):
    scenario, plan = open_room
    agent = _agent(scenario, plan)
    assert agent.consider_plan(plan)[0] is PlanVerdict.SAME
    first = plan.cells[0]
    narrower = dataclasses.replace(first, theta=(first.theta[0], first.theta[1] - 0.01))
    other = dataclasses.replace(plan, cells=(narrower, *plan.cells[1:]))
    assert agent.consider_plan(other)[0] is PlanVerdict.DIFFERENT
    assert agent.plan is plan


def test_a_plan_for_other_robots_is_rejected(open_room):
    scenario, plan = open_room
    cells = tuple(dataclasses.replace(c, joints=c.joints[:1]) for c in plan.cells)
    wrong = dataclasses.replace(plan, cells=cells)   # joints of one robot only
    verdict, text = RobotAgent(scenario, 0).consider_plan(wrong)
    assert verdict is PlanVerdict.REJECTED and 'rejected plan' in text


def test_each_stamp_is_answered_once_even_from_two_threads(open_room):
    scenario, plan = open_room
    agent = _agent(scenario, plan)
    state = _start_state(scenario, stamp=0.0)
    answers, barrier = [], threading.Barrier(2)

    def answer():
        barrier.wait()
        answers.append(agent.answer(state))
    threads = [threading.Thread(target=answer) for _ in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert sorted(a is None for a in answers) == [False, True]
    assert agent.answer(dataclasses.replace(state, stamp=0.001)) is not None


def test_the_first_step_waits_for_the_announcements(open_room):
    scenario, plan = open_room
    agent = _agent(scenario, plan)
    assert agent.waits_for_announcements
    assert agent.answer(_start_state(scenario), announcements_settled=False) is None
    answer = agent.answer(_start_state(scenario), announcements_settled=True)
    assert answer.command.is_control and answer.cell == 0 and not agent.waits_for_announcements


def test_a_restarted_robot_past_cell_0_waits_for_the_announcement_that_says_so(open_room):
    """Under load the others' latched announcements can arrive after the
    settling time: a state outside the cell they point to means wait."""
    scenario, plan = open_room
    agent = _agent(scenario, plan)
    mid = [0.5 * (lo + hi) for lo, hi in plan.cells[1].joints[0]]
    pose = np.array(scenario.goal_object, float)
    assert not plan.cells[0].contains(*pose, [mid, scenario.start_joints[1]])
    z = np.array([*base_pose(scenario.robots[0], pose, mid), *mid])
    state = MeasuredState(5.0, pose, np.zeros(3), z, np.zeros_like(z))
    assert agent.answer(state, announcements_settled=True) is None
    assert 'waiting' in agent.waiting_reason
    agent.receive_ready(1, 1, 4.0)    # the other's announcement, late
    answer = agent.answer(state, announcements_settled=True)
    assert answer.cell == 1 and answer.resumed and answer.announce == 1


def _opposes(effort, velocity) -> bool:
    """Whether the base's force opposes the base's velocity (x, y)."""
    return float(effort[:2] @ velocity[:2]) < 0.0


def test_nan_state_brakes_from_the_last_valid_one(open_room):
    scenario, plan = open_room
    agent = _agent(scenario, plan)
    moving = _start_state(scenario, 0.0, twist=(0.2, 0.0, 0.0),
                          dz=[0.2, 0.0, 0.0] + [0.0] * scenario.robots[0].n_joints)
    assert agent.answer(moving).command.is_control
    bad = dataclasses.replace(moving, stamp=0.001, dz=np.full(len(moving.dz), np.nan))
    answer = agent.answer(bad)
    assert answer.command.reason is Reason.INVALID
    assert np.all(np.isfinite(answer.command.effort)) and _opposes(answer.command.effort,
                                                                    moving.dz)
    short = dataclasses.replace(moving, stamp=0.002, z=moving.z[:2])
    assert agent.answer(short).command.reason is Reason.INVALID


def test_an_old_state_brakes_and_a_young_one_is_predicted(open_room):
    scenario, plan = open_room
    agent = _agent(scenario, plan, max_state_age=0.02)
    moving = _start_state(scenario, 0.0, twist=(0.2, 0.0, 0.0),
                          dz=[0.2, 0.0, 0.0] + [0.0] * scenario.robots[0].n_joints)
    assert agent.answer(moving, now=0.0).age == 0.0
    young = agent.answer(dataclasses.replace(moving, stamp=0.001), now=0.011)
    assert young.command.is_control and young.age == pytest.approx(0.01)
    old = agent.answer(dataclasses.replace(moving, stamp=0.002), now=0.1)
    assert old.command.reason is Reason.TOO_OLD and '98.0 ms old' in old.command.detail
    assert _opposes(old.command.effort, moving.dz)
    assert agent.stale('no state for 0.6 s').reason is Reason.STALE


def test_prediction_integrates_the_own_commands(open_room):
    scenario, plan = open_room
    agent = _agent(scenario, plan)
    first = agent.answer(_start_state(scenario, 0.0), now=0.0)
    assert first.command.is_control
    issued = agent._issued[-1]
    # A state 10 ms old: forward by the commanded accelerations, held since t = 0.
    state = _start_state(scenario, 0.0005)
    pose, twist, z, dz = agent._predict(state, 0.01)
    assert np.allclose(twist, 0.01 * issued.a_obj)
    assert np.allclose(pose, state.pose + 0.5 * 0.01 ** 2 * issued.a_obj)
    assert np.allclose(dz, 0.01 * issued.ddz)
    assert np.allclose(agent._predict(state, 0.0)[0], state.pose)


def test_a_command_is_computed_for_the_instant_it_takes_effect(open_room):
    # With a lead the command answers the state predicted to stamp + lead
    # (or to now once that has passed), and the prediction holds it from then.
    scenario, plan = open_room
    led, plain = _agent(scenario, plan, command_lead=0.01), _agent(scenario, plan)
    first = _start_state(scenario, 0.0)
    led.answer(first, now=0.0)
    plain.answer(first, now=0.0)
    assert led._issued[-1].t == pytest.approx(0.01) and plain._issued[-1].t == 0.0
    state = _start_state(scenario, 0.01)
    on_time = led.answer(state, now=0.01)
    assert on_time.age == 0.0 and led._issued[-1].t == pytest.approx(0.02)
    assert on_time.command.is_control
    # Later than the lead: the instant is now.
    assert led.answer(_start_state(scenario, 0.02), now=0.05).age == pytest.approx(0.03)
    assert led._issued[-1].t == pytest.approx(0.05)


def test_a_state_outside_the_cell_brakes(open_room):
    scenario, plan = open_room
    agent = _agent(scenario, plan)
    assert agent.answer(_start_state(scenario, 0.0)).command.is_control
    lo, hi = plan.cells[0].theta
    outside = _start_state(scenario, 2.0)   # 2 s later: a turn that far is physical
    outside = dataclasses.replace(outside, pose=outside.pose + [0.0, 0.0, (hi - lo) + 0.5])
    answer = agent.answer(outside)
    assert answer.command.reason is Reason.OUTSIDE and 'outside the funnel' in \
        answer.command.detail



def test_implausible_announcements_are_refused(open_room):
    """A forged /ready must not move the team (docs/robustness.md)."""
    scenario, plan = open_room
    agent = _agent(scenario, plan)
    assert agent.answer(_start_state(scenario, 2.0)).cell == 0
    assert 'no robot_5' in agent.receive_ready(5, 1, 2.0).refused
    assert 'no cell 7' in agent.receive_ready(1, 7, 2.0).refused
    assert 'ahead of the latest state' in agent.receive_ready(1, 1, 60.0).refused
    assert agent.receive_ready(0, 1, 2.0) == agent.receive_ready(0, 1, 2.0)   # own echo: ignored
    assert agent.latest_ready == {}
    assert 'older than the plan' in agent.receive_ready(1, 1, -5.0).refused
    # Ready for the next cell before the executed one began: no robot could be.
    assert 'before cell 0 started' in agent.receive_ready(1, 1, 0.5).refused
    news = agent.receive_ready(1, 1, 2.0)
    assert news.new and not news.refused and agent.latest_ready == {1: (1, 2.0)}


def test_the_filter_attenuates_noise_and_believes_a_jump(open_room):
    scenario, plan = open_room
    agent = _agent(scenario, plan)
    rng = np.random.default_rng(0)
    rest = _start_state(scenario, 0.0)
    agent._estimate(rest)
    errors = []
    for i in range(1, 400):   # 1 ms apart, 2 mm / 2 mrad of noise, nothing commanded
        noisy = dataclasses.replace(rest, stamp=i * 0.001, pose=rest.pose + rng.normal(0, 0.002, 3),
                                    z=rest.z + rng.normal(0, 0.002, rest.z.shape))
        est = agent._estimate(noisy)
        if i > 100:
            errors.append(np.concatenate([est.pose - rest.pose, est.z - rest.z]))
    assert np.std(errors) < 0.3 * 0.002
    jump = dataclasses.replace(rest, stamp=0.4, pose=rest.pose + [0.2, 0.0, 0.0])
    assert np.allclose(agent._estimate(jump).pose, jump.pose)   # beyond the gate: believed


def _decelerating(agent, scenario, steps=20, v0=1.0, decel=15.0, h=0.01):
    """Answer states of an object that stops at ``decel`` m/s² whatever this
    robot commands (a teammate's drives braking), then rests: the reasons, the
    governor after each step and the (filtered) pose it was computed from."""
    base = _start_state(scenario)
    reasons, governors, poses = [], [], []
    x = 0.0   # m travelled
    for i in range(steps):
        v = max(0.0, v0 - decel * h * i)
        pose = base.pose + [x, 0.0, 0.0]
        state = dataclasses.replace(base, stamp=h * i, pose=pose, twist=np.array([v, 0.0, 0.0]))
        reasons.append(agent.answer(state).command.reason)
        governors.append(agent.controller.p_gov.copy())
        poses.append(agent._estimate_at.pose)   # what the controller was given
        x += v * h
    return reasons, governors, poses


def test_an_object_that_stops_against_the_commands_brakes_the_robot_until_it_rests(open_room):
    scenario, plan = open_room
    agent = _agent(scenario, plan)
    reasons, governors, poses = _decelerating(agent, scenario)
    first = reasons.index(Reason.MISMATCH)
    assert reasons[0] is Reason.CONTROL and 1 <= first <= 5   # noticed within a few steps
    back = reasons.index(Reason.CONTROL, first)
    assert all(r is Reason.MISMATCH for r in reasons[first:back])
    assert back == math.ceil(1.0 / (15.0 * 0.01))   # the first state at rest: the law again
    # ... with the cell begun afresh from where the object rests (p_G <- p_L).
    assert np.allclose(governors[back], poses[back][:2])
    assert not np.allclose(governors[back - 1], poses[back][:2])


def test_the_team_brake_ends_on_the_measured_rest_not_on_the_estimate(open_room):
    """Every robot measures the same object, but each one's estimate is
    predicted from its own commands, and differs exactly while the robots
    disagree: a robot that ended its brake on its estimate resumed while a
    teammate still braked, and the grasps carried up to 96 N (pillar room).
    The first measurement at rest ends the brake, whatever the estimate."""
    scenario, plan = open_room
    agent = _agent(scenario, plan)
    reasons, _, poses = _decelerating(agent, scenario, steps=6, decel=40.0)
    assert reasons[-1] is Reason.MISMATCH
    at_rest = dataclasses.replace(_start_state(scenario, stamp=0.06), pose=poses[-1])
    answer = agent.answer(at_rest)
    assert float(np.abs(agent._estimate_at.twist).max()) > agent.gains.rest_speed
    assert answer.command.reason is Reason.CONTROL


def test_the_team_brake_can_be_turned_off(open_room):
    scenario, plan = open_room
    gains = ControlGains.from_parameters({'mismatch_accel': 0.0})
    agent = _agent(scenario, plan, gains=gains)
    assert set(_decelerating(agent, scenario)[0]) == {Reason.CONTROL}


# ------------------------------------------------------------ served goals: later plans


def _executing(scenario, plan) -> RobotAgent:
    agent = _agent(scenario, plan)
    answer = agent.answer(_start_state(scenario, stamp=0.0))
    assert answer is not None and answer.command.is_control
    return agent


def _finished(scenario, plan) -> RobotAgent:
    """An agent whose transport has ended: at rest at the goal of its plan
    (one cell, the goal where the object starts), as after a served goal."""
    from transport_common.plan import Task
    home = dataclasses.replace(plan, cells=plan.cells[:1], task=Task(
        scenario.start_object, scenario.start_joints, scenario.start_object))
    agent = _executing(scenario, home)
    assert agent._done(home)
    return agent


def test_a_later_plan_mid_transport_is_rejected(open_room):
    scenario, plan = open_room
    agent = _executing(scenario, plan)     # at the start, its goal far away
    verdict, text = agent.consider_plan(dataclasses.replace(plan, plan_id=1))
    assert verdict is PlanVerdict.REJECTED and 'has not reached its goal' in text
    assert agent.plan is plan


def test_a_later_plan_that_starts_where_the_robot_is_replaces_the_current_one(open_room):
    scenario, plan = open_room
    agent = _finished(scenario, plan)
    agent.receive_ready(1, 1, 0.0, plan_id=0)
    later = dataclasses.replace(plan, plan_id=1)
    agent.receive_ready(1, 1, 0.0, plan_id=1)       # heard before this robot has plan 1
    verdict, text = agent.consider_plan(later)
    assert verdict is PlanVerdict.PREPARE and 'plan 1' in text
    assert agent.plan is not later                  # the current one runs until adopted
    assert agent.adopt(agent.prepare(later))
    assert agent.plan is later and agent.cell == -1
    assert agent.latest_ready == {1: (1, 0.0)}      # plan 1's announcement, kept for it
    agent.receive_ready(1, 2, 0.005, plan_id=0)     # the finished plan's: ignored
    assert agent.latest_ready == {1: (1, 0.0)}


def test_a_later_plan_starts_when_the_whole_team_has_it(open_room):
    scenario, plan = open_room
    agent = _finished(scenario, plan)
    later = dataclasses.replace(plan, plan_id=1)
    agent.consider_plan(later)
    assert agent.adopt(agent.prepare(later))
    delay = agent.gains.ready_delay
    first = agent.answer(_start_state(scenario, stamp=1.0))
    assert first.command.reason is Reason.TEAM_START and first.announce == 0
    assert 'robot_1' in first.command.detail
    agent.receive_ready(1, 0, 1.02, plan_id=1)      # the teammate has it too, a little later
    held = agent.answer(_start_state(scenario, stamp=1.02 + delay - 0.005))
    assert held.command.reason is Reason.TEAM_START and held.announce is None
    started = agent.answer(_start_state(scenario, stamp=1.02 + delay))
    assert started.command.is_control and started.cell == 0


def test_a_later_plan_that_starts_elsewhere_is_rejected_and_changes_nothing(open_room):
    scenario, plan = open_room
    agent = _finished(scenario, plan)
    last = plan.cells[-1]
    elsewhere = dataclasses.replace(plan, plan_id=1, cells=(last,))   # where the goal is
    if last.contains(*scenario.start_object, scenario.start_joints):
        pytest.skip('the last cell holds the start')
    current = agent.plan
    verdict, text = agent.consider_plan(elsewhere)
    assert verdict is PlanVerdict.REJECTED and 'does not start where this robot is' in text
    assert agent.plan is current
    assert agent.answer(_start_state(scenario, stamp=0.01)).command.is_control


def test_a_later_plan_not_found_holds_still_at_once_and_an_older_one_is_ignored(open_room):
    scenario, plan = open_room
    agent = _executing(scenario, plan)
    cancel = dataclasses.replace(plan, plan_id=2, status='limit', cells=(), reason='canceled')
    verdict, text = agent.consider_plan(cancel)
    assert verdict is PlanVerdict.HOLD and 'canceled' in text
    answer = agent.answer(_start_state(scenario, stamp=0.01))
    assert answer.command.reason is Reason.HOLD and agent.controller is not None   # braking
    verdict, text = agent.consider_plan(dataclasses.replace(plan, plan_id=1))
    assert verdict is PlanVerdict.DIFFERENT and 'older' in text
    # After the hold, the next goal's plan from where the robots rest is taken.
    assert agent.consider_plan(dataclasses.replace(plan, plan_id=3))[0] is PlanVerdict.PREPARE
    assert agent.adopt(agent.prepare(agent._next)) and not agent.hold_still


def test_a_replacement_prepared_too_late_is_not_adopted(open_room):
    scenario, plan = open_room
    agent = _finished(scenario, plan)
    later = dataclasses.replace(plan, plan_id=1)
    assert agent.consider_plan(later)[0] is PlanVerdict.PREPARE
    controller = agent.prepare(later)
    agent.consider_plan(dataclasses.replace(plan, plan_id=2, status='limit', cells=()))
    assert not agent.adopt(controller) and agent.hold_still and agent.plan.plan_id == 2


# ------------------------------------------------------------ measurements that jump


def test_a_teleported_measurement_is_refused_and_the_real_ones_around_it_taken():
    from transport_robot.plausibility import JumpGuard
    guard = JumpGuard(angles=(2,))
    assert guard.check(0.0, [3.0, 4.5, 0.0]) == ''
    assert 'jumped 1.000' in guard.check(0.005, [4.0, 4.5, 0.0])     # 1 m in 5 ms
    for i in range(1, 6):                                            # forgeries in between
        assert guard.check(0.01 * i, [3.0 + 0.001 * i, 4.5, 0.0]) == ''
        assert guard.check(0.01 * i + 0.005, [4.0, 4.5, 0.0]) != ''
    assert guard.check(0.06, [3.005, 4.5, 2.0 * math.pi]) == ''     # a whole turn is no jump


def test_a_world_that_really_moved_is_believed_after_half_a_second():
    from transport_robot.plausibility import NEW_TRACK_TIME, JumpGuard
    guard = JumpGuard()
    guard.check(0.0, [0.0, 0.0])
    refused = [bool(guard.check(0.01 * i, [5.0, 0.0]))
               for i in range(1, int(NEW_TRACK_TIME / 0.01) + 3)]
    assert refused[0] and not refused[-1]
    assert refused.count(True) == int(NEW_TRACK_TIME / 0.01)
