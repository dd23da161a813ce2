"""A run's metrics (``metrics.json``), from its recording and its plan.

Pure functions of the recorded states, so a lock-step run and its repetition
give equal metrics (except ``wall_time`` and ``planner_seconds``, which time
the machine). The run is measured up to the first state at the goal, or to
its end when it never got there.

Which cell the robots were executing at a state follows the controller's
rule (transport_robot.controller, ``ready_delay``): cell c starts at the
first state at or after the last robot's announcement for c plus the delay.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

import numpy as np

from transport_common.announcements import cell_starts, counted, executing_cell
from transport_common.goal import (  # noqa: F401 (goal_errors: part of this API)
    GOAL_ORIENTATION_TOLERANCE,
    GOAL_POSITION_TOLERANCE,
    GOAL_SPEED_TOLERANCE,
    at_goal,
    goal_errors,
)
from transport_common.plan import CellPlan, write_atomic
from transport_common.scenario import Scenario
from transport_common.way_room import is_thin, way_rooms
from transport_system.recording import RunRecording

_EPS = 1e-9


@dataclass
class Metrics:
    """The fields of ``metrics.json`` (docs/usage.md, "metrics.json"). SI units."""

    reached_goal: bool
    position_error: float          # m, at the end of the measured run
    orientation_error: float       # rad, wrapped to [0, pi]
    collisions: int                # the simulator's safety monitor (contact onsets)
    invariance_violations: int     # states outside the executing cell
    ready_messages: int            # /ready messages counted on the wire
    robots: int
    cells: int
    sim_time: float                # s, simulated, to the goal (or the end)
    wall_time: float               # s, of the whole run
    planner_seconds: float         # s, the planner's search
    max_grasp_violation: float     # m, largest weld violation
    max_internal_force: float      # N, largest |f_k - F/N| over robots and time
    scenario: str = ''
    plan_status: str = ''
    mode: str = ''
    goal_tolerance: dict = field(default_factory=lambda: {
        'position': GOAL_POSITION_TOLERANCE, 'orientation': GOAL_ORIENTATION_TOLERANCE,
        'speed': GOAL_SPEED_TOLERANCE})
    first_violations: list = field(default_factory=list)
    outcome: str = ''              # how the run ended (goal, stalled, time_limit, ...)
    outcome_detail: str = ''       # in words: for stalled, the cell, position and target
    control_rate: float = 0.0      # Hz: states answered per robot per simulated second (mean)
    state_age: dict = field(default_factory=dict)   # s: median, p99, max (see command_timing)
    # the least room along the object's way through the cells (way_room.py):
    # {cell (0-based), room (m), at [x, y] (m, world frame; null where the
    # leg is not straight in its region and the room is that of the way
    # round it), way (m, the leg's straight length), straight (bool)}
    narrowest_way: dict = field(default_factory=dict)
    # the cells whose way is thin (way_room.is_thin: the governor held below
    # half its speed cap), as narrowest_way's entries, along the way
    thin_ways: list = field(default_factory=list)
    # /plan and /ready messages the run's observer dropped as not authentic
    # (no, a wrong or a replayed authenticator: transport_common/authentication.py)
    dropped_messages: int = 0

    def deterministic(self) -> dict:
        """The fields a reproduced lock-step run must repeat exactly."""
        out = asdict(self)
        out.pop('wall_time')
        out.pop('planner_seconds')
        return out

    def write(self, path) -> None:
        write_atomic(path, json.dumps(asdict(self), indent=1) + '\n')


# --------------------------------------------------------------------- timing

def command_timing(rec: RunRecording, until: float) -> tuple[float, dict]:
    """The achieved control rate (Hz: distinct states answered per robot per
    simulated second between its first and last answer, mean over robots)
    and the age of the states the robots acted on: for each state's first
    answer, the simulator's time when it arrived minus the state's stamp (s;
    0 in lock-step, where the world waits; in real time a multiple of the
    control period), as median, p99 and max; over the states stamped before
    ``until`` (s), every one of which a lock-step run has answered, so the
    figures repeat exactly."""
    rates, per_robot = [], []
    for c in rec.commands:
        c = c[c[:, 1] < until - _EPS]
        # The first answer to each stamp: a later one (a stop command) changed nothing.
        stamps, first = np.unique(c[:, 1], return_index=True)
        if len(stamps) > 1:   # answers per second between the first and the last answered
            rates.append((len(stamps) - 1) / (stamps[-1] - stamps[0]))
        per_robot.append(c[first, 0] - stamps)
    rate = float(np.mean(rates)) if rates else 0.0
    ages = np.concatenate(per_robot) if per_robot else np.zeros(0)
    if not ages.size:
        return rate, {}
    return rate, {'median': float(np.median(ages)), 'p99': float(np.percentile(ages, 99)),
                  'max': float(ages.max())}


# --------------------------------------------------------------------- cells


def outside_cell(plan: CellPlan, rec: RunRecording, cell: np.ndarray) -> np.ndarray:
    """(n,) boolean: the state left its executing cell (PlanCell.contains_states)."""
    bad = np.zeros(len(rec.t), bool)
    for c, pc in enumerate(plan.cells):
        idx = np.flatnonzero(cell == c)
        if idx.size:
            joints = {k: rec.joints[k][idx, 3:] for k in range(rec.n_robots)}
            bad[idx] = ~pc.contains_states(rec.pose[idx], joints)
    return bad


# --------------------------------------------------------------------- goal


def goal_index(rec: RunRecording, scenario: Scenario, cell: np.ndarray,
               n_cells: int) -> int | None:
    """The first state at the goal while executing the last cell, or None."""
    if not n_cells:
        return None
    hits = np.flatnonzero(at_goal(rec.pose, rec.twist, scenario.goal_object)
                          & (cell == n_cells - 1))
    return int(hits[0]) if len(hits) else None


# --------------------------------------------------------------------- forces


def object_wrench(rec: RunRecording) -> np.ndarray:
    """(n, 3) total force (N, world) and torque about the centre of mass (N m)
    the robots apply to the object."""
    return np.sum(rec.wrench, axis=0)


def internal_force(forces: np.ndarray) -> np.ndarray:
    """|f_k - F/N| for grasp forces ``forces`` (N robots, ..., 2), N: the part
    of each robot's force beyond an equal share of the total, which squeezes
    or stretches the object. Shape (N, ...)."""
    forces = np.asarray(forces, float)
    return np.linalg.norm(forces - forces.mean(axis=0, keepdims=True), axis=-1)


def internal_forces(rec: RunRecording) -> np.ndarray:
    """(n, N) the internal force of each robot at every recorded state, N."""
    return internal_force(np.array([w[:, :2] for w in rec.wrench])).T


# --------------------------------------------------------------------- all


@dataclass(frozen=True)
class Span:
    """The measured part of a run: the executing cell of every recorded state,
    and ``stop``, the number of states measured (to the first at the goal)."""

    cell: np.ndarray
    stop: int
    reached_goal: bool


def measured_span(rec: RunRecording, plan: CellPlan, scenario: Scenario,
                  ready_delay: float) -> Span:
    n_cells = len(plan.cells)
    # Only the announcements a robot could have made start cells (a forged
    # flood on /ready must not move the measured cells: announcements.py).
    ready = counted([r for r in rec.ready if r.plan_id == plan.plan_id], rec.n_robots, n_cells,
                    ready_delay).accepted
    cell = executing_cell(rec.t, cell_starts(ready, rec.n_robots, n_cells, ready_delay))
    end = goal_index(rec, scenario, cell, n_cells)
    return Span(cell, len(rec.t) if end is None else end + 1, end is not None)


def way_entries(plan: CellPlan, scenario: Scenario) -> list[dict]:
    """Every cell's room along the object's way (way_room.py) as metrics entries."""
    rooms = way_rooms(plan.cells, scenario.start_object, scenario.goal_object)
    return [{'cell': k, 'room': round(r.least, 4),
             'at': [round(r.at[0], 3), round(r.at[1], 3)] if r.at is not None else None,
             'way': round(r.length, 3), 'straight': r.straight} for k, r in enumerate(rooms)]


def compute_metrics(rec: RunRecording, plan: CellPlan, scenario: Scenario, span: Span, *,
                    ready_messages: int, wall_time: float, mode: str = '',
                    free_room: float = 0.0, dropped_messages: int = 0) -> Metrics:
    """The metrics of a recorded run over its measured span; ``free_room``
    (m): the governor's free clearance, below which a way is thin;
    ``dropped_messages``: what the run's observer dropped as not authentic."""
    stop = span.stop
    pos, ori = goal_errors(rec.pose[stop - 1], scenario.goal_object)
    bad = outside_cell(plan, rec, span.cell)[:stop] if plan.cells else np.zeros(stop, bool)
    first = [{'t': round(float(rec.t[i]), 6), 'cell': int(span.cell[i])}
             for i in np.flatnonzero(bad)[:5]]
    internal = internal_forces(rec)[:stop]
    rate, ages = command_timing(rec, float(rec.t[stop - 1]))
    ways = way_entries(plan, scenario)
    return Metrics(
        reached_goal=span.reached_goal,
        position_error=float(pos[0]), orientation_error=float(ori[0]),
        collisions=int(rec.collisions[stop - 1]),
        invariance_violations=int(bad.sum()),
        ready_messages=int(ready_messages),
        robots=rec.n_robots, cells=len(plan.cells),
        sim_time=float(rec.t[stop - 1]), wall_time=round(float(wall_time), 3),
        planner_seconds=float(plan.stats.seconds),
        max_grasp_violation=float(rec.grasp_violation[:stop].max()),
        max_internal_force=float(internal.max()) if internal.size else 0.0,
        scenario=scenario.name, plan_status=plan.status, mode=mode,
        first_violations=first, control_rate=round(rate, 3),
        state_age={k: round(v, 6) for k, v in ages.items()},
        narrowest_way=min(ways, key=lambda e: e['room'], default={}),
        thin_ways=[e for e in ways if is_thin(e['room'], free_room)],
        dropped_messages=int(dropped_messages))
