"""Goals served one after another (docs/usage.md, "Goals as actions"), without ROS.

The planner node in serve mode (parameter ``serve``) hosts the
``/transport_object`` action; this module decides what happens to each goal,
so that the rules are tested alone and the node only translates messages:

* goals are queued in order of arrival and served one at a time: each is
  planned from the system's state when its turn comes (the object at rest
  where the last goal left it), published once on ``/plan`` with the next
  ``plan_id``, and executed by the robots;
* a goal ends with ``goal`` when the object rests at it in the plan's last
  cell; ``infeasible`` or ``limit`` when the planner finds no route (the
  robots, already at rest, hold still); ``stalled`` when no progress is made
  for ``no_progress_time`` s of simulated time; ``canceled`` when its client
  cancels it. Stalled and canceled goals first publish a plan that is not
  found (status limit, the reason saying why): every robot brakes and holds;
  the result comes once the object rests, so that the next goal starts from
  rest.

Times in s on the simulator's clock (the states' stamps); poses x, y in m,
theta in rad, world frame.
"""
from __future__ import annotations

import enum
from collections import deque
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from transport_common.announcements import Announcements
from transport_common.goal import at_goal, goal_errors
from transport_common.plan import CellPlan, PlanStats, PlanStatus
from transport_common.progress import ProgressWatch

# s of simulated time the object must rest after the brake plan before a
# stopped goal ends: the robots take the plan some milliseconds after it is
# published, and a result must not report rest before they all brake.
STOP_SETTLE = 0.5
# s of simulated time the object must stay at the goal (at_goal: 1 cm, 0.01
# rad, at rest) before the goal succeeds: it first arrives with a little
# ringing of the position loop, its speed crossing the 1 cm/s of "at rest"
# for some 0.3 s, and a robot handed the next plan in such a moment would
# find its transport unfinished and refuse the plan.
GOAL_SETTLE = 0.5


class Phase(enum.StrEnum):
    """A goal's phase: the action feedback's ``phase``."""

    QUEUED = 'queued'
    PLANNING = 'planning'
    EXECUTING = 'executing'
    STOPPING = 'stopping'


class Outcome(enum.StrEnum):
    """A goal's result ``outcome``: metrics.json's outcomes plus canceled."""

    GOAL = 'goal'
    INFEASIBLE = 'infeasible'
    LIMIT = 'limit'
    STALLED = 'stalled'
    CANCELED = 'canceled'


@dataclass(frozen=True)
class Feedback:
    """``cell`` 1-based (0 before execution), ``cells`` (0 before the plan),
    ``distance`` m from the object to the goal position."""

    phase: Phase
    cell: int
    cells: int
    distance: float


@dataclass(frozen=True)
class Result:
    outcome: Outcome
    position_error: float   # m
    orientation_error: float   # rad
    detail: str


@dataclass
class Goal:
    """One goal: ``handle`` is the node's (opaque here), ``label`` names it in logs."""

    handle: Any
    pose: tuple[float, float, float]
    label: str
    phase: Phase = Phase.QUEUED
    plan: CellPlan | None = None
    cancel_requested: bool = False
    began: float | None = None          # s: when its plan was published
    result: Result | None = None
    _stop: tuple[Outcome, str, float] | None = None   # why it is stopping, and since when
    _at_goal_since: float | None = None   # s: the object at the goal without a break since
    _counted: Announcements | None = None
    _watch: ProgressWatch | None = None
    _ready: list = field(default_factory=list)


@dataclass(frozen=True)
class _Announcement:
    robot_id: int
    cell_index: int
    stamp: float


