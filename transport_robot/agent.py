"""One robot's whole behaviour, without ROS: the robot agent.

The ``robot`` node (robot_node.py) and the in-process closed loop
(transport_system/closed_loop.py) both drive this class, so what the tests
and benchmarks measure is what the nodes do. Events in, commands out:

* ``consider_plan`` decides what a received plan means (prepare it, the same
  plan again, a different plan while executing one, hold still, or refuse;
  a later plan of a served goal replaces the current one once its
  transport has ended, when it starts where the robot is);
  ``prepare`` builds the controller (slow: one harmonic map per cell; the node
  runs it off its executor thread) and ``adopt`` installs it;
* ``receive_ready`` records another robot's (or its own) announcement;
* ``answer`` turns one measured state into a ``Command`` and possibly an
  announcement, or None when it must not be answered yet (no usable plan,
  the first step still waits for the others' announcements, or a stamp
  already answered);
* ``stale`` is the command when no state has come for too long.

Every command that is not the control law's is a **brake** (docs/method.md,
"Safe stop"): the object is driven to rest, and this robot's joints with it,
through the same exact decoupling as the law, so the robots' efforts stay
consistent with the rigid grasps. It is computed from the freshest valid
state this robot has; only before any valid state is it zero effort.

Delay compensation (docs/method.md, "Delay"): a state ``age`` seconds old is
predicted forward to the instant its command takes effect (``command_lead``
after the state, or now if that has passed) from this robot's own past
commanded accelerations (its own model and its own commands; no other
robot's state), up to ``max_state_age``; an older state is braked on. Before that, each
measurement is blended with the previous estimate predicted the same way
(docs/method.md, "Noise").

Thread safety: every method takes the agent's lock, so a state answered from
the preparation thread and from the executor is answered once.

Units: SI; times in seconds on the time base all robots share (the states'
header stamps).
"""
from __future__ import annotations

import enum
import math
import threading
from collections import deque
from dataclasses import dataclass

import numpy as np

from transport_common.announcements import FUTURE_STAMP, PAST_STAMP
from transport_common.goal import at_goal
from transport_common.plan import CellPlan, PlanStatus, plan_problems
from transport_common.scenario import Scenario
from transport_robot.controller import ControlGains, RobotController
from transport_robot.plausibility import JumpGuard
from transport_robot.ppc import OutsideFunnel

# Announcements heard before the plan, kept (the latest) until it says which cells exist.
# (Which announcements count: transport_common/announcements.py, FUTURE_STAMP, PAST_STAMP.)
PENDING_ANNOUNCEMENTS = 64
# s: a measurement this long after the last estimate restarts the filter from it.
FILTER_RESET = 0.1
# m or rad: a measurement this far from the prediction is believed at once (a
# jump the filter would otherwise hide, e.g. a state outside the cell).
FILTER_GATE = 0.05


class PlanVerdict(enum.Enum):
    """What a received plan means to a robot."""

    PREPARE = 'prepare'        # a usable plan: build the controller for it
    SAME = 'same'              # the plan being executed again (a restarted planner)
    DIFFERENT = 'different'    # another plan while executing one: ignored
    HOLD = 'hold'              # status infeasible or limit: hold still
    REJECTED = 'rejected'      # inconsistent with the scenario: nothing moves


class Reason(enum.Enum):
    """Why a command is what it is."""

    CONTROL = 'control'                  # the control law
    HOLD = 'hold'                        # the plan says there is no route
    TOO_OLD = 'state too old'            # older than max_state_age
    INVALID = 'invalid state'            # NaN or wrong size
    OUTSIDE = 'state outside the cell'   # the funnels are undefined there
    MISMATCH = 'the object does not move as commanded'   # a teammate brakes ("Team brake")
    STALE = 'no state'                   # none for state_timeout
    TEAM_START = 'waiting for the team to start the plan'   # a later plan (a served goal)
    ALARM = 'two publishers'             # on an input topic (transport_common/sources.py)


@dataclass(frozen=True)
class MeasuredState:
    """The object's measured pose (x, y, θ; m, rad) and twist (world frame),
    this robot's joint positions and velocities z, ż (base x, y, yaw, then the
    arm), all of time ``stamp`` (s)."""

    stamp: float
    pose: np.ndarray
    twist: np.ndarray
    z: np.ndarray
    dz: np.ndarray

    def is_valid(self, n_joints: int) -> bool:
        if len(self.pose) != 3 or len(self.twist) != 3:
            return False
        if len(self.z) != n_joints or len(self.dz) != n_joints:
            return False
        return bool(np.all(np.isfinite(np.concatenate([self.pose, self.twist,
                                                       self.z, self.dz]))))


