"""One robot's distributed controller (paper Section 4.2; docs/method.md).

Inputs, and nothing else: the plan, the object's measured state, this
robot's own state, the ready announcements, and this robot's own clock. No
robot reads another robot's state.

Per step:

1. the object's desired acceleration: the reference governor's force
   (Eq. 14) over M_L and the orientation PPC (Eq. 18) over I_L; every robot
   computes the same, from the same measurement;
2. this robot's joints' desired accelerations from the joint PPC (Eq. 36);
3. the exact decoupling (docs/method.md): the rigid grasp ties the end
   effector's acceleration to the object's (Eqs. 27-29), so the base's
   acceleration follows from J_R z̈ = ẍ_E - J̇_R ż with the joints' part
   prescribed; then τ = M z̈_des + C ż + G + J_Rᵀ τ_e with the equal wrench
   share τ_e (Eq. 21/30). With exact models the closed chain is consistent and
   every acceleration is achieved (the paper's Moore-Penrose projector is not
   dynamically decoupling, §6.5);
4. cell sequencing: announce "ready for cell i+1" once, when the object's
   position, orientation and this robot's joints are inside the transition's
   goal sets with margins and the energy margin of cell i+1 is positive
   (§6.4); switch to cell i+1 when every robot has announced it, ``ready_delay``
   after the last announcement.

Units: SI, world frame; efforts are N (base x, y), N m (base yaw, revolute
joints) or N (prismatic joints).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
import shapely
from shapely.geometry import LineString, Point, Polygon

from transport_common.dynamics import robot_dynamics
from transport_common.kinematics import rotation
from transport_common.parameters import node_defaults
from transport_common.plan import (
    TWO_PI,
    CellPlan,
    cell_overlap,
    largest_polygon,
    lift_angle,
    transition_points,
)
from transport_common.scenario import Scenario
from transport_robot.governor import GovernorGains, PositionLaw
from transport_robot.ppc import (
    Funnel,
    OutsideFunnel,
    cell_rate,
    funnel_coordinate,
    funnel_rate,
    goal_coordinate,
    lead_point,
    ppc_acceleration,
    stiffness_weight,
)
from transport_robot.wrench import share_of_wrench

S = np.array([[0.0, -1.0], [1.0, 0.0]])


_DEFAULTS = node_defaults('robot')   # every gain's one source: the node, closed loop, benchmarks
ROBOT_PARAMETERS = dict(_DEFAULTS)   # the robot node's parameter defaults, name -> value


@dataclass(frozen=True)
class ControlGains:
    """The robot node's control parameters (config/parameters.yaml, which
    gives each one's meaning, units and the paper's value; docs/method.md)."""

    governor: GovernorGains = GovernorGains(
        k_p=_DEFAULTS['governor_k_p'], xi=_DEFAULTS['governor_xi'], k_g=_DEFAULTS['governor_k_g'],
        max_speed=_DEFAULTS['governor_max_speed'],
        recovery_rate=_DEFAULTS['governor_recovery_rate'],
        recovery_delay=_DEFAULTS['governor_recovery_delay'],
        field_gain=_DEFAULTS['governor_field_gain'],
        margin_rate=_DEFAULTS['governor_margin_rate'],
        middle_cap=_DEFAULTS['governor_middle_cap'])
    lambda_theta: float = _DEFAULTS['lambda_theta']
    k_theta: tuple[float, float] = (_DEFAULTS['k1_theta'], _DEFAULTS['k2_theta'])
    lambda_q: float = _DEFAULTS['lambda_q']
    k_q: tuple[float, float] = (_DEFAULTS['k1_q'], _DEFAULTS['k2_q'])
    # A short move's funnel contracts faster, up to this nominal acceleration
    # (rad/s², m/s²; 0: λ as given) and this rate (1/s): docs/method.md, "Rate per cell".
    funnel_accel: float = _DEFAULTS['funnel_accel']
    max_funnel_rate: float = _DEFAULTS['max_funnel_rate']
    # Damping ratio of the funnels' linearised loops (docs/method.md, "Damping"):
    # K2 = k2 + 2 ζ a(x, t). The paper's constant K2 (ζ = 0) rings at every
    # transition and fails from 2 ms of delay; any positive K2 keeps Eq. 44.
    damping: float = _DEFAULTS['damping']
    # rad/s: the funnels' loops are kept under this natural frequency, a weight
    # on their stiffness fixed per cell (docs/method.md, "Bandwidth").
    ppc_bandwidth: float = _DEFAULTS['ppc_bandwidth']
    # The funnels' tracked reference starts at the state's rate, not at rest
    # (docs/method.md, "Smooth funnels"): no step of acceleration at a switch in motion.
    funnel_moving_start: bool = _DEFAULTS['funnel_moving_start']
    # Share of a ready interval's width by which the funnels lead the state past
    # its middle towards the next cell's goal (docs/method.md, "Funnels that lead").
    funnel_lead: float = _DEFAULTS['funnel_lead']
    brake_rate: float = _DEFAULTS['brake_rate']    # 1/s (docs/method.md, "Safe stop")
    filter_position_time: float = _DEFAULTS['filter_position_time']   # s (docs/method.md, "Noise")
    filter_velocity_time: float = _DEFAULTS['filter_velocity_time']   # s
    mismatch_accel: float = _DEFAULTS['mismatch_accel']   # m/s², rad/s² ("Team brake")
    mismatch_time: float = _DEFAULTS['mismatch_time']     # s
    ready_margin_p: float = _DEFAULTS['ready_margin_p']            # m
    ready_margin_theta: float = _DEFAULTS['ready_margin_theta']    # rad
    ready_margin_q: float = _DEFAULTS['ready_margin_q']            # rad or m
    ready_speed: float = _DEFAULTS['ready_speed']                  # m/s, rad/s
    ready_room: float = _DEFAULTS['ready_room']    # share ("Room to switch")
    ready_entry_accel: float = _DEFAULTS['ready_entry_accel']   # rad/s², m/s² ("Funnels that lead")
    rest_speed: float = _DEFAULTS['rest_speed']                    # m/s, rad/s
    final_theta_half_width: float = _DEFAULTS['final_theta_half_width']  # rad (§8.5)
    # s: an announcement stamped s takes effect at the first state at or after
    # s + ready_delay, on every robot alike (the announcer too). The robots thus
    # switch cells at the same state whenever the announcement reaches them within
    # this delay, which makes lock-step runs reproducible regardless of DDS timing.
    ready_delay: float = _DEFAULTS['ready_delay']

    @classmethod
    def from_parameters(cls, values: dict | None = None) -> 'ControlGains':
        """The gains from robot node parameter values (name -> value, as in
        config/parameters.yaml); missing ones take the schema's defaults."""
        p = {**_DEFAULTS, **(values or {})}
        return cls(governor=GovernorGains(k_p=p['governor_k_p'], xi=p['governor_xi'],
                                          k_g=p['governor_k_g'],
                                          max_speed=p['governor_max_speed'],
                                          recovery_rate=p['governor_recovery_rate'],
                                          recovery_delay=p['governor_recovery_delay'],
                                          field_gain=p['governor_field_gain'],
                                          margin_rate=p['governor_margin_rate'],
                                          middle_cap=p['governor_middle_cap']),
                   lambda_theta=p['lambda_theta'], k_theta=(p['k1_theta'], p['k2_theta']),
                   lambda_q=p['lambda_q'], k_q=(p['k1_q'], p['k2_q']), damping=p['damping'],
                   funnel_accel=p['funnel_accel'], max_funnel_rate=p['max_funnel_rate'],
                   ppc_bandwidth=p['ppc_bandwidth'],
                   funnel_moving_start=p['funnel_moving_start'],
                   funnel_lead=p['funnel_lead'], brake_rate=p['brake_rate'],
                   filter_position_time=p['filter_position_time'],
                   filter_velocity_time=p['filter_velocity_time'],
                   mismatch_accel=p['mismatch_accel'], mismatch_time=p['mismatch_time'],
                   ready_margin_p=p['ready_margin_p'],
                   ready_margin_theta=p['ready_margin_theta'],
                   ready_margin_q=p['ready_margin_q'], ready_speed=p['ready_speed'],
                   ready_room=p['ready_room'], ready_entry_accel=p['ready_entry_accel'],
                   rest_speed=p['rest_speed'],
                   final_theta_half_width=p['final_theta_half_width'],
                   ready_delay=p['ready_delay'])