class GoalService:
    """The goals of one system, in order. The node calls ``next_to_plan``
    when it can plan, ``planned`` with the planner's answer, ``cancel``,
    ``ready`` for every /ready announcement and ``update`` for every object
    state; ``publish`` (a list the node empties) holds the plans to publish
    on /plan, in order."""

    def __init__(self, n_robots: int, ready_delay: float, no_progress_time: float,
                 rest_speed: float, first_plan_id: int = 0):
        self.n_robots, self.ready_delay = n_robots, ready_delay
        self.no_progress_time, self.rest_speed = no_progress_time, rest_speed
        self.queue: deque[Goal] = deque()
        self.current: Goal | None = None
        self.next_plan_id = first_plan_id
        self.publish: list[CellPlan] = []
        self.t: float | None = None
        self.pose: np.ndarray = np.zeros(3)
        self.twist: np.ndarray = np.zeros(3)

    # ------------------------------------------------------------ goals in

    def submit(self, handle: Any, pose, label: str) -> Goal:
        x, y, theta = (float(v) for v in pose)
        goal = Goal(handle, (x, y, theta), label)
        self.queue.append(goal)
        return goal

    def cancel(self, goal: Goal) -> None:
        goal.cancel_requested = True

    def next_to_plan(self) -> tuple[Goal | None, list[Goal]]:
        """The goal to plan now (None: one is being served, or none waits),
        and the queued goals canceled before their turn (ended here)."""
        ended = []
        while self.current is None and self.queue:
            goal = self.queue.popleft()
            if goal.cancel_requested:
                self._end(goal, Outcome.CANCELED, 'canceled before its turn: nothing moved')
                ended.append(goal)
                continue
            goal.phase = Phase.PLANNING
            self.current = goal
            return goal, ended
        return None, ended

    def planned(self, goal: Goal, plan: CellPlan) -> Result | None:
        """The planner's answer for ``goal``: published (with the next plan_id)
        unless the goal was canceled meanwhile; the result when the goal ends
        here (canceled, or no route), else None (it executes)."""
        if goal.cancel_requested:
            return self._finish(goal, Outcome.CANCELED,
                                'canceled while planning: the plan was not published')
        plan = self._numbered(plan)
        goal.plan, goal.began = plan, self.t
        self.publish.append(plan)
        if plan.status != PlanStatus.FOUND:
            outcome = Outcome.INFEASIBLE if plan.status == PlanStatus.INFEASIBLE \
                else Outcome.LIMIT
            return self._finish(goal, outcome, plan.reason or str(plan.status))
        goal.phase = Phase.EXECUTING
        goal._counted = Announcements(self.n_robots, len(plan.cells), self.ready_delay,
                                      plan_stamp=self.t or 0.0)
        # the robots' transition points start from the plan's task (the system's
        # state when it was planned); a plan without one has only its goal
        start = plan.task.start_object if plan.task else goal.pose
        goal._watch = ProgressWatch(plan, start, goal.pose, self.no_progress_time)
        return None

    def _numbered(self, plan: CellPlan) -> CellPlan:
        plan = replace(plan, plan_id=self.next_plan_id)
        self.next_plan_id += 1
        return plan

    # ------------------------------------------------------------ the system's news

    def ready(self, robot_id: int, cell_index: int, stamp: float, plan_id: int) -> None:
        """An announcement on /ready; only those of the executed plan count
        (transport_common.announcements)."""
        goal = self.current
        if goal is None or goal._counted is None or goal.plan is None or \
                plan_id != goal.plan.plan_id:
            return
        goal._counted.offer(_Announcement(robot_id, cell_index, stamp),
                            stamp if self.t is None else self.t)

    def update(self, t: float, pose, twist) -> tuple[Feedback | None, Result | None]:
        """The object's state at ``t``: the current goal's feedback and, when
        it ends now, its result."""
        self.t, self.pose, self.twist = t, np.asarray(pose, float), np.asarray(twist, float)
        goal = self.current
        if goal is None:
            return None, None
        if goal.phase is Phase.PLANNING:
            return self.feedback(goal), None
        if goal.phase is Phase.EXECUTING:
            result = self._execute(goal)
        else:
            result = self._stopping(goal)
        return self.feedback(goal), result

    def _execute(self, goal: Goal) -> Result | None:
        assert goal.plan is not None and goal._counted is not None and goal._watch is not None
        if goal.cancel_requested:
            return self._stop_all(goal, Outcome.CANCELED, 'canceled by its client')
        t = self.t or 0.0
        cell = goal._counted.executing(t)
        if cell == len(goal.plan.cells) - 1 and at_goal(self.pose, self.twist, goal.pose)[0]:
            if goal._at_goal_since is None:
                goal._at_goal_since = t
            if t - goal._at_goal_since >= GOAL_SETTLE - 1e-9:
                took = goal._at_goal_since - (goal.began or 0.0)
                return self._finish(goal, Outcome.GOAL, f'{len(goal.plan.cells)} cells in '
                                                        f'{took:.2f} s of simulated time')
            return None
        goal._at_goal_since = None
        stalled = goal._watch.update(t, cell, self.pose)
        if stalled:
            return self._stop_all(goal, Outcome.STALLED, stalled)
        return None

    def _stop_all(self, goal: Goal, outcome: Outcome, detail: str) -> Result | None:
        """Brake every robot (a plan not found, the next plan_id) and end the
        goal once the object rests."""
        goal._stop = (outcome, detail, self.t or 0.0)
        goal.phase = Phase.STOPPING
        self.publish.append(self._numbered(CellPlan(
            scenario=goal.plan.scenario if goal.plan else '', status=PlanStatus.LIMIT,
            stats=PlanStats(), reason=f'{goal.label} {outcome}: braking and holding',
            task=goal.plan.task if goal.plan else None)))
        return self._stopping(goal)

    def _stopping(self, goal: Goal) -> Result | None:
        assert goal._stop is not None
        outcome, detail, since = goal._stop
        if (self.t or 0.0) < since + STOP_SETTLE or \
                float(np.abs(self.twist).max()) >= self.rest_speed:
            return None
        return self._finish(goal, outcome, f'{detail}; the robots hold at rest')

    # ------------------------------------------------------------ goals out

    def queued(self) -> list[tuple[Goal, Feedback]]:
        """The goals waiting behind another, with their feedback (the first in
        line while nothing is served is not waiting: it is planned next)."""
        waiting = list(self.queue)
        if self.current is None and waiting and not waiting[0].cancel_requested:
            waiting = waiting[1:]
        return [(g, self.feedback(g)) for g in waiting]

    def feedback(self, goal: Goal) -> Feedback:
        cells = len(goal.plan.cells) if goal.plan is not None else 0
        cell = 0
        # Stopping, the robots brake in the cell they were executing: say which.
        if goal.phase in (Phase.EXECUTING, Phase.STOPPING) and goal._counted is not None:
            cell = goal._counted.executing(self.t or 0.0) + 1
        distance = float(np.hypot(self.pose[0] - goal.pose[0], self.pose[1] - goal.pose[1]))
        return Feedback(goal.phase, cell, cells, distance)

    def _finish(self, goal: Goal, outcome: Outcome, detail: str) -> Result:
        result = self._end(goal, outcome, detail)
        if self.current is goal:
            self.current = None
        return result

    def _end(self, goal: Goal, outcome: Outcome, detail: str) -> Result:
        pos, ori = goal_errors(self.pose, goal.pose)
        goal.result = Result(outcome, float(pos[0]), float(ori[0]), detail)
        return goal.result
