"""The complete planner: adaptive cell decomposition of the configuration space
(paper Section 4.1, Algorithm 1 CONNECTCONFIGS and Algorithm 2 REFINE).

Slices. A *simple slice* is an interval of one parameter: the object
orientation theta (an angle on the circle) or one joint. A *compound slice* is
one simple slice per parameter, a box. The cover is a kd-tree of boxes
(docs/method.md): each refinement bisects one leaf along its longest simple
slice, lengths normalised by their domain (so radians and metres compare).
Theta slices are sub-intervals of [0, 2 pi]; adjacency compares them modulo
2 pi, so slices wrap around correctly.

Overlap. A leaf's under cells are computed for its *augmented* box: every
interval widened by ``slice_overlap`` on each side (joints clipped to their
limits), as in the paper's Table 1, so that neighbouring leaves' cells share
proper intervals, which the controller needs (docs/method.md). Its over
cells are computed for the leaf's own (ideal) box: the ideal boxes cover the
configuration space, which is all the infeasibility proof needs, and they
give tighter over-approximations.

Cells. For a leaf S: the under cells are the connected components of
W̲_S = W ⊖ N̄(S) (safe for every configuration of S) and the over cells those of
W̄_S = W ⊖ N̲(S) (every free configuration of S lies in one). Self-collision
(docs/method.md): a leaf whose over-approximated parts are pairwise
disjoint is *admissible*; one where some pair's under-approximations overlap
is *excluded* (no cell at all); otherwise it is *obscure*: over cells only,
so it must be refined before it can carry a plan.

Statements (paper Section 4.1): a chain of adjacent under cells from start to
goal is a solution; none of over cells proves infeasibility (the over cells
cover the free configuration space and a free path crossing between leaves
does so in both closed boxes, whose over regions then intersect); otherwise
refine along the chain of over cells (Algorithm 2) and repeat.

Interleaved with it by work, witness paths sampled by OMPL are certified
into plans of under cells of their own boxes (witness_cells.py); the geometry
of any box, a leaf's or a witness cell's, is cell_geometry.py's.
"""
from __future__ import annotations

import enum
import heapq
import math
import time
from dataclasses import dataclass, field
from typing import Callable, NamedTuple

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Point, Polygon

from transport_common.plan import TWO_PI, CellPlan, PlanCell, PlanStats, PlanStatus
from transport_common.scenario import Scenario
from transport_planner.approximation import VirtualRobot
from transport_planner.cell_geometry import ADMISSIBLE, EXCLUDED, CellGeometry, LeafStatus
from transport_planner.freespace import polygons_of
from transport_planner.witness_cells import WitnessSchedule, WitnessSearch


class CellKind(enum.StrEnum):
    """A cell of a slice's under- or over-approximation."""

    UNDER = 'under'
    OVER = 'over'


UNDER, OVER = CellKind


@dataclass(frozen=True)
class PlannerConfig:
    """Planner parameters (units: s, m, rad). The first eight are the planner
    node's parameters: the node and ./transport plan pass theirs in (from
    config/parameters.yaml, whose defaults these equal: a test compares
    them), so this module needs no installed environment. The rest are the
    search's internal constants. ``time_limit`` 0 means none: the work limits
    decide, the same everywhere."""

    time_limit: float = 0.0
    max_iterations: int = 10000
    max_slices: int = 15000
    safety_margin: float = 0.03
    slice_overlap: float = 0.05
    min_slice_fraction: float = 0.002
    min_region_width: float = 0.15
    witness_attempts: int = 8            # witness searches at most (0: the paper's search alone)
    initial_theta_levels: int = 3        # theta pre-split into 2**levels slices
    depth_weight: float = 0.5            # graph-search penalty per bisection level
    distance_weight: float = 0.2         # graph-search cost per metre between cells
    min_cell_area: float = 1e-4          # m^2; smaller under cells are not used
    min_region_overlap: float = 1e-4     # m^2; under cells must share this much area