@dataclass
class CellTask:
    """What the robots do in one cell: the position law towards the goal
    point, the orientation interval and goal, this robot's joint boxes."""

    index: int
    position: PositionLaw
    theta: tuple[float, float]
    theta_goal: tuple[float, float]
    joints: tuple[tuple[float, float], ...]
    joint_goals: tuple[tuple[float, float], ...]
    ready_region: Polygon | None      # goal set G_p eroded (None in the last cell)
    next_position: PositionLaw | None
    # Where the object has room in the next cell ("Room to switch"; None: anywhere).
    next_room: Polygon | None = None
    # Where the funnels lead the orientation (rad) and the joints (rad or m) in
    # their ready intervals ("Funnels that lead"; None: the goals' middles, the paper's).
    theta_end: float | None = None
    joint_ends: tuple[float, ...] | None = None

    def ends(self) -> list[float]:
        """The orientation's and the joints' funnel ends, in that order."""
        if self.theta_end is not None and self.joint_ends is not None:
            return [self.theta_end, *self.joint_ends]
        return [0.5 * (g[0] + g[1]) for g in (self.theta_goal, *self.joint_goals)]


def _overlap(a, b) -> tuple[float, float]:
    return max(a[0], b[0]), min(a[1], b[1])


def ready_interval(iv, m) -> tuple[float, float]:
    """The goal interval ``iv`` shrunk by the ready margin ``m`` on each side,
    but by at most a quarter of its width: a narrow overlap of two cells
    (a witness cell's junction can leave 20 mrad) keeps half its width to
    be ready in, where the full margin would leave a point no robot
    reaches (docs/method.md, "Ready margins")."""
    m = min(m, 0.25 * max(0.0, iv[1] - iv[0]))
    return iv[0] + m, max(iv[0] + m, iv[1] - m)