@dataclass(frozen=True)
class Command:
    """An effort (base x, y, yaw, then the arm joints; N, N m) and why."""

    effort: np.ndarray
    reason: Reason
    detail: str = ''

    @property
    def is_control(self) -> bool:
        return self.reason is Reason.CONTROL


@dataclass(frozen=True)
class Answer:
    """The command for one state; the cell to announce ready for (or None);
    the cell executed, and whether this step started executing it (``resumed``:
    the first step of a robot joining mid-run started past cell 0)."""

    command: Command
    announce: int | None
    cell: int
    cell_changed: bool
    resumed: bool
    age: float


@dataclass(frozen=True)
class ReadyNews:
    """What an announcement changed: ``new`` (a higher cell than known for
    that robot), ``late`` (it arrived after it should have taken effect: this
    robot switches later than the others), ``refused`` (why it was ignored)."""

    new: bool = False
    late: bool = False
    refused: str = ''


@dataclass(frozen=True)
class _Issued:
    """A command this robot issued at time t: the object's and its own joints'
    desired accelerations (what the prediction integrates)."""

    t: float
    a_obj: np.ndarray
    ddz: np.ndarray


class RobotAgent:
    """The behaviour of robot ``robot_id`` of ``scenario``.

    ``max_state_age`` (s): the oldest state acted on (predicted forward);
    older ones are braked on. ``command_lead`` (s): how long after the
    stamp of the state it answers a command takes effect (a real-time
    simulator's ``command_delay``; 0 in lock-step, where the world waits):
    every command is computed for that instant, from the state predicted
    to it, so that all robots' commands for one instant agree.
    ``brake_rate`` (1/s): see ``ControlGains``."""

    def __init__(self, scenario: Scenario, robot_id: int, gains: ControlGains = ControlGains(),
                 max_state_age: float = math.inf, command_lead: float = 0.0):
        self.scenario = scenario
        self.robot_id = robot_id
        self.robot = scenario.robots[robot_id]
        self.n_joints = 3 + self.robot.n_joints
        self.gains = gains
        self.max_state_age = max_state_age
        self.command_lead = command_lead
        self.plan: CellPlan | None = None
        self._next: CellPlan | None = None    # a replacement being prepared
        # A replacement starts with the team (_start_with_team): robot -> stamp of its
        # announcement of the plan's cell 0.
        self._team_start = False
        self._start_ready: dict[int, float] = {}
        self.controller: RobotController | None = None
        self.hold_still = False
        self.latest_ready: dict[int, tuple[int, float]] = {}   # robot -> (cell, stamp s)
        self._pending: deque = deque(maxlen=PENDING_ANNOUNCEMENTS)   # heard before the plan
        self.answered: float | None = None
        self.cell = -1
        self.waiting_reason = ''   # why the first step waits (for the node's log)
        self._last_valid: MeasuredState | None = None
        # Measurements that jump are faults, dropped by the node (plausibility.py).
        self.odom_guard = JumpGuard(angles=(2,))     # the object's x, y, theta
        self.joints_guard = JumpGuard(angles=(2,))   # base x, y, yaw, the arm
        self._estimate_at: MeasuredState | None = None   # the filtered state (_estimate)
        self._issued: deque[_Issued] = deque()
        # The object's acceleration beyond this robot's commands (m/s², rad/s²), and
        # whether it brakes with the team for it (docs/method.md, "Team brake").
        self.mismatch: np.ndarray = np.zeros(3)
        self.team_braking = False
        # The object's velocity change this robot's commands made so far (m/s,
        # rad/s), the measured velocity less it (filtered), and that over the
        # last mismatch_time as (stamp, value): the mismatch's window.
        self._commanded_dv: np.ndarray = np.zeros(3)
        self._unexplained: np.ndarray = np.zeros(3)
        self._velocity_window: deque[tuple[float, np.ndarray]] = deque()
        self._lock = threading.RLock()

    # ------------------------------------------------------------ plan

    def consider_plan(self, plan: CellPlan) -> tuple[PlanVerdict, str]:
        """What ``plan`` means now, and a sentence saying so. A plan to
        prepare is remembered; call ``prepare`` and ``adopt`` next.

        The first plan is taken as it comes. After it, only a plan with a
        higher ``plan_id`` replaces the current one (a goal served after it,
        docs/usage.md "Goals as actions"): one that is not found (a cancel, or no
        route) at once, to hold still; a found one only once the current
        transport has ended (this robot rests at its goal in the last cell,
        or holds still) and only when it starts where this robot is (its
        last state in the new first cell), so that nothing jumps. The same
        plan again changes nothing; any other is ignored."""
        with self._lock:
            current = self._next or self.plan
            if current is not None:
                return self._consider_replacement(current, plan)
            if plan.status != PlanStatus.FOUND:
                self.plan, self.hold_still = plan, True
                return PlanVerdict.HOLD, self._hold_text(plan)
            problems = plan_problems(plan, self.scenario.joint_counts)
            if problems:
                return PlanVerdict.REJECTED, f'rejected plan: {problems[0]}; not moving'
            self.plan = plan
            self._take_pending(plan.plan_id)
            return PlanVerdict.PREPARE, self._prepare_text(plan)

    def _consider_replacement(self, current: CellPlan, plan: CellPlan) -> tuple[PlanVerdict, str]:
        if plan.plan_id == current.plan_id:
            if plan.same_route(current):
                # A restarted planner publishes again; the execution must not restart.
                return PlanVerdict.SAME, ('the same plan again (planner restarted?): '
                                          'continuing the current execution')
            return PlanVerdict.DIFFERENT, (f'a different plan {plan.plan_id} arrived while '
                                           f'executing plan {current.plan_id}: ignored')
        if plan.plan_id < current.plan_id:
            return PlanVerdict.DIFFERENT, (f'plan {plan.plan_id} is older than the current '
                                           f'plan {current.plan_id}: ignored')
        if plan.status != PlanStatus.FOUND:
            self._next = None
            self._switch(plan)
            self.hold_still = True
            return PlanVerdict.HOLD, self._hold_text(plan)
        problems = plan_problems(plan, self.scenario.joint_counts)
        if problems:
            return PlanVerdict.REJECTED, f'rejected plan {plan.plan_id}: {problems[0]}; ' \
                'keeping the current one'
        if current.status == PlanStatus.FOUND and not self._done(current):
            # A served goal's plan comes after the last goal ended: at its goal,
            # or braked by a plan that is not found. One mid-transport is not.
            return PlanVerdict.REJECTED, (f'rejected plan {plan.plan_id}: plan '
                                          f'{current.plan_id} has not reached its goal; '
                                          'keeping it')
        s = self._last_valid
        if s is None or not plan.cells[0].contains_states(
                s.pose, {self.robot_id: [s.z[3:]]})[0]:
            where = 'no state yet' if s is None else \
                f'the object at ({s.pose[0]:.3f}, {s.pose[1]:.3f}, {s.pose[2]:.3f})'
            return PlanVerdict.REJECTED, (f'rejected plan {plan.plan_id}: it does not start '
                                          f'where this robot is ({where}); keeping the '
                                          'current one')
        self._next = plan
        return PlanVerdict.PREPARE, self._prepare_text(plan)

    def _done(self, plan: CellPlan) -> bool:
        """Whether this robot rests at ``plan``'s goal, in its last cell."""
        s = self._last_valid
        if s is None or self._next is not None or self.cell != len(plan.cells) - 1:
            return False
        goal = plan.task.goal_object if plan.task is not None else self.scenario.goal_object
        return bool(at_goal(s.pose, s.twist, goal)[0])

    @staticmethod
    def _hold_text(plan: CellPlan) -> str:
        return f'plan {plan.plan_id} status {plan.status}: holding still' + \
            (f' ({plan.reason})' if plan.reason else '')

    @staticmethod
    def _prepare_text(plan: CellPlan) -> str:
        return (f'received plan {plan.plan_id}: status found, {len(plan.cells)} cells; '
                'preparing the harmonic maps')

    def _switch(self, plan: CellPlan) -> None:
        """Make ``plan`` the current one: the announcements of the last one no
        longer count, those heard for this one do."""
        self.plan = plan
        self.latest_ready = {}
        self._start_ready = {}
        self._team_start = plan.status == PlanStatus.FOUND
        self.cell = -1
        self.team_braking = False
        self._take_pending(plan.plan_id)

    def _take_pending(self, plan_id: int) -> None:
        pending, self._pending = self._pending, deque(maxlen=PENDING_ANNOUNCEMENTS)
        for k, c, t, p in pending:
            if p > plan_id:
                self._pending.append((k, c, t, p))   # for a plan still to come
            elif p == plan_id:
                self._offer(k, c, t)

    def scenario_of(self, plan: CellPlan) -> Scenario:
        """The scenario with the plan's start and goal (a served goal's)."""
        t = plan.task
        return self.scenario if t is None else \
            self.scenario.with_task(t.start_object, t.start_joints, t.goal_object)

    def prepare(self, plan: CellPlan) -> RobotController:
        """The controller for ``plan`` (no lock: it may take seconds)."""
        return RobotController(self.scenario_of(plan), plan, self.robot_id, self.gains)

    def adopt(self, controller: RobotController) -> bool:
        """Start using ``controller``, with every announcement heard so far
        for its plan. False (nothing changes) when its plan is no longer the
        one to execute (a later plan arrived while it was prepared)."""
        with self._lock:
            plan = controller.plan
            if self._next is not None and plan is self._next:
                self._next = None
                self.controller = None   # its announcements are judged for the new plan alone
                self._switch(plan)
                self.hold_still = False
            elif plan is not self.plan:
                return False
            for k, (cell, stamp) in self.latest_ready.items():
                controller.receive_ready(k, cell, stamp)
            self.controller = controller
            return True

    # ------------------------------------------------------------ announcements

    def receive_ready(self, robot_id: int, cell_index: int, stamp: float,
                      plan_id: int = 0) -> ReadyNews:
        """``robot_id`` is ready for ``cell_index`` of plan ``plan_id``
        (announced at ``stamp``). One for an earlier plan is ignored (the
        latched announcements of a finished plan), one for a later plan kept
        until that plan comes.
        This robot's own announcements are its controller's business (the
        echo from /ready is ignored); an implausible one is refused with the
        reason (docs/robustness.md, "Hostile inputs"): no such robot or cell,
        a cell more than two ahead of the one executed (no robot can be: it
        needs this robot's announcement for the one before), or a stamp in
        the future of the states seen."""
        with self._lock:
            if robot_id == self.robot_id:
                return ReadyNews()
            if self.plan is None or plan_id > self.plan.plan_id:
                # Judged once the plan says which cells exist (a late joiner
                # hears the latched announcements before the plan, maybe).
                if 0 <= robot_id < self.scenario.n_robots:
                    self._pending.append((robot_id, cell_index, stamp, plan_id))
                return ReadyNews()
            if plan_id < self.plan.plan_id:
                return ReadyNews()
            if cell_index == 0:
                return ReadyNews(new=self._offer(robot_id, 0, stamp))
            refused = self._implausible(robot_id, cell_index, stamp)
            if refused:
                return ReadyNews(refused=refused)
            new = self._take(robot_id, cell_index, stamp)
            late = self.controller is not None and \
                not self.controller.receive_ready(robot_id, cell_index, stamp)
            return ReadyNews(new=new, late=late)

    def _offer(self, robot_id: int, cell_index: int, stamp: float) -> bool:
        """Take an announcement of the current plan if plausible: cell 0 is a
        robot ready to start a later plan with the team (_start_with_team),
        counted only while this robot waits for that (finite stamps), any
        other cell as ``_take``. Whether it is new."""
        if cell_index == 0:
            if not self._team_start or not math.isfinite(stamp) or \
                    robot_id in self._start_ready:
                return False
            self._start_ready[robot_id] = stamp
            return True
        if self._implausible(robot_id, cell_index, stamp):
            return False
        return self._take(robot_id, cell_index, stamp)

    def _take(self, robot_id: int, cell_index: int, stamp: float) -> bool:
        """Remember the announcement: a higher cell, or the same one announced
        earlier (the first announcement for a cell counts, as in the
        metrics: a copy stamped later cannot delay the switch). Whether it is new."""
        cell, first = self.latest_ready.get(robot_id, (-1, math.inf))
        if cell_index > cell or (cell_index == cell and stamp < first):
            self.latest_ready[robot_id] = (cell_index, stamp)
            return cell_index > cell
        return False

    def _implausible(self, robot_id: int, cell_index: int, stamp: float) -> str:
        if not 0 <= robot_id < self.scenario.n_robots:
            return f'no robot_{robot_id} in this scenario'
        if self.plan is not None and self.plan.cells and \
                not 1 <= cell_index < len(self.plan.cells):
            return f'no cell {cell_index} to be ready for (the plan has {len(self.plan.cells)})'
        if self.controller is not None and self.controller.started and \
                cell_index > self.cell + 2:
            return f'cell {cell_index} is more than two ahead of the executed {self.cell}'
        if not math.isfinite(stamp) or stamp < 0.0:
            return f'stamp {stamp:.3f} s is older than the plan'
        if self.answered is not None and stamp > self.answered + FUTURE_STAMP:
            return f'stamp {stamp:.3f} s is ahead of the latest state ({self.answered:.3f} s)'
        started = self.controller.cell_began if self.controller is not None else None
        if started is not None and cell_index > self.cell and stamp < started - PAST_STAMP:
            # Ready for a cell after the executed one, the announcer must be
            # executing it: its stamp cannot precede the cell's start.
            return f'stamp {stamp:.3f} s is before cell {self.cell} started ({started:.3f} s)'
        return ''

    @property
    def waits_for_announcements(self) -> bool:
        """Whether the next step decides the starting cell (a robot joining a
        running transport must first hear the others' latest announcements)."""
        return self.controller is not None and not self.controller.started

    @property
    def others_heard(self) -> int:
        return sum(1 for k in self.latest_ready if k != self.robot_id)

    # ------------------------------------------------------------ states

    def answer(self, state: MeasuredState, now: float | None = None,
               announcements_settled: bool = True, t: float | None = None,
               alarm: str = '') -> Answer | None:
        """The answer to ``state``; ``now`` (s, shared time base) is the time
        it is answered at (None: unknown, the state is taken as current);
        ``t`` the robot's own clock (default: the state's time, predicted);
        ``alarm``: why an input cannot be trusted now (a brake, from this
        state). None when the state must not be answered (yet)."""
        with self._lock:
            if not (self.hold_still or self.controller is not None):
                return None  # no usable plan yet: let a lock-step simulation wait
            if self.waits_for_announcements and not (
                    announcements_settled and self._fits_a_cell(state)):
                return None  # the first step decides the cell: it needs the others' news
            if state.stamp == self.answered:
                return None
            self.answered = state.stamp
            age = 0.0 if now is None else max(0.0, now - state.stamp)
            # The instant the command takes effect: its lead after the state,
            # or now when the answer is later than that.
            ahead = max(age, self.command_lead)
            valid = state.is_valid(self.n_joints)
            if valid:
                self._last_valid = state
            if self.hold_still:
                return self._answer(self._brake(Reason.HOLD, ''), age)
            if not valid:
                return self._answer(self._brake(Reason.INVALID, 'NaN or wrong size'), age)
            if alarm:
                return self._answer(self._brake(Reason.ALARM, alarm, state.stamp + ahead), age)
            if age > self.max_state_age:
                return self._answer(self._brake(
                    Reason.TOO_OLD, f'{age * 1000:.1f} ms old, more than max_state_age '
                                    f'{self.max_state_age * 1000:.1f} ms',
                    state.stamp + ahead), age)
            if self._team_start:
                return self._start_with_team(state, age, ahead, t)
            return self._control(state, age, ahead, t)

    def _start_with_team(self, state: MeasuredState, age: float, ahead: float,
                         t: float | None) -> Answer:
        """A later plan starts when the whole team has it (docs/usage.md, "Goals as
        actions"): this robot announces cell 0 of it once, holds still, and
        starts at the first state ``ready_delay`` after the last robot's
        announcement, as cells switch, so that no robot pulls the object
        while a teammate still holds it."""
        announce = None
        if self.robot_id not in self._start_ready:
            self._start_ready[self.robot_id] = state.stamp
            announce = 0
        if len(self._start_ready) == self.scenario.n_robots and \
                state.stamp >= max(self._start_ready.values()) + self.gains.ready_delay - 1e-9:
            self._team_start = False
            return self._control(state, age, ahead, t)
        waiting = [f'robot_{k}' for k in range(self.scenario.n_robots)
                   if k not in self._start_ready]
        return self._answer(self._brake(
            Reason.TEAM_START, 'waiting for ' + (', '.join(waiting) or 'the ready delay'),
            state.stamp + ahead), age, announce=announce)

    def _fits_a_cell(self, state: MeasuredState) -> bool:
        """Whether the first step can start: the state lies in the cell the
        announcements heard so far point to. A robot restarted mid-run whose
        state is past cell 0 waits for the announcements that say so (late
        under load) instead of starting in the wrong cell; ``waiting_reason``
        says why for the node's log."""
        assert self.controller is not None
        if not state.is_valid(self.n_joints):
            return True   # answered (with a brake) by answer()
        if self.controller.can_start(state.pose, state.z[3:]):
            self.waiting_reason = ''
            return True
        self.waiting_reason = ('this robot\'s state lies in none of the cells the '
                               'announcements heard so far allow: waiting for more')
        return False

    def stale(self, detail: str) -> Command:
        """The command when no state has arrived for too long."""
        with self._lock:
            return self._brake(Reason.STALE, detail)

    def _answer(self, command: Command, age: float, announce=None, resumed=False) -> Answer:
        return Answer(command, announce, self.cell, False, resumed, age)

    def _control(self, state: MeasuredState, age: float, ahead: float,
                 t: float | None) -> Answer:
        """The law's command for the instant ``ahead`` s after the state
        (``age`` s: how old the state is now)."""
        c = self.controller
        assert c is not None   # answer() only controls with a prepared plan
        estimate = self._estimate(state)
        if self._team_brake(state):
            return self._answer(self._brake(
                Reason.MISMATCH, 'its acceleration is '
                f'{float(np.abs(self.mismatch).max()):.1f} m/s² off this robot\'s commands '
                '(a teammate not following the law?): braking with the team until it rests',
                state.stamp + ahead), age)
        pose, twist, z, dz = self._predict(estimate, ahead)
        t_law = (state.stamp if t is None else t) + ahead
        before = c.started
        try:
            out = c.step(t_law, pose, twist, z, dz, stamp=state.stamp)
        except OutsideFunnel as exc:
            return self._answer(self._brake(Reason.OUTSIDE, str(exc), state.stamp + ahead), age)
        self._issued.append(_Issued(state.stamp + ahead, out.object_accel, out.joint_accel))
        changed = out.cell != self.cell
        resumed = not before and out.cell > 0
        self.cell = out.cell
        return Answer(Command(out.effort, Reason.CONTROL), out.announce, out.cell, changed,
                      resumed, age)

    def _estimate(self, state: MeasuredState) -> MeasuredState:
        """The measurement fused with the previous estimate predicted to its
        stamp from this robot's own commands (docs/method.md, "Noise"): each
        robot measures independently, and in the narrow funnels of a long plan
        2 mrad of noise, amplified by the funnels' stiffness, set the robots'
        torques against each other. First-order blending with the time
        constants filter_position_time and filter_velocity_time (0: none)."""
        g, est = self.gains, self._estimate_at
        h = state.stamp - est.stamp if est is not None else 0.0
        if est is None or not 0.0 < h <= FILTER_RESET:
            self._estimate_at = state
            self._restart_mismatch(state)   # nothing to compare with
            # Back from a gap (lost states, a stopped process): the others may be
            # braking; join them until the object is at rest ("Team brake").
            self.team_braking = est is not None and self.gains.mismatch_accel > 0.0
            return state
        pose, twist, z, dz = self._predict(est, h)
        ap = 1.0 - math.exp(-h / g.filter_position_time) if g.filter_position_time > 0 else 1.0
        av = 1.0 - math.exp(-h / g.filter_velocity_time) if g.filter_velocity_time > 0 else 1.0
        d_pose, d_z = state.pose - pose, state.z - z
        d_pose[2] = math.remainder(float(d_pose[2]), 2.0 * math.pi)   # angles: the short way
        d_z[2] = math.remainder(float(d_z[2]), 2.0 * math.pi)
        if max(float(np.abs(d_pose).max()), float(np.abs(d_z).max(initial=0.0))) > FILTER_GATE:
            self._estimate_at = state   # a real jump, not noise: believe the measurement
            return state
        fused = MeasuredState(state.stamp, pose + ap * d_pose, twist + av * (state.twist - twist),
                              z + ap * d_z, dz + av * (state.dz - dz))
        self._estimate_at = fused
        self._update_mismatch(state, twist - est.twist, h)
        return fused

    def _update_mismatch(self, state: MeasuredState, commanded_dv: np.ndarray,
                         h: float) -> None:
        """The object's acceleration beyond this robot's commands (m/s², rad/s²;
        docs/method.md, "Team brake"). The unexplained velocity, the measured
        one less every change this robot's commands made (``commanded_dv`` in
        the h s since the last state), is filtered over mismatch_time / 2; its
        change over the last mismatch_time (or a little more), over that time,
        is the mismatch. Commanded motion cancels without lag, and a fixed
        window keeps the noise low whatever the control rate: a false alarm
        would make this robot brake against a team that does not."""
        self._commanded_dv = self._commanded_dv + commanded_dv
        gain = 1.0 - math.exp(-2.0 * h / self.gains.mismatch_time)
        self._unexplained = self._unexplained + gain * (
            state.twist - self._commanded_dv - self._unexplained)
        window = self._velocity_window
        window.append((state.stamp, self._unexplained))
        while len(window) > 1 and window[1][0] <= state.stamp - self.gains.mismatch_time:
            window.popleft()
        then, start = window[0]
        elapsed = state.stamp - then
        if elapsed < self.gains.mismatch_time - 1e-9:
            self.mismatch = np.zeros(3)   # not a whole window yet
            return
        self.mismatch = (self._unexplained - start) / elapsed

    def _restart_mismatch(self, state: MeasuredState) -> None:
        """A new mismatch window from this state on (none until it is full)."""
        self.mismatch = np.zeros(3)
        self._unexplained = state.twist - self._commanded_dv
        self._velocity_window.clear()
        self._velocity_window.append((state.stamp, self._unexplained))

    def _team_brake(self, state: MeasuredState) -> bool:
        """Whether to brake with the team (docs/method.md, "Team brake"): the
        robots all command the same object acceleration, so the object departs
        from this robot's command only when another robot does not follow the
        law (stopped, its drives braking). Brake above mismatch_accel, until
        the *measured* object is at rest (rest_speed): every robot measures
        the same object, so the robots stop braking together, whichever of
        them started (each one's estimate, predicted from its own commands,
        differs exactly while they disagree). mismatch_accel 0 turns the team
        brake off."""
        g = self.gains
        if g.mismatch_accel <= 0.0:
            return False   # the team brake is off
        if not self.team_braking:
            self.team_braking = float(np.abs(self.mismatch).max()) > g.mismatch_accel
        elif float(np.abs(state.twist).max()) < g.rest_speed:
            self.team_braking = False
            # The stop that set it off is old news: a window from rest on.
            self._restart_mismatch(state)
            if self.controller is not None:
                self.controller.restart_cell()
        return self.team_braking

    def _predict(self, state: MeasuredState, age: float):
        """The state ``age`` s after its stamp, integrating this robot's own
        commanded accelerations over that time (each held until the next)."""
        pose, twist = state.pose.astype(float), state.twist.astype(float)
        z, dz = state.z.astype(float), state.dz.astype(float)
        end = state.stamp + age
        while len(self._issued) > 1 and self._issued[1].t <= state.stamp:
            self._issued.popleft()   # superseded before this state: never needed again
        if age <= 0.0 or not self._issued:
            return pose, twist, z, dz
        issued = list(self._issued)
        for i, cmd in enumerate(issued):
            t0 = max(cmd.t, state.stamp)
            t1 = min(issued[i + 1].t if i + 1 < len(issued) else end, end)
            h = t1 - t0
            if h <= 0.0:
                continue
            pose = pose + h * twist + 0.5 * h * h * cmd.a_obj
            twist = twist + h * cmd.a_obj
            z = z + h * dz + 0.5 * h * h * cmd.ddz
            dz = dz + h * cmd.ddz
        return pose, twist, z, dz

    def _brake(self, reason: Reason, detail: str, now: float | None = None) -> Command:
        """Drive the object and this robot's joints to rest, from the freshest
        valid state (docs/method.md, "Safe stop"); zero effort before any.
        ``now`` (s, when known): the brake's accelerations are remembered from
        then, for the prediction, as the law's are."""
        s = self._last_valid
        if s is None or self.controller is None:
            return Command(np.zeros(self.n_joints), reason, detail)
        effort, a_obj, ddz = self.controller.brake(s.pose, s.twist, s.z, s.dz)
        if now is not None:
            self._issued.append(_Issued(now, a_obj, ddz))
        return Command(effort, reason, detail)