@dataclass(eq=False)
class Leaf:
    """A leaf compound slice. ``lo``/``hi``: ideal box (theta first, then the
    joints robot-major); ``alo``/``ahi``: the augmented box its geometry is
    computed for."""

    id: int
    lo: np.ndarray
    hi: np.ndarray
    alo: np.ndarray
    ahi: np.ndarray
    depth: int
    status: LeafStatus = LeafStatus.OBSCURE
    under: list = field(default_factory=list)       # under cells (Polygons)
    over: list = field(default_factory=list)        # over cells (Polygons)
    under_over: list = field(default_factory=list)  # over cell index holding each under cell
    under_area: float = 0.0
    over_area: float = 0.0
    neighbours: set = field(default_factory=set)


class CellId(NamedTuple):
    """One cell: its leaf slice, its kind, its index among the leaf's cells."""

    leaf: int
    kind: CellKind
    number: int   # among the leaf's cells of this kind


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


class Decomposition:
    """The cover, its cells and their adjacency for one scenario."""

    def __init__(self, scenario: Scenario, config: PlannerConfig):
        self.scenario = scenario
        self.config = config
        self.geometry = CellGeometry(scenario, config.safety_margin)
        self.vr: VirtualRobot = self.geometry.vr
        self.free = self.geometry.free
        self.margin = self.geometry.margin
        self.sweep_radii = self.geometry.sweep_radii
        self.part_pairs = self.geometry.part_pairs
        self.min_width = config.min_slice_fraction * self.vr.widths
        self.leaves: dict[int, Leaf] = {}
        self.next_leaf_id = 0
        self._adjacent_cache: dict = {}
        self._adjacent_keys: dict[int, list] = {}   # leaf id -> its adjacency cache keys
        self._neighbour_cache: dict = {}
        self._point_cache: dict = {}
        self._heuristic_cache: dict = {}
        self._bounds_cache: dict = {}
        # Leaves whose ideal theta interval holds the goal orientation, and
        # their goal cells (a leaf's cells never change once classified).
        self._goal_theta = float(scenario.goal_object[2]) % TWO_PI
        self._goal_point = Point(scenario.goal_object[0], scenario.goal_object[1])
        self._goal_leaves: set[int] = set()
        self._goal_cell_cache: dict = {}
        self.deadline = math.inf          # set by connect_configs from time_limit
        self.witness_attempts = 0         # witness searches begun (connect_configs)
        self.start_cell: CellId | None = None
        self._build_initial_cover()

    # ------------------------------------------------------------------ slices

    def _augment(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        eps = self.config.slice_overlap
        alo, ahi = lo - eps, hi + eps
        alo[1:] = np.maximum(alo[1:], self.vr.lower[1:])
        ahi[1:] = np.minimum(ahi[1:], self.vr.upper[1:])
        return alo, ahi

    def _new_leaf(self, lo, hi, depth) -> Leaf:
        alo, ahi = self._augment(lo.copy(), hi.copy())
        leaf = Leaf(self.next_leaf_id, lo, hi, alo, ahi, depth)
        self.next_leaf_id += 1
        self._classify(leaf)
        self.leaves[leaf.id] = leaf
        if self._theta_touch(lo[0], hi[0], self._goal_theta, self._goal_theta, False):
            self._goal_leaves.add(leaf.id)
        return leaf

    def _build_initial_cover(self) -> None:
        # Never plan through a full-circle theta slice (docs/method.md).
        n = 2 ** self.config.initial_theta_levels
        made = []
        for i in range(n):
            lo, hi = self.vr.lower.copy(), self.vr.upper.copy()
            lo[0], hi[0] = TWO_PI * i / n, TWO_PI * (i + 1) / n
            made.append(self._new_leaf(lo, hi, self.config.initial_theta_levels))
        for a in made:
            for b in made:
                if a.id < b.id and self._boxes_touch(a, b):
                    a.neighbours.add(b.id)
                    b.neighbours.add(a.id)

    def check_limits(self) -> None:
        """Raise LimitReached at the slice (memory) limit or past the deadline.
        Checked before every split, so no limit is overrun by more than one
        leaf's classification."""
        if len(self.leaves) >= self.config.max_slices:
            raise LimitReached(f'slice limit of {self.config.max_slices} reached')
        if time.monotonic() > self.deadline:
            raise LimitReached(f'time limit of {self.config.time_limit} s reached')

    def normalised_widths(self, leaf: Leaf) -> np.ndarray:
        return (leaf.hi - leaf.lo) / self.vr.widths

    def splittable(self, leaf: Leaf) -> np.ndarray:
        return (leaf.hi - leaf.lo) > 2.0 * self.min_width

    def split(self, leaf: Leaf, dim: int | None = None) -> bool:
        """Bisect ``leaf`` along ``dim`` (default: its longest splittable simple
        slice). False when it is at the minimum slice size."""
        ok = self.splittable(leaf)
        if not ok.any():
            return False
        self.check_limits()
        if dim is None:
            widths = np.where(ok, self.normalised_widths(leaf), -1.0)
            dim = int(np.argmax(widths))
        mid = 0.5 * (leaf.lo[dim] + leaf.hi[dim])
        lo_a, hi_a = leaf.lo.copy(), leaf.hi.copy()
        hi_a[dim] = mid
        lo_b, hi_b = leaf.lo.copy(), leaf.hi.copy()
        lo_b[dim] = mid
        del self.leaves[leaf.id]
        self._forget_leaf(leaf)
        self._goal_leaves.discard(leaf.id)
        self._goal_cell_cache.pop((leaf.id, UNDER), None)
        self._goal_cell_cache.pop((leaf.id, OVER), None)
        for nid in leaf.neighbours:
            self.leaves[nid].neighbours.discard(leaf.id)
            self._forget_neighbours(self.leaves[nid])
        children = [self._new_leaf(lo_a, hi_a, leaf.depth + 1),
                    self._new_leaf(lo_b, hi_b, leaf.depth + 1)]
        a, b = children
        a.neighbours.add(b.id)
        b.neighbours.add(a.id)
        # A child's augmented box lies inside its parent's: its neighbours are
        # among the parent's.
        for nid in leaf.neighbours:
            other = self.leaves[nid]
            for child in children:
                if self._boxes_touch(child, other):
                    child.neighbours.add(nid)
                    other.neighbours.add(child.id)
        return True

    def longest_slice(self, a: Leaf, b: Leaf) -> tuple[Leaf, int] | None:
        """SUBDIVIDELONGEST's choice: the leaf of the two and the dimension of
        their longest splittable simple slice, or None when neither splits."""
        best = None
        for leaf in (a, b):
            ok = self.splittable(leaf)
            if ok.any():
                w = np.where(ok, self.normalised_widths(leaf), -1.0)
                d = int(np.argmax(w))
                if best is None or w[d] > best[0]:
                    best = (w[d], leaf, d)
        return None if best is None else (best[1], best[2])

    @staticmethod
    def _theta_touch(a_lo, a_hi, b_lo, b_hi, strict: bool) -> bool:
        for shift in (-TWO_PI, 0.0, TWO_PI):
            lo, hi = max(a_lo, b_lo + shift), min(a_hi, b_hi + shift)
            if (hi > lo) if strict else (hi >= lo):
                return True
        return False

    def _ideal_boxes_touch(self, a: Leaf, b: Leaf) -> bool:
        """Ideal (not augmented) boxes intersect as closed sets."""
        if not self._theta_touch(a.lo[0], a.hi[0], b.lo[0], b.hi[0], False):
            return False
        return bool(np.all(np.minimum(a.hi[1:], b.hi[1:]) >= np.maximum(a.lo[1:], b.lo[1:])))

    def _boxes_touch(self, a: Leaf, b: Leaf, strict: bool = False) -> bool:
        """Augmented boxes intersect (closed), or overlap properly when ``strict``."""
        if not self._theta_touch(a.alo[0], a.ahi[0], b.alo[0], b.ahi[0], strict):
            return False
        lo = np.maximum(a.alo[1:], b.alo[1:])
        hi = np.minimum(a.ahi[1:], b.ahi[1:])
        return bool(np.all(hi > lo) if strict else np.all(hi >= lo))

    # ------------------------------------------------------------ geometry

    def _classify(self, leaf: Leaf) -> None:
        geo = self.geometry
        self_status = geo.self_collision_status(leaf.lo, leaf.hi, leaf.alo, leaf.ahi)
        if self_status == EXCLUDED:
            leaf.status = EXCLUDED
            return
        leaf.over = polygons_of(geo.over_region(leaf.lo, leaf.hi))
        leaf.over_area = sum(p.area for p in leaf.over)
        if not leaf.over:
            leaf.status = EXCLUDED
            return
        leaf.status = self_status
        if self_status == ADMISSIBLE:
            cells = [p for p in polygons_of(geo.under_region(leaf.alo, leaf.ahi))
                     if p.area >= self.config.min_cell_area]
            for cell in cells:
                rep = cell.representative_point()
                holder = next((k for k, o in enumerate(leaf.over) if o.covers(rep)), None)
                if holder is not None:  # always, up to round-off (W̲ ⊆ W̄)
                    leaf.under.append(cell)
                    leaf.under_over.append(holder)
            for cell in leaf.under:
                shapely.prepare(cell)
            leaf.under_area = sum(p.area for p in leaf.under)
        for cell in leaf.over:
            shapely.prepare(cell)

    # ------------------------------------------------------------ cells

    def region(self, cell: CellId) -> Polygon:
        leaf = self.leaves[cell[0]]
        return (leaf.under if cell[1] == UNDER else leaf.over)[cell[2]]

    def cells_of(self, leaf: Leaf, kind: CellKind) -> list[CellId]:
        n = len(leaf.under if kind == UNDER else leaf.over)
        return [CellId(leaf.id, kind, k) for k in range(n)]

    def adjacent(self, a: CellId, b: CellId) -> bool:
        """Cell adjacency: slices adjacent and planar projections intersecting.
        Under cells (a solution) need properly overlapping intervals and a shared
        area; over cells (the infeasibility proof) any contact."""
        key = (a, b) if a < b else (b, a)
        hit = self._adjacent_cache.get(key)
        if hit is None:
            la, lb = self.leaves[a[0]], self.leaves[b[0]]
            ba, bb = self.bounds(a), self.bounds(b)
            if ba[0] > bb[2] or bb[0] > ba[2] or ba[1] > bb[3] or bb[1] > ba[3]:
                hit = False
            elif a[1] == UNDER:
                hit = self._boxes_touch(la, lb, strict=True) and \
                    self.region(a).intersection(self.region(b)).area >= \
                    self.config.min_region_overlap
            else:
                hit = self._ideal_boxes_touch(la, lb) and self.region(a).intersects(self.region(b))
            self._adjacent_cache[key] = hit
            self._adjacent_keys.setdefault(a[0], []).append(key)
            self._adjacent_keys.setdefault(b[0], []).append(key)
        return hit

    def neighbour_cells(self, cell: CellId) -> list[CellId]:
        """Cells adjacent to ``cell`` (cached until a neighbouring leaf is split)."""
        return [c for c, _ in self.neighbour_edges(cell)]

    def neighbour_edges(self, cell: CellId) -> list[tuple[CellId, float]]:
        """Adjacent cells with the search's cost of entering each from ``cell``:
        1 + depth_weight * its bisection depth + distance_weight * the distance
        between the cells' points. Cached until a neighbouring leaf is split."""
        hit = self._neighbour_cache.get(cell)
        if hit is None:
            cfg = self.config
            leaf = self.leaves[cell[0]]
            x, y = self.point(cell)
            hit = []
            for nid in sorted(leaf.neighbours):
                other = self.leaves[nid]
                step = 1.0 + cfg.depth_weight * other.depth
                for c in self.cells_of(other, cell[1]):
                    if self.adjacent(cell, c):
                        cx, cy = self.point(c)
                        hit.append((c, step + cfg.distance_weight * math.hypot(cx - x, cy - y)))
            self._neighbour_cache[cell] = hit
        return hit

    def _forget_neighbours(self, leaf: Leaf) -> None:
        for kind in (UNDER, OVER):
            for c in self.cells_of(leaf, kind):
                self._neighbour_cache.pop(c, None)

    def _forget_leaf(self, leaf: Leaf) -> None:
        """Drop every cache entry of a leaf that has been split (its cells are
        gone), so that the caches hold only the live cover."""
        self._forget_neighbours(leaf)
        for kind in (UNDER, OVER):
            for c in self.cells_of(leaf, kind):
                self._point_cache.pop(c, None)
                self._heuristic_cache.pop(c, None)
                self._bounds_cache.pop(c, None)
        for key in self._adjacent_keys.pop(leaf.id, ()):
            self._adjacent_cache.pop(key, None)

    def point(self, cell: CellId) -> tuple[float, float]:
        """A point inside the cell's region (for distances in the search)."""
        hit = self._point_cache.get(cell)
        if hit is None:
            rp = self.region(cell).representative_point()
            hit = self._point_cache[cell] = (rp.x, rp.y)
        return hit

    def bounds(self, cell: CellId) -> tuple[float, float, float, float]:
        """The cell region's bounding box (minx, miny, maxx, maxy)."""
        hit = self._bounds_cache.get(cell)
        if hit is None:
            hit = self._bounds_cache[cell] = self.region(cell).bounds
        return hit

    def heuristic(self, cell: CellId) -> float:
        """The search's heuristic: distance_weight * the distance from the cell's
        point to the goal position (admissible: every step costs at least the
        distance it covers times distance_weight)."""
        hit = self._heuristic_cache.get(cell)
        if hit is None:
            x, y = self.point(cell)
            hit = self._heuristic_cache[cell] = self.config.distance_weight * math.hypot(
                x - self.scenario.goal_object[0], y - self.scenario.goal_object[1])
        return hit

    def leaf_containing(self, theta: float, joints: np.ndarray, hints=()) -> Leaf | None:
        """The leaf whose ideal box holds (theta, joints); the leaves ``hints``
        (ids) and their neighbours are tried first."""
        t = theta % TWO_PI

        def holds(leaf):
            return leaf.lo[0] <= t <= leaf.hi[0] and np.all(leaf.lo[1:] <= joints) and \
                np.all(joints <= leaf.hi[1:])
        for lid in hints:
            leaf = self.leaves.get(lid)
            if leaf is None:
                continue
            for cand in [leaf] + [self.leaves[n] for n in sorted(leaf.neighbours)]:
                if holds(cand):
                    return cand
        for leaf in self.leaves.values():
            if leaf.lo[0] <= t <= leaf.hi[0] and np.all(leaf.lo[1:] <= joints) and \
                    np.all(joints <= leaf.hi[1:]):
                return leaf
        return None

    def goal_cells(self, kind: CellKind) -> list[CellId]:
        """Cells that hold the goal object pose (any joint values).

        The goal orientation must lie in the leaf's own (ideal) interval: the
        over cells cover it, and an under cell then holds it at least
        slice_overlap inside its plan interval, room for the controller's
        final orientation funnel. Only the leaves holding the goal orientation
        are looked at, each once (its cells never change)."""
        out: list[CellId] = []
        for lid in sorted(self._goal_leaves):
            key = (lid, kind)
            hit = self._goal_cell_cache.get(key)
            if hit is None:
                hit = [c for c in self.cells_of(self.leaves[lid], kind)
                       if self.region(c).covers(self._goal_point)]
                self._goal_cell_cache[key] = hit
            out.extend(hit)
        return out

    def search(self, sources: list[CellId], targets: set[CellId]) -> list[CellId] | None:
        """A* over the cell graph, preferring larger slices (paper: "a heuristic
        that penalises cells with smaller slices"): the costs of
        :meth:`neighbour_edges`, the heuristic of :meth:`heuristic`."""
        h = self.heuristic
        edges = self.neighbour_edges
        dist = {s: 0.0 for s in sources}
        parent: dict = {s: None for s in sources}
        heap = [(h(s), i, s) for i, s in enumerate(sources)]
        heapq.heapify(heap)
        counter = len(heap)
        done = set()
        while heap:
            _, _, cell = heapq.heappop(heap)
            if cell in done:
                continue
            done.add(cell)
            if cell in targets:
                path = [cell]
                while parent[path[-1]] is not None:
                    path.append(parent[path[-1]])
                return path[::-1]
            base = dist[cell]
            for nxt, cost in edges(cell):
                nd = base + cost
                if nd < dist.get(nxt, math.inf) and nxt not in done:
                    dist[nxt] = nd
                    parent[nxt] = cell
                    counter += 1
                    heapq.heappush(heap, (nd + h(nxt), counter, nxt))
        return None

    def reachable(self, sources: list[CellId]) -> list[CellId]:
        seen, stack = set(sources), list(sources)
        while stack:
            for nxt in self.neighbour_cells(stack.pop()):
                if nxt not in seen:
                    seen.add(nxt)
                    stack.append(nxt)
        return sorted(seen)

    # ------------------------------------------------------------ statistics

    def unclassified_volume(self) -> float:
        """Fraction of the configuration space (normalised slice volume times
        workspace area) still neither proved free nor excluded."""
        total = 0.0
        for leaf in self.leaves.values():
            if leaf.status != EXCLUDED:
                vol = float(np.prod(self.normalised_widths(leaf)))
                total += vol * max(0.0, leaf.over_area - leaf.under_area)
        return min(1.0, total / self.free.area)

    def closest_to_goal(self) -> float | None:
        """Distance (m) from the goal position to the nearest under cell
        reachable from the start, or None before the start has a cell: the
        search's best partial progress."""
        if self.start_cell is None or self.start_cell[0] not in self.leaves:
            return None
        return min(self.region(c).distance(self._goal_point)
                   for c in self.reachable([self.start_cell]))

    def n_cells(self) -> int:
        return sum(len(leaf.under) + len(leaf.over) for leaf in self.leaves.values())


# ---------------------------------------------------------------------------
# Algorithms 1 and 2


class LimitReached(Exception):
    """Raised inside the loop when a limit stops the search (status limit)."""


class MinimumSlice(LimitReached):
    """The decomposition cannot refine where it must (the minimum slice size)."""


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
    witness = WitnessSearch(dec.geometry, schedule)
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


def region_width(region: Polygon) -> float:
    """A cheap width of a region: 2 area / perimeter (the width of a long strip)."""
    return 2.0 * region.area / max(region.length, 1e-12)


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
        # Repeated vertices (the Minkowski sums have some) would make
        # zero-length boundary elements for the robots' harmonic maps.
        region = shapely.remove_repeated_points(shapely.normalize(dec.region(cell)), 1e-9)
        cells.append(PlanCell(theta=theta, joints=tuple(joints), region=MultiPolygon([region])))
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
    region reachable from the start when the answer is not found (or None)."""

    plan: CellPlan
    decomposition: Decomposition
    search: SearchResult
    blocked: object = None


def plan_scenario(scenario: Scenario, config: PlannerConfig = PlannerConfig(),
                  progress=None) -> PlanningResult:
    """Plan ``scenario`` (see PlanningResult)."""
    t0 = time.monotonic()
    dec = Decomposition(scenario, config)
    res = connect_configs(dec, progress)
    seconds = time.monotonic() - t0
    reason, blocked = res.reason, None
    cells: tuple[PlanCell, ...] = ()
    if res.status == PlanStatus.FOUND and res.cells is not None:
        cells = res.cells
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