def final_theta_goal(goal: float, cell: tuple[float, float], half_width: float
                     ) -> tuple[float, float]:
    """The last cell's orientation goal interval: ``goal`` ± ``half_width``
    (rad), narrowed to stay symmetric inside the cell's interval, since the
    funnels converge to the middle of their goal interval: a witness cell
    that ends 28 mrad beyond the goal orientation would otherwise clip the
    interval on one side and hold the object 11 mrad off the goal, outside
    its tolerance. Where the cell leaves less than 1 mrad a side, the
    clipped interval (the goal is on the cell's edge)."""
    h = min(half_width, goal - cell[0], cell[1] - goal)
    if h >= 1e-3:
        return goal - h, goal + h
    return _overlap((goal - half_width, goal + half_width), cell)


def _roomy_part(region: Polygon, target: np.ndarray, gains: ControlGains) -> Polygon:
    """Where the object has room in the next cell (docs/method.md, "Room to
    switch"): ``region`` (the next cell's, world frame, m) eroded by
    ready_room times the clearance of ``target`` (the transition point) in
    it, that clearance counted up to the governor's free clearance. A robot
    announces only where the segment from the object to the target lies in
    it; it holds the target, so a robot that waits for it is still ready
    there."""
    clearance = min(region.boundary.distance(Point(*target)), gains.governor.free_clearance)
    return region.buffer(-gains.ready_room * clearance)


def entry_is_gentle(boxes, xs, rates, limit: float) -> bool:
    """Whether the next cell's funnels, started in motion at states ``xs``
    moving at ``rates`` in its ``boxes`` (the orientation's and the joints',
    rad or m), ask each for at most ``limit`` (rad/s², m/s²) of acceleration
    at once (docs/method.md, "Funnels that lead"): a state moving at ẋ a
    distance e inside its box starts its funnel coordinate at ż1 ≈ ẋ/e,
    which the reference keeps while e grows, about ẋ²/e of acceleration; so
    ẋ² <= limit · e, e the distance to the box's nearer edge. limit 0: any."""
    if limit <= 0.0:
        return True
    return all(dx * dx <= limit * max(min(x - box[0], box[1] - x), 0.0)
               for x, dx, box in zip(xs, rates, boxes))


