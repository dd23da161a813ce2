"""Goals served one after another (transport_planner/serving.py), alone: the
queue, plan numbering, feedback, the end of a goal (at the goal, no route,
stalled, canceled before its turn, while planning, while executing) and the
brake plan that stops the robots. (Over DDS with the real nodes:
test_serve.py.)"""
import dataclasses

import pytest

from scenario_fixtures import TWO_CELLS
from transport_planner.serving import GOAL_SETTLE, STOP_SETTLE, GoalService, Outcome, Phase

REST = 0.05
DELAY = 0.02


@pytest.fixture(scope='module')
def open_room(planned):
    scenario, plan = planned('open_room', **TWO_CELLS)
    assert plan.status == 'found' and len(plan.cells) >= 2
    return scenario, plan


def _service(scenario, no_progress_time=60.0) -> GoalService:
    return GoalService(scenario.n_robots, DELAY, no_progress_time, REST)


def _all_ready(service, cell, stamp, plan_id=0):
    for k in range(2):
        service.ready(k, cell, stamp, plan_id)


def test_goals_are_served_in_order_each_with_the_next_plan_id(open_room):
    scenario, plan = open_room
    service = _service(scenario)
    first = service.submit('a', scenario.goal_object, 'goal 1')
    assert service.queued() == []        # nothing ahead of it: planned next, not queued
    second = service.submit('b', scenario.start_object, 'goal 2')
    assert [g for g, _ in service.queued()] == [second]
    goal, ended = service.next_to_plan()
    assert goal is first and goal.phase is Phase.PLANNING and not ended
    assert [(g, f.phase) for g, f in service.queued()] == [(second, Phase.QUEUED)]
    assert service.next_to_plan() == (None, [])          # one at a time
    feedback, result = service.update(0.0, scenario.start_object, (0, 0, 0))
    assert feedback.phase is Phase.PLANNING and feedback.cells == 0 and result is None
    assert service.planned(first, plan) is None
    assert [p.plan_id for p in service.publish] == [0]
    feedback, _ = service.update(0.1, scenario.start_object, (0, 0, 0))
    assert (feedback.phase, feedback.cell, feedback.cells) == (Phase.EXECUTING, 1,
                                                              len(plan.cells))
    assert feedback.distance == pytest.approx(4.0)        # open_room: (3, 4.5) to (7, 4.5)
    for c in range(1, len(plan.cells)):
        service.update(1.0 + c, scenario.start_object, (0, 0, 0))
        _all_ready(service, c, 1.0 + c)
    service.ready(0, 1, 9.0, plan_id=7)                   # another plan's: ignored
    # At the goal, but still ringing (1.5 cm/s, above "at rest"), then at rest:
    # the goal succeeds only after GOAL_SETTLE at rest there without a break.
    assert service.update(19.0, scenario.goal_object, (0, 0, 0))[1] is None
    assert service.update(19.2, scenario.goal_object, (0.015, 0, 0))[1] is None
    assert service.update(19.5, scenario.goal_object, (0, 0, 0))[1] is None
    assert service.update(19.5 + 0.9 * GOAL_SETTLE, scenario.goal_object, (0, 0, 0))[1] is None
    feedback, result = service.update(19.5 + GOAL_SETTLE, scenario.goal_object, (0, 0, 0))
    assert result.outcome is Outcome.GOAL and result.position_error == 0.0
    assert f'{len(plan.cells)} cells' in result.detail
    assert service.current is None and first.result is result
    goal, _ = service.next_to_plan()
    assert goal is second
    service.planned(second, plan)
    assert [p.plan_id for p in service.publish] == [0, 1]


def test_no_route_ends_the_goal_at_once_and_the_plan_still_goes_out(open_room):
    scenario, plan = open_room
    service = _service(scenario)
    goal = service.submit('a', scenario.goal_object, 'goal 1')
    service.next_to_plan()
    none = dataclasses.replace(plan, status='infeasible', cells=(), reason='sealed')
    result = service.planned(goal, none)
    assert result.outcome is Outcome.INFEASIBLE and result.detail == 'sealed'
    assert service.publish[0].status == 'infeasible' and service.current is None


def test_a_canceled_goal_brakes_the_robots_and_ends_once_the_object_rests(open_room):
    scenario, plan = open_room
    service = _service(scenario)
    goal = service.submit('a', scenario.goal_object, 'goal 1')
    service.next_to_plan()
    service.update(0.0, scenario.start_object, (0, 0, 0))
    service.planned(goal, plan)
    service.publish.clear()
    service.update(1.0, (4.0, 4.5, 0.2), (0.3, 0.0, 0.0))
    service.cancel(goal)
    feedback, result = service.update(1.1, (4.03, 4.5, 0.2), (0.3, 0.0, 0.0))
    assert feedback.phase is Phase.STOPPING and result is None
    assert (feedback.cell, feedback.cells) == (1, len(plan.cells))   # where they brake
    (brake,) = service.publish
    assert brake.status == 'limit' and not brake.cells and brake.plan_id == 1
    assert 'canceled' in brake.reason
    _, result = service.update(1.2, (4.05, 4.5, 0.2), (0.01, 0.0, 0.0))
    assert result is None                                 # at rest, but not for STOP_SETTLE yet
    _, result = service.update(1.1 + STOP_SETTLE, (4.05, 4.5, 0.2), (0.01, 0.0, 0.0))
    assert result.outcome is Outcome.CANCELED and result.position_error == pytest.approx(2.95)
    assert len(service.publish) == 1                      # one brake plan only


def test_cancels_before_the_turn_and_while_planning_publish_nothing(open_room):
    scenario, plan = open_room
    service = _service(scenario)
    planning = service.submit('a', scenario.goal_object, 'goal 1')
    queued = service.submit('b', scenario.goal_object, 'goal 2')
    service.next_to_plan()
    service.cancel(queued)
    service.cancel(planning)
    result = service.planned(planning, plan)
    assert result.outcome is Outcome.CANCELED and 'not published' in result.detail
    goal, ended = service.next_to_plan()
    assert goal is None and ended == [queued] and queued.result.outcome is Outcome.CANCELED
    assert service.publish == [] and service.next_plan_id == 0


def test_no_progress_ends_the_goal_as_stalled_after_braking(open_room):
    scenario, plan = open_room
    service = _service(scenario, no_progress_time=5.0)
    goal = service.submit('a', scenario.goal_object, 'goal 1')
    service.next_to_plan()
    service.update(0.0, scenario.start_object, (0, 0, 0))
    service.planned(goal, plan)
    for t in (0.1, 2.0, 4.0):
        assert service.update(t, scenario.start_object, (0, 0, 0))[1] is None
    feedback, result = service.update(5.2, scenario.start_object, (0, 0, 0))
    assert feedback.phase is Phase.STOPPING and result is None
    assert service.publish[-1].status == 'limit' and 'stalled' in service.publish[-1].reason
    _, result = service.update(5.2 + STOP_SETTLE, scenario.start_object, (0, 0, 0))
    assert result.outcome is Outcome.STALLED and 'no progress' in result.detail
