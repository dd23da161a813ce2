"""The complete planner: adaptive cell decomposition of the configuration space
(paper Section 4.1, Algorithm 1 CONNECTCONFIGS and Algorithm 2 REFINE).

The planner is made of:

* cover.py, the cover: a kd-tree of compound slices (boxes of theta and
  joint intervals), each leaf classified when it is made;
* cell_geometry.py, the geometry of any box: its under region W ⊖ N̄(S)
  (safe for every configuration of S), its over region W ⊖ N̲(S) (every free
  configuration of S lies in it) and its self-collision status;
* cell_graph.py, the graph of the leaves' cells and the A* search over it;
* witness.py and witness_cells.py, the witness: a path sampled by OMPL and
  the cells grown round it;
* this module: Algorithms 1 and 2 over the cover, interleaved with the
  witness by work, and the plan made of the cells found.

Statements (paper Section 4.1): a chain of adjacent under cells from start to
goal is a solution; none of over cells proves infeasibility (the over cells
cover the free configuration space and a free path crossing between leaves
does so in both closed boxes, whose over regions then intersect); otherwise
refine along the chain of over cells (Algorithm 2) and repeat. A certified
witness is a solution too (its cells are under cells of their own boxes).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Point

from transport_common.plan import TWO_PI, CellPlan, PlanCell, PlanStats, PlanStatus
from transport_common.scenario import Configuration, Scenario
from transport_planner.cell_geometry import EXCLUDED, plan_region, region_width
from transport_planner.cell_graph import OVER, UNDER, CellGraph, CellId, CellKind
from transport_planner.config import PlannerConfig
from transport_planner.cover import Leaf, LimitReached, MinimumSlice
from transport_planner.orientation_split import SplitConfig, split_orientations
from transport_planner.start_margin import WayOut, way_in, way_out
from transport_planner.witness_cells import WitnessSchedule, WitnessSearch

__all__ = ['CellId', 'CellKind', 'Decomposition', 'LimitReached', 'MinimumSlice',
           'PlannerConfig', 'PlanningResult', 'SearchResult', 'plan_scenario']


@dataclass(frozen=True)
class SearchResult:
    """What CONNECTCONFIGS ended with. ``reachable``: the cells reachable from
    the start (over cells for infeasible, under cells for limit)."""

    status: PlanStatus
    reason: str
    reachable: list
    iterations: int
    seconds: float
    cells: tuple | None = None   # the plan's cells when found
    witness_attempts: int = 0    # witness searches made (witness_cells.py)


class Decomposition(CellGraph):
    """The cover, its cells and their graph for one scenario, as
    CONNECTCONFIGS uses them (cover.py, cell_graph.py)."""

    def __init__(self, scenario: Scenario, config: PlannerConfig, build: bool = True):
        self.witness_attempts = 0         # witness searches begun (connect_configs)
        super().__init__(scenario, config, build)


# ---------------------------------------------------------------------------
# Algorithms 1 and 2


def find_start_cell(dec: Decomposition) -> CellId | None:
    """One step of FINDENCLOSINGCELLS for the start: the under cell holding
    the start configuration, or None after subdividing the leaf that holds
    it once (so that a start close to an obstacle, which takes many
    subdivisions, leaves the witness its turns in between). Raises
    ValueError when the start is not free with the safety margin,
    MinimumSlice at the minimum slice size."""
    s = dec.scenario
    q = np.array([v for qk in s.start_joints for v in qk])
    p = Point(s.start_object[0], s.start_object[1])
    leaf = dec.leaf_containing(s.start_object[2], q)
    if leaf is None:   # the start's orientation or joints outside their domain
        raise ValueError('the start configuration lies outside the joint limits')
    for c in dec.cells_of(leaf, UNDER):
        if dec.region(c).covers(p):
            return c
    if leaf.status == EXCLUDED or not any(o.covers(p) for o in leaf.over):
        raise ValueError('the start configuration does not keep the safety margin '
                         f'{dec.config.safety_margin} m (or collides)')
    if not dec.split(leaf):
        raise MinimumSlice('the start is too close to collision: the minimum slice size '
                           'was reached before an under cell enclosed it')
    return None


def refine(dec: Decomposition, over_path: list[CellId], src: list[CellId],
           dst: list[CellId]) -> bool:
    """Algorithm 2 (REFINE): follow the chain of over cells with the under cells
    reachable so far, and subdivide where the under cells lose the connection.

    The paper stops at the first break; here the walk carries on past it as if
    it were repaired (from every under cell of the next over cell) and
    subdivides at every break of the chain in one iteration, each leaf once.
    The first break is the paper's, so this refines at least what Algorithm 2
    does; subdividing more never makes an answer wrong (under cells stay safe,
    over cells keep covering), it only saves the two searches per break.
    Returns False when nothing can be subdivided any more."""
    if len(over_path) == 1:
        return dec.split(dec.leaves[over_path[0][0]])
    targets = set(dst)
    chosen: dict[int, int] = {}   # leaf id -> dimension to bisect
    for k in range(len(over_path) - 1):
        o0, o1 = over_path[k], over_path[k + 1]
        leaf1 = dec.leaves[o1[0]]
        if k == len(over_path) - 2:
            candidates = [u for u in sorted(targets)
                          if u[0] == leaf1.id and leaf1.under_over[u[2]] == o1[2]]
        else:
            candidates = [c for c in dec.cells_of(leaf1, UNDER)
                          if leaf1.under_over[c[2]] == o1[2]]
        reached = [u for u in candidates if any(dec.adjacent(v, u) for v in src)]
        if not reached:
            pick = dec.longest_slice(dec.leaves[o0[0]], leaf1)
            if pick is not None:
                chosen.setdefault(pick[0].id, pick[1])
        src = reached or candidates
    for leaf_id, dim in chosen.items():
        dec.split(dec.leaves[leaf_id], dim)
    return bool(chosen)


def connect_configs(dec: Decomposition,
                    progress: Callable[[int, 'Decomposition', float], None] | None = None,
                    schedule: WitnessSchedule = WitnessSchedule()) -> SearchResult:
    """Algorithm 1 (CONNECTCONFIGS) with the time and iteration limits,
    interleaved with witness attempts (witness_cells.py) by work
    (WitnessSchedule: RRT-Connect iterations against slices made). A certified witness is
    a solution (its cells are under cells as the decomposition's are); only
    the decomposition proves infeasibility. When the decomposition cannot
    go on (the minimum slice size), the remaining attempts are still made
    before the answer is ``limit``."""
    cfg = dec.config
    t0 = time.monotonic()
    dec.deadline = t0 + cfg.time_limit if cfg.time_limit > 0 else math.inf
    iteration = 0
    witness = WitnessSearch(dec.geometry, schedule, cfg.witness_room)
    attempts = min(schedule.max_attempts, cfg.witness_attempts)
    stuck = ''   # why the decomposition cannot refine further, once it cannot

    best = None  # the cells of the last solution found, before widening them

    def result(status, reason, reachable=(), cells=None):
        return SearchResult(status, reason, list(reachable), iteration,
                            time.monotonic() - t0, cells, witness.attempts)

    try:
        while True:
            if best is None and (stuck or witness.due(dec.next_leaf_id)):
                if witness.attempts < attempts:
                    dec.witness_attempts = witness.attempts + 1
                    if progress is not None:   # say so: an attempt may take a while
                        progress(iteration, dec, time.monotonic() - t0)

                    def poll(it=iteration) -> bool:
                        # Polled at every RRT-Connect iteration and certified cell:
                        # progress goes on during a long attempt (the callback
                        # rate-limits itself); only the wall-clock limit stops it.
                        now = time.monotonic()
                        if progress is not None:
                            progress(it, dec, now - t0)
                        return now > dec.deadline
                    cells = witness.attempt(poll)
                    if cells is not None:
                        return result(PlanStatus.FOUND, '', cells=cells)
                    dec.check_limits()
                    if stuck:
                        continue
                elif stuck:
                    raise LimitReached(stuck)
            elapsed = time.monotonic() - t0
            dec.check_limits()
            dec.build()   # the decomposition's first turn makes the initial slices
            if iteration >= cfg.max_iterations:
                raise LimitReached(f'iteration limit of {cfg.max_iterations} reached')
            if progress is not None:
                progress(iteration, dec, elapsed)
            try:
                u_init = find_start_cell(dec)
            except ValueError as exc:
                return result(PlanStatus.INFEASIBLE, str(exc))
            except MinimumSlice as exc:
                stuck = str(exc)
                continue
            if u_init is None:   # one subdivision towards it; the witness may be due
                continue
            dec.start_cell = u_init
            leaf = dec.leaves[u_init[0]]
            o_init = CellId(leaf.id, OVER, leaf.under_over[u_init.number])
            o_goal = dec.goal_cells(OVER)
            if not o_goal:
                gx, gy, gt = dec.scenario.goal_object
                return result(PlanStatus.INFEASIBLE,
                              f'no over-approximation cell holds the goal pose ({gx}, {gy}, '
                              f'{gt}): at the goal every joint configuration collides or '
                              'violates the safety margin')
            u_goal = dec.goal_cells(UNDER)
            if u_goal:
                path = dec.search([u_init], set(u_goal))
                if path is not None:
                    best = plan_cells(dec, path)
                    narrow = {c[0] for c in narrow_cells(dec, path)}
                    if not narrow:
                        return result(PlanStatus.FOUND, '', cells=best)
                    for leaf_id in sorted(narrow):  # every narrow cell's slice at once
                        dec.split(dec.leaves[leaf_id])
                    iteration += 1
                    continue
            over_path = dec.search([o_init], set(o_goal))
            if over_path is None:
                return result(PlanStatus.INFEASIBLE, '', reachable=dec.reachable([o_init]))
            if not refine(dec, over_path, [u_init], u_goal):
                stuck = ('the minimum slice size was reached along the chain of '
                         'over-approximation cells')
                continue
            iteration += 1
    except LimitReached as exc:
        if best is not None:  # a solution exists; the limit only stopped widening it
            return result(PlanStatus.FOUND, '', cells=best)
        # How far the search got: the under cells proved reachable from the start.
        start = dec.start_cell if dec.start_cell is not None and \
            dec.start_cell[0] in dec.leaves else None
        return result(PlanStatus.LIMIT, str(exc), reachable=dec.reachable([start]) if start else ())


# ---------------------------------------------------------------------------
# From cells to the plan


def narrow_cells(dec: Decomposition, path: list[CellId]) -> list[CellId]:
    """The cells of the path narrower than ``min_region_width`` whose slice can
    still be split, narrowest first. Narrow regions make the controller's
    governor creep (its speed is capped by the squared clearance), so a found
    path is refined until its cells are wide enough or the limits stop it
    (docs/method.md, "wide enough for the controller"; beyond the paper)."""
    goal = Point(dec.scenario.goal_object[0], dec.scenario.goal_object[1])

    def width(c):
        w = region_width(dec.region(c))
        if c == path[-1]:  # the governor must also reach the goal point itself
            w = min(w, 2.0 * dec.region(c).exterior.distance(goal))
        return w
    narrow = [(width(c), c) for c in path if dec.splittable(dec.leaves[c[0]]).any()]
    return [c for w, c in sorted(narrow) if w < dec.config.min_region_width]


def lifted_theta(leaf: Leaf, reference: float) -> tuple[float, float]:
    """The leaf's augmented theta interval, shifted by a multiple of 2 pi so
    that its middle is closest to ``reference``."""
    lo, hi = float(leaf.alo[0]), float(leaf.ahi[0])
    shift = TWO_PI * round((reference - 0.5 * (lo + hi)) / TWO_PI)
    return lo + shift, hi + shift


def plan_cells(dec: Decomposition, path: list[CellId]) -> tuple[PlanCell, ...]:
    """The plan's cells: augmented intervals, theta lifted continuously along
    the path from the start orientation, regions as MULTIPOLYGONs."""
    cells, reference = [], dec.scenario.start_object[2]
    for cell in path:
        leaf = dec.leaves[cell[0]]
        theta = lifted_theta(leaf, reference)
        reference = 0.5 * (theta[0] + theta[1])
        joints, k0 = [], 1
        for robot in dec.scenario.robots:
            joints.append(tuple((float(leaf.alo[k0 + j]), float(leaf.ahi[k0 + j]))
                                for j in range(robot.n_joints)))
            k0 += robot.n_joints
        cells.append(PlanCell(theta=theta, joints=tuple(joints),
                              region=MultiPolygon([plan_region(dec.region(cell))])))
    return tuple(cells)


def explain_reach(dec: Decomposition, reachable: list[CellId], kind: str
                  ) -> tuple[str, object]:
    """Words, and the planar region, for the cells of ``kind`` reachable from
    the start: which positions, orientations and slices, and how far the goal
    is from them."""
    region = shapely.union_all([dec.region(c) for c in reachable])
    leaves = sorted({c[0] for c in reachable})
    thetas = [(float(dec.leaves[i].lo[0]), float(dec.leaves[i].hi[0])) for i in leaves]
    gx, gy, gt = dec.scenario.goal_object
    goal = Point(gx, gy)
    nearest = min(reachable, key=lambda c: dec.region(c).distance(goal))
    nl = dec.leaves[nearest[0]]
    box = ', '.join(f'[{a:.3f}, {b:.3f}]' for a, b in zip(nl.lo, nl.hi))
    minx, miny, maxx, maxy = region.bounds
    text = (f'the {len(reachable)} {kind} cells reachable from the start ({len(leaves)} '
            f'slices, theta from {min(t[0] for t in thetas):.3f} to '
            f'{max(t[1] for t in thetas):.3f} rad) cover object positions in x [{minx:.2f}, '
            f'{maxx:.2f}] m, y [{miny:.2f}, {maxy:.2f}] m ({region.area:.2f} m^2); the goal '
            f'position ({gx}, {gy}) is {region.distance(goal):.2f} m from them; the closest '
            f'is in the slice (theta, joints) = {box}')
    return text, region


def explain_infeasible(dec: Decomposition, reachable: list[CellId]) -> tuple[str, object]:
    """Words, and the planar region, for where the over-approximation separates
    the start from the goal."""
    text, region = explain_reach(dec, reachable, 'over')
    return 'no chain of over-approximation cells joins the start to the goal: ' + text, region


@dataclass(frozen=True)
class PlanningResult:
    """What ``plan_scenario`` returns: the plan; the decomposition and the
    search's raw result (for figures and diagnostics); ``blocked``, the planar
    region reachable from the start when the answer is not found (or None);
    ``ends``, the start's and the goal's own cells where they keep less than
    the margin (start_margin.py)."""

    plan: CellPlan
    decomposition: Decomposition
    search: SearchResult
    blocked: object = None
    ends: tuple[WayOut, ...] = ()

    @property
    def way_out(self) -> WayOut | None:
        """The start's own cell, when it keeps less than the margin."""
        return next((e for e in self.ends if e.end == 'start'), None)

    @property
    def way_in(self) -> WayOut | None:
        """The goal's own cell, when it keeps less than the margin."""
        return next((e for e in self.ends if e.end == 'goal'), None)

    def notes(self, safety_margin: float) -> list[str]:
        """What the plan's summary says beyond its cells (start_margin.py)."""
        return [e.note(safety_margin) for e in self.ends]


def plan_scenario(scenario: Scenario, config: PlannerConfig = PlannerConfig(),
                  progress=None) -> PlanningResult:
    """Plan ``scenario`` (see PlanningResult). A start that keeps less than
    the safety margin gets a cell of its own to its way out, from which the
    rest is planned; a goal that close, one from its way out, to which the
    rest is planned (start_margin.py)."""
    start = Configuration(*scenario.start_object, joints=scenario.start_joints)
    out = way_out(scenario, start, config.safety_margin)
    into = way_in(scenario, config.safety_margin)
    if out is None and into is None:
        return _plan(scenario, config, progress)
    rest = _plan(scenario.with_task(
        scenario.start_object if out is None else out.exit, scenario.start_joints,
        scenario.goal_object if into is None else into.exit,
        None if into is None else into.joints), config, progress)
    ends = tuple(e for e in (out, into) if e is not None)
    plan = rest.plan
    if plan.status == PlanStatus.FOUND:
        cells = (*([out.cell] if out else []), *plan.cells, *([into.cell] if into else []))
        plan = replace(plan, cells=cells, stats=replace(plan.stats, cells=len(cells)))
    else:
        plan = replace(plan, status=_status_to_way_in(plan.status, into),
                       reason='; '.join([*_way_reasons(out, into), plan.reason]))
    return replace(rest, plan=plan, ends=ends)


def _way_reasons(out: WayOut | None, into: WayOut | None) -> list[str]:
    words = []
    if out is not None:
        words.append(f'from the start\'s way out at ({out.exit[0]:.3f}, {out.exit[1]:.3f})')
    if into is not None:
        words.append(f'to the goal\'s way out at ({into.exit[0]:.3f}, {into.exit[1]:.3f}) '
                     'with the joints chosen for the goal')
    return words


def _status_to_way_in(status: PlanStatus, into: WayOut | None) -> PlanStatus:
    """A proof that the goal's way out cannot be reached with the joints
    chosen for it is no proof for the goal itself (other joints might reach
    it): the answer is then ``limit``, not ``infeasible``."""
    return PlanStatus.LIMIT if into is not None and status == PlanStatus.INFEASIBLE else status


def _plan(scenario: Scenario, config: PlannerConfig, progress) -> PlanningResult:
    t0 = time.monotonic()
    dec = Decomposition(scenario, config, build=False)   # slices made at its first turn
    res = connect_configs(dec, progress)
    seconds = time.monotonic() - t0
    reason, blocked = res.reason, None
    cells: tuple[PlanCell, ...] = ()
    if res.status == PlanStatus.FOUND and res.cells is not None:
        cells = split_orientations(dec.geometry, scenario, res.cells, SplitConfig(
            config.orientation_splits, config.slice_overlap, config.min_region_overlap))
        seconds = time.monotonic() - t0
    elif res.status == PlanStatus.INFEASIBLE and res.reachable:
        reason, blocked = explain_infeasible(dec, res.reachable)
    elif res.status == PlanStatus.LIMIT and res.reachable:
        text, blocked = explain_reach(dec, res.reachable, 'under-approximation')
        reason = f'{res.reason}; so far {text}'
    elif res.status == PlanStatus.LIMIT:
        reason = f'{res.reason}; no under-approximation cell holds the start yet' \
            if dec.start_cell is None else res.reason
    stats = PlanStats(seconds=round(seconds, 3), iterations=res.iterations,
                      slices=len(dec.leaves), cells=len(cells),
                      unclassified_volume=round(dec.unclassified_volume(), 6))
    plan = CellPlan(scenario=scenario.name, status=res.status, stats=stats, cells=cells,
                    reason=reason)
    return PlanningResult(plan, dec, res, blocked)