def build_tasks(scenario: Scenario, plan: CellPlan, robot_id: int,
                gains: ControlGains) -> list[CellTask]:
    """Prepare every cell once (harmonic maps included), when the plan arrives."""
    regions = [largest_polygon(c.region) for c in plan.cells]
    tasks = []
    goal = np.array(scenario.goal_object[:2])
    positions: list[PositionLaw] = []
    points = transition_points(plan.cells, scenario.start_object, scenario.goal_object)
    for i, cell in enumerate(plan.cells):
        last = i == len(plan.cells) - 1
        target = goal if last else np.array(points[i])
        # Where the object enters the cell: the previous transition point, or the start.
        entry = positions[-1].target if positions else np.array(scenario.start_object[:2])
        positions.append(PositionLaw(regions[i], target, gains.governor, entry=entry))
    for i, cell in enumerate(plan.cells):
        last = i == len(plan.cells) - 1
        own = plan.cells[i].joints[robot_id]
        next_room = None
        if last:
            tg = lift_angle(scenario.goal_object[2], cell.theta)
            theta_goal = final_theta_goal(tg, cell.theta, gains.final_theta_half_width)
            joint_goals = own
            ready_region = None
        else:
            nxt = plan.cells[i + 1]
            shift = TWO_PI * round((sum(cell.theta) - sum(nxt.theta)) / (2 * TWO_PI))
            theta_goal = _overlap(cell.theta, (nxt.theta[0] + shift, nxt.theta[1] + shift))
            joint_goals = tuple(_overlap(a, b) for a, b in zip(own, nxt.joints[robot_id]))
            # The goal set eroded by the margin, but never past its goal point: in a
            # narrow overlap the erosion must not swallow the point the governor seeks.
            overlap = cell_overlap(cell, nxt)
            clearance = overlap.exterior.distance(Point(*positions[i].target))
            clearance = min([clearance] + [h.distance(Point(*positions[i].target))
                                           for h in overlap.interiors])
            ready_region = overlap.buffer(-min(gains.ready_margin_p, 0.5 * clearance))
            shapely.prepare(ready_region)
            if gains.ready_room > 0.0:
                next_room = _roomy_part(regions[i + 1], positions[i].target, gains)
                shapely.prepare(next_room)
        tasks.append(CellTask(i, positions[i], cell.theta, theta_goal, own, joint_goals,
                              ready_region, None if last else positions[i + 1], next_room))
    return _led_on(tasks, gains)


def _led_on(tasks: list[CellTask], gains: ControlGains) -> list[CellTask]:
    """Each cell's funnel ends led from its goal intervals' middles towards
    the next cell's, within the ready intervals (``ppc.lead_point``;
    docs/method.md, "Funnels that lead"); the last cell's stay at the goal's
    middle. The next cell's goal orientation is taken within a turn of this
    one's, as its interval is."""
    lead = gains.funnel_lead
    if lead <= 0.0:
        return tasks
    led = []
    for task, nxt in zip(tasks, tasks[1:] + [None]):
        if nxt is None:
            led.append(task)
            continue
        middle = 0.5 * (nxt.theta_goal[0] + nxt.theta_goal[1])
        toward = lift_angle(middle, task.theta_goal)
        theta_end = lead_point(ready_interval(task.theta_goal, gains.ready_margin_theta),
                               toward, lead)
        joint_ends = tuple(lead_point(ready_interval(goal, gains.ready_margin_q),
                                      0.5 * (ng[0] + ng[1]), lead)
                           for goal, ng in zip(task.joint_goals, nxt.joint_goals))
        led.append(dataclasses.replace(task, theta_end=theta_end, joint_ends=joint_ends))
    return led


@dataclass
class ControlOutput:
    """One step's result: the effort (base x, y, yaw, then the arm joints),
    the cell index to announce ready for (or None), the cell executed, and
    the accelerations the effort commands: the object's (ẍ, ÿ, θ̈; world
    frame) and this robot's joints' z̈ (what a delay predictor integrates)."""

    effort: np.ndarray
    announce: int | None
    cell: int
    object_accel: np.ndarray
    joint_accel: np.ndarray


