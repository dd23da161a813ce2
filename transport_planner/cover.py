"""The cover of the configuration space: a kd-tree of compound slices
(paper Section 4.1; docs/method.md, "Configuration space and slices").

A *simple slice* is an interval of one parameter: the object orientation
theta (an angle on the circle) or one joint. A *compound slice* is one simple
slice per parameter, a box. The cover's leaves are boxes that together cover
the configuration space; each refinement bisects one leaf along its longest
simple slice, lengths normalised by their domain (so radians and metres
compare). Theta slices are sub-intervals of [0, 2 pi]; adjacency compares
them modulo 2 pi, so slices wrap around correctly.

Overlap. A leaf's under cells are computed for its *augmented* box: every
interval widened by ``slice_overlap`` on each side (joints clipped to their
limits), as in the paper's Table 1, so that neighbouring leaves' cells share
proper intervals, which the controller needs (docs/method.md). Its over
cells are computed for the leaf's own (ideal) box: the ideal boxes cover the
configuration space, which is all the infeasibility proof needs, and they
give tighter over-approximations.

Each leaf is classified when it is made (its under and over regions' pieces
and its self-collision status, cell_geometry.py); the graph of its cells is
cell_graph.py's.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import shapely

from transport_common.plan import TWO_PI
from transport_common.scenario import Scenario
from transport_planner.approximation import VirtualRobot
from transport_planner.cell_geometry import ADMISSIBLE, EXCLUDED, CellGeometry, LeafStatus
from transport_planner.config import PlannerConfig
from transport_planner.freespace import polygons_of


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


class LimitReached(Exception):
    """Raised inside the loop when a limit stops the search (status limit)."""


class MinimumSlice(LimitReached):
    """The decomposition cannot refine where it must (the minimum slice size)."""


class Cover:
    """The leaves of the kd-tree of slices for one scenario, each classified,
    with their neighbours (leaves whose augmented boxes touch)."""

    def __init__(self, scenario: Scenario, config: PlannerConfig, build: bool = True):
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
        self.deadline = math.inf          # set by connect_configs from time_limit
        self.built = False
        if build:
            self.build()

    def build(self) -> None:
        """Make the initial slices (once): deferred by ``build=False`` until the
        decomposition's first turn, so that a witness certified before it
        (witness_cells.py) costs no slices."""
        if not self.built:
            self.built = True
            self._build_initial_cover()

    # Hooks for what is built on the cover (cell_graph.py): a leaf made, a
    # leaf split away, a leaf whose neighbours changed.

    def _leaf_added(self, leaf: Leaf) -> None:
        pass

    def _leaf_removed(self, leaf: Leaf) -> None:
        pass

    def _neighbours_changed(self, leaf: Leaf) -> None:
        pass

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
        self._leaf_added(leaf)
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
        self._leaf_removed(leaf)
        for nid in leaf.neighbours:
            self.leaves[nid].neighbours.discard(leaf.id)
            self._neighbours_changed(self.leaves[nid])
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

    def unclassified_volume(self) -> float:
        """Fraction of the configuration space (normalised slice volume times
        workspace area) still neither proved free nor excluded: all of it
        before the first slices are made."""
        if not self.built:
            return 1.0
        total = 0.0
        for leaf in self.leaves.values():
            if leaf.status != EXCLUDED:
                vol = float(np.prod(self.normalised_widths(leaf)))
                total += vol * max(0.0, leaf.over_area - leaf.under_area)
        return min(1.0, total / self.free.area)
