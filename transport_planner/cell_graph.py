"""The graph of cells over the cover, and its search (paper Section 4.1,
Algorithm 1's searches; docs/method.md, "Search and refinement").

For a leaf S: the under cells are the connected components of
W̲_S = W ⊖ N̄(S) (safe for every configuration of S) and the over cells those
of W̄_S = W ⊖ N̲(S) (every free configuration of S lies in one). Two cells are
adjacent when their slices are and their planar regions meet: under cells
(a solution) need properly overlapping intervals and a shared area, over
cells (the infeasibility proof) any contact. A* over this graph prefers
larger slices. Everything cached here is dropped when a leaf it depends on is
split (the cover's hooks).
"""
from __future__ import annotations

import enum
import heapq
import math
from typing import NamedTuple

import numpy as np
from shapely.geometry import Point, Polygon

from transport_common.plan import TWO_PI
from transport_common.scenario import Scenario
from transport_planner.config import PlannerConfig
from transport_planner.cover import Cover, Leaf


class CellKind(enum.StrEnum):
    """A cell of a slice's under- or over-approximation."""

    UNDER = 'under'
    OVER = 'over'


UNDER, OVER = CellKind


class CellId(NamedTuple):
    """One cell: its leaf slice, its kind, its index among the leaf's cells."""

    leaf: int
    kind: CellKind
    number: int   # among the leaf's cells of this kind


class CellGraph(Cover):
    """The cover's cells, their adjacency and the searches over them."""

    def __init__(self, scenario: Scenario, config: PlannerConfig, build: bool = True):
        # The caches first: the cover's initial leaves are made by Cover.build.
        self._adjacent_cache: dict = {}
        self._adjacent_keys: dict[int, list] = {}   # leaf id -> its adjacency cache keys
        self._neighbour_cache: dict = {}
        self._point_cache: dict = {}
        self._heuristic_cache: dict = {}
        self._bounds_cache: dict = {}
        # (leaf id, kind) -> its cells, and their regions' bounding boxes as an
        # (n, 4) array: a leaf's cells never change once it is classified, and
        # on a 200-shelf floor a slice has hundreds of them, so a cell's
        # neighbours are found among the boxes that meet its own, vectorised
        # (testing each pair by itself took 938 of a limited floor run's 1338 s).
        self._cells_cache: dict = {}
        self._boxes_cache: dict = {}
        # Leaves whose ideal theta interval holds the goal orientation, and
        # their goal cells (a leaf's cells never change once classified).
        self._goal_theta = float(scenario.goal_object[2]) % TWO_PI
        self._goal_point = Point(scenario.goal_object[0], scenario.goal_object[1])
        # A goal with given joints (start_margin.py's way in) lies only in
        # the leaves whose box holds them too.
        self._goal_joints = None if scenario.goal_joints is None else \
            np.array([v for qk in scenario.goal_joints for v in qk])
        self._goal_leaves: set[int] = set()
        self._goal_cell_cache: dict = {}
        self.start_cell: CellId | None = None
        super().__init__(scenario, config, build)

    def _leaf_added(self, leaf: Leaf) -> None:
        if self._theta_touch(leaf.lo[0], leaf.hi[0], self._goal_theta, self._goal_theta, False) \
                and (self._goal_joints is None or (np.all(leaf.lo[1:] <= self._goal_joints)
                                                   and np.all(self._goal_joints <= leaf.hi[1:]))):
            self._goal_leaves.add(leaf.id)

    def _leaf_removed(self, leaf: Leaf) -> None:
        self._forget_leaf(leaf)
        self._goal_leaves.discard(leaf.id)
        self._goal_cell_cache.pop((leaf.id, UNDER), None)
        self._goal_cell_cache.pop((leaf.id, OVER), None)

    def _neighbours_changed(self, leaf: Leaf) -> None:
        self._forget_neighbours(leaf)

    # ------------------------------------------------------------ cells

    def region(self, cell: CellId) -> Polygon:
        leaf = self.leaves[cell[0]]
        return (leaf.under if cell[1] == UNDER else leaf.over)[cell[2]]

    def cells_of(self, leaf: Leaf, kind: CellKind) -> list[CellId]:
        key = (leaf.id, kind)
        hit = self._cells_cache.get(key)
        if hit is None:
            n = len(leaf.under if kind == UNDER else leaf.over)
            hit = self._cells_cache[key] = [CellId(leaf.id, kind, k) for k in range(n)]
        return list(hit)

    def _boxes_of(self, leaf: Leaf, kind: CellKind) -> np.ndarray:
        """The bounding boxes (minx, miny, maxx, maxy) of the leaf's cells of
        ``kind``, in their order, as an (n, 4) array."""
        key = (leaf.id, kind)
        hit = self._boxes_cache.get(key)
        if hit is None:
            cells = self.cells_of(leaf, kind)
            hit = self._boxes_cache[key] = \
                np.array([self.bounds(c) for c in cells], float).reshape(-1, 4)
        return hit

    def _meeting(self, cell: CellId, other: Leaf) -> list[CellId]:
        """The cells of ``other`` (of ``cell``'s kind, in their order) whose
        bounding boxes meet ``cell``'s: the only ones ``adjacent`` can accept."""
        boxes = self._boxes_of(other, cell[1])
        ax0, ay0, ax1, ay1 = self.bounds(cell)
        meet = (boxes[:, 0] <= ax1) & (ax0 <= boxes[:, 2]) & \
            (boxes[:, 1] <= ay1) & (ay0 <= boxes[:, 3])
        return [CellId(other.id, cell[1], int(k)) for k in np.flatnonzero(meet)]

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
                for c in self._meeting(cell, other):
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
        for kind in (UNDER, OVER):
            self._cells_cache.pop((leaf.id, kind), None)
            self._boxes_cache.pop((leaf.id, kind), None)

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

    def goal_cells(self, kind: CellKind) -> list[CellId]:
        """Cells that hold the goal object pose (any joint values, or the
        scenario's goal_joints where it has them).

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