@dataclass
class RobotController:
    """The controller of robot ``robot_id`` for one plan."""

    scenario: Scenario
    plan: CellPlan
    robot_id: int
    gains: ControlGains = field(default_factory=ControlGains)

    def __post_init__(self):
        self.robot = self.scenario.robots[self.robot_id]
        self.dyn = robot_dynamics(self.robot)
        self.tasks = build_tasks(self.scenario, self.plan, self.robot_id, self.gains)
        self.n_robots = self.scenario.n_robots
        self.cell = 0
        self.ready_from: dict[int, tuple[int, float]] = {}   # robot -> (cell, stamp s)
        self.announced: set[int] = set()
        self.p_gov: np.ndarray | None = None
        self.t_switch: float | None = None
        self.t_last: float | None = None
        self.stamp_last: float | None = None
        self.cell_began: float | None = None   # stamp (shared time base) the cell began at
        self.theta_prev: float | None = None
        self.grasp = np.array(self.robot.grasp[:2])
        self.restart_pending = False

    def restart_cell(self) -> None:
        """Begin the current cell afresh at the next step, from the state then
        (p_G <- p_L, funnel time 0, as at a cell's start): after a team brake
        (docs/method.md, "Team brake") the robots, all seeing the object come to
        rest, start again together and gently instead of from where the
        governor and the funnels had run on."""
        self.restart_pending = True

    @property
    def started(self) -> bool:
        """Whether the first step (which decides the starting cell) was taken."""
        return self.p_gov is not None

    # ------------------------------------------------------------ sequencing

    def receive_ready(self, robot_id: int, cell_index: int, stamp: float) -> bool:
        """An announcement "robot_id is ready for cell_index", made at time
        ``stamp`` (s, the shared time base of ``step``). Idempotent: only the
        highest cell per robot counts, at its earliest stamp (the first
        announcement for a cell, as the metrics count it: a copy stamped
        later, forged or replayed, cannot hold the switch back).
        Returns False when it arrived after it should have taken effect (so
        this robot switches later than the others would have)."""
        cell, first = self.ready_from.get(robot_id, (-1, math.inf))
        if cell_index > cell or (cell_index == cell and stamp < first):
            self.ready_from[robot_id] = (cell_index, stamp)
        return self.stamp_last is None or stamp + self.gains.ready_delay >= self.stamp_last - 1e-9

    def _all_ready_for(self, index: int, now: float) -> bool:
        for k in range(self.n_robots):
            cell, stamp = self.ready_from.get(k, (-1, 0.0))
            if cell < index or (cell == index and now < stamp + self.gains.ready_delay - 1e-9):
                return False
        return True

    def _start_cell(self, index: int, t: float, p_obj: np.ndarray) -> None:
        # Common initialisation policy (docs/method.md): p_G <- p_L, funnel time 0.
        self.cell = index
        self.p_gov = p_obj.copy()
        self.tasks[index].position.start_from(p_obj)   # the route round the holes from here
        self.t_switch = t
        self.restart_pending = False
        self.stalled_for = 0.0   # s that ΔE has been < 0 (Governor recovery)
        # The cell's funnels, and where (z1, ż1) and with which weight each starts: 1st step.
        self.cell_funnels: tuple[list[Funnel], list[float], list[float], list[float]] | None = None

    # ------------------------------------------------------------ the law

    def _inside_own(self, index: int, pose, q) -> bool:
        """Whether the object's pose and this robot's joints lie in cell ``index``
        (the part of the cell this robot can check alone)."""
        return bool(self.plan.cells[index].contains_states(pose, {self.robot_id: [q]})[0])

    def resume_cell(self, pose, q) -> tuple[int, bool]:
        """The cell to start executing in, and whether to announce it.

        A fresh start is cell 0. A robot (re)started while the others execute
        works it out from their latest announcements (kept for late joiners):
        with c the highest cell another robot is ready for, the others execute
        c - 1 (waiting for this robot's announcement) or c (everybody had
        announced it). If the state lies in cell c, starting in c and
        announcing it is right in both cases; otherwise they wait in c - 1,
        where this robot joins them and announces c once its own goal set is
        reached."""
        others = [cell for k, (cell, _) in self.ready_from.items() if k != self.robot_id]
        c = min(max(others, default=0), len(self.tasks) - 1)
        if c == 0:
            return 0, False
        if self._inside_own(c, pose, q):
            return c, True
        return c - 1, False

    def can_start(self, pose, q) -> bool:
        """Whether the state lies in the cell ``resume_cell`` picks: if not, the
        others' announcements that would explain it have not arrived yet."""
        return self._inside_own(self.resume_cell(pose, q)[0], pose, q)

    def _lift(self, theta: float) -> float:
        if self.theta_prev is None:
            lifted = lift_angle(theta, self.tasks[self.cell].theta)
        else:
            lifted = self.theta_prev + math.remainder(theta - self.theta_prev, TWO_PI)
        self.theta_prev = lifted
        return lifted

    def step(self, t: float, obj_pose, obj_twist, z, dz, stamp: float | None = None
             ) -> ControlOutput:
        """One control step at this robot's clock time t (s). ``stamp`` (s) is
        the measurement's time in the time base all robots share (the state's
        header stamp; default t): announcements are stamped with it and take
        effect ``ready_delay`` after it, so the robots' own clocks need not agree."""
        stamp = t if stamp is None else stamp
        obj_pose = np.asarray(obj_pose, float)
        obj_twist = np.asarray(obj_twist, float)
        z, dz = np.asarray(z, float), np.asarray(dz, float)
        p, v = obj_pose[:2], obj_twist[:2]
        resumed = None
        before = self.cell if self.p_gov is not None else None
        if self.p_gov is None:
            start, announce_start = self.resume_cell(obj_pose, z[3:])
            self._start_cell(start, t, p)
            if announce_start:
                resumed = start
                self.announced.add(start)
                self.receive_ready(self.robot_id, start, stamp)
        theta, omega = self._lift(float(obj_pose[2])), float(obj_twist[2])
        if self.cell + 1 < len(self.tasks) and self._all_ready_for(self.cell + 1, stamp):
            self._start_cell(self.cell + 1, t, p)
        elif self.restart_pending:
            self._start_cell(self.cell, t, p)
            self.t_last = None   # the governor starts from the object, not from the pause
        if self.cell != before:
            self.cell_began = stamp
        task = self.tasks[self.cell]
        assert self.t_switch is not None   # set with p_gov, by _start_cell
        tau = t - self.t_switch
        dt = 0.0 if self.t_last is None else max(0.0, t - self.t_last)
        self.t_last, self.stamp_last = t, stamp

        q, dq = z[3:], dz[3:]
        try:
            alpha, ddq = self._funnel_laws(task, theta, omega, q, dq, tau)
        except OutsideFunnel:
            # A pause (a brake, a stopped process) let the funnels contract past a
            # state still inside the cell: begin the cell afresh from here, as at
            # its start (docs/method.md, "Team brake"), instead of braking for ever.
            if not self._inside_own(self.cell, obj_pose, q):
                raise
            self._start_cell(self.cell, t, p)
            dt = 0.0
            alpha, ddq = self._funnel_laws(task, theta, omega, q, dq, 0.0)
        # Governor (Eq. 14b, and its recovery), integrated with this robot's control step.
        self.p_gov, self.stalled_for = task.position.governor_step(self.p_gov, p, v, dt,
                                                                  self.stalled_for)
        obj = self.scenario.object
        force = task.position.force(obj.mass, self.p_gov, p, v)            # Eq. 14a
        a_obj = np.array([force[0] / obj.mass, force[1] / obj.mass, alpha])
        effort, ddz = self._torque(z, dz, obj_pose, obj_twist, a_obj, ddq)
        announce = self._ready_check(task, stamp, p, v, theta, omega, q, dq)
        if resumed is not None:
            announce = resumed
        return ControlOutput(effort, announce, self.cell, a_obj, ddz)

    def _funnel_laws(self, task: CellTask, theta, omega, q, dq, tau: float
                     ) -> tuple[float, np.ndarray]:
        """The orientation's (Eq. 18) and this robot's joints' (Eq. 36) desired
        accelerations, each in its funnel from the cell's box to the goal box,
        at funnel time tau (s). OutsideFunnel where a state is not inside."""
        g = self.gains
        if self.cell_funnels is None:
            # Each funnel's rate, where each funnel coordinate starts and how
            # fast it moves then ("Smooth funnels"), and each loop's stiffness
            # weight ("Bandwidth"), all from the cell's first state, the same on
            # every robot.
            xs, dxs = [theta, *q], [omega, *dq]
            boxes, goals = [task.theta, *task.joints], [task.theta_goal, *task.joint_goals]
            lambdas = [g.lambda_theta] + [g.lambda_q] * len(task.joints)
            ends = task.ends()
            funnels = [Funnel.between(box, goal, cell_rate(x, box, goal, lam, g.funnel_accel,
                                                           g.max_funnel_rate, end),
                                      goal_coordinate(goal, end))
                       for x, box, goal, lam, end in zip(xs, boxes, goals, lambdas, ends)]
            starts = [funnel_coordinate(x, f, tau) for x, f in zip(xs, funnels)]
            start_rates = [funnel_rate(x, dx, f, tau, z) if g.funnel_moving_start else 0.0
                           for x, dx, f, z in zip(xs, dxs, funnels, starts)]
            weights = [stiffness_weight(f, z, g.ppc_bandwidth, dz)
                       for f, z, dz in zip(funnels, starts, start_rates)]
            self.cell_funnels = (funnels, starts, start_rates, weights)
        funnels, starts, start_rates, weights = self.cell_funnels
        theta_funnel, joint_funnels = funnels[0], funnels[1:]
        alpha = ppc_acceleration(theta, omega, theta_funnel, tau, *g.k_theta, g.damping,
                                 starts[0], weights[0], start_rates[0])     # Eq. 18
        ddq = np.array([ppc_acceleration(q[j], dq[j], f, tau, *g.k_q, g.damping,
                                         starts[j + 1], weights[j + 1], start_rates[j + 1])
                        for j, f in enumerate(joint_funnels)])            # Eq. 36
        return alpha, ddq

    def brake(self, obj_pose, obj_twist, z, dz) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The effort that brings the object and this robot's joints to rest
        at the rate ``gains.brake_rate`` (docs/method.md, "Safe stop"): the same
        exact decoupling as the law, with ẍ_L = -k ẋ_L and q̈ = -k q̇, so that
        robots braking on the same state push consistently. Returns the effort,
        the object's acceleration it commands and this robot's z̈ (what the
        delay prediction integrates)."""
        obj_twist, dz = np.asarray(obj_twist, float), np.asarray(dz, float)
        k = self.gains.brake_rate
        a_obj = -k * obj_twist
        effort, ddz = self._torque(np.asarray(z, float), dz, np.asarray(obj_pose, float),
                                   obj_twist, a_obj, -k * dz[3:])
        return effort, a_obj, ddz

    def _torque(self, z, dz, obj_pose, obj_twist, a_obj, ddq) -> tuple[np.ndarray, np.ndarray]:
        """τ = M z̈_des + C ż + G + J_Rᵀ τ_e (docs/method.md), and z̈_des."""
        theta, omega = obj_pose[2], obj_twist[2]
        R = rotation(theta)
        d = R @ self.grasp                                   # grasp point from the com, world
        # End-effector acceleration required by the rigid grasp (Eqs. 27-29).
        acc_ee = np.array([*(a_obj[:2] + a_obj[2] * (S @ d) - omega ** 2 * d), a_obj[2]])
        model, data = self.dyn.model, self.dyn.data
        pin.forwardKinematics(model, data, z, dz, np.zeros_like(z))
        pin.updateFramePlacements(model, data)
        drift = pin.getFrameClassicalAcceleration(model, data, self.dyn.ee_frame,
                                                  pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        drift = np.array([drift.linear[0], drift.linear[1], drift.angular[2]])
        J = self.dyn.ee_jacobian(z)
        ddz = np.zeros_like(z)
        ddz[3:] = ddq
        ddz[:3] = np.linalg.solve(J[:, :3], acc_ee - drift - J[:, 3:] @ ddq)
        p_com = obj_pose[:2]
        tau_e = share_of_wrench(self.scenario.object, a_obj, p_com, p_com + d, self.n_robots)
        return self.dyn.mass_matrix(z) @ ddz + self.dyn.bias(z, dz) + J.T @ tau_e, ddz

    def _ready_check(self, task: CellTask, stamp, p, v, theta, omega, q, dq) -> int | None:
        nxt = task.index + 1
        if task.ready_region is None or nxt in self.announced:
            return None
        g = self.gains
        lo, hi = ready_interval(task.theta_goal, g.ready_margin_theta)
        ok = task.ready_region.contains(Point(p[0], p[1])) and lo <= theta <= hi
        for j, goal in enumerate(task.joint_goals):
            jlo, jhi = ready_interval(goal, g.ready_margin_q)
            ok = ok and jlo <= q[j] <= jhi
        ok = ok and float(np.linalg.norm(v)) < g.ready_speed and abs(omega) < g.ready_speed
        after = self.tasks[nxt]
        ok = ok and entry_is_gentle([after.theta, *after.joints],
                                    [lift_angle(theta, after.theta), *q], [omega, *dq],
                                    g.ready_entry_accel)
        # Room in the next cell on the way to the transition point, not only here.
        ok = ok and (task.next_room is None or task.next_room.covers(
            LineString([(p[0], p[1]), tuple(task.position.target)])))
        # The next cell's energy margin at p_G = p_L must be positive (docs/method.md).
        ok = ok and task.next_position is not None and \
            task.next_position.energy_margin(p, p, v) > 0.0
        if not ok:
            return None
        self.announced.add(nxt)
        self.receive_ready(self.robot_id, nxt, stamp)
        return nxt
