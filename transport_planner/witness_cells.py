"""Certifying a witness path: cells grown around it (docs/method.md, "Witness").

Given a witness path (witness.py: waypoints x = (px, py, theta, q...), theta
unwrapped), this module covers it with plan cells, each a compound slice (a
box of theta and joint intervals) with one connected component of that
box's under-approximation region W ⊖ N̄(S) (paper Eq. 8, cell_geometry.py).
Every configuration of every such cell is free by the same argument as for
the decomposition's cells; the witness only chooses which boxes to try.

Greedily from the start: a cell holds the waypoints i..j when its box is the
waypoints' bounding box padded by ``pad`` (m of footprint motion per
parameter, so pad / sweep radius in each interval), the box is
self-collision admissible, and one component of its under region holds all
their positions at least REGION_CLEARANCE inside. The pad is chosen once
per cell, the largest of PAD_LEVELS that holds waypoints i and i + 1 (wide
cells leave the controller room); then j grows by doubling and bisection.
The next cell starts at waypoint j, so consecutive cells share a
configuration with a pad around it in every interval and a disk of radius
REGION_CLEARANCE in their regions: they overlap properly, as transitions
need.

The regions are computed in the free space clipped to a window round the
waypoints (CellGeometry.local_under_region), a subset of the exact region,
so a cell's cost depends on the obstacles near it, not on the floor's size.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from transport_common.plan import PlanCell
from transport_planner.cell_geometry import ADMISSIBLE, CellGeometry
from transport_planner.freespace import polygons_of
from transport_planner.witness import CollisionChecker, Witness, WitnessConfig

# m of footprint motion each interval is padded by around the waypoints, widest first
PAD_LEVELS = (0.16, 0.08, 0.04, 0.02, 0.01, 0.005, 0.002, 0.0005)
REGION_CLEARANCE = 0.01   # m: waypoints this far inside their cells' regions
WINDOW_MARGIN = 1.0       # m of positions kept round the waypoints beyond the system's radius


@dataclass(frozen=True)
class CertifiedPath:
    """The cells covering a witness (``cells``), or where certification
    stopped (``failed_at``: the first waypoint index no cell could hold)."""

    cells: tuple[PlanCell, ...]
    failed_at: int | None = None
    boxes_tried: int = 0


class Certifier:
    """Grows cells around witness paths for one scenario's geometry."""

    def __init__(self, geometry: CellGeometry):
        self.geo = geometry
        vr = geometry.vr
        self.radii = np.maximum(geometry.sweep_radii, 1e-3)
        self.lower, self.upper = vr.lower, vr.upper
        self.joint_counts = tuple(r.n_joints for r in geometry.scenario.robots)
        self.tried = 0

    def box(self, x: np.ndarray, pad: float) -> tuple[np.ndarray, np.ndarray]:
        """The bounding box of configurations x (k, 3 + joints) over (theta,
        joints), padded by ``pad`` m of footprint motion; joints clipped to
        their limits."""
        q = x[:, 2:]
        lo = q.min(axis=0) - pad / self.radii
        hi = q.max(axis=0) + pad / self.radii
        lo[1:] = np.maximum(lo[1:], self.lower[1:])
        hi[1:] = np.minimum(hi[1:], self.upper[1:])
        return lo, hi

    def cell(self, w: np.ndarray, i: int, j: int, pad: float) -> PlanCell | None:
        """A cell holding the waypoints w[i..j] (configurations), or None."""
        self.tried += 1
        x = w[i:j + 1]
        lo, hi = self.box(x, pad)
        if self.geo.self_collision_status(lo, hi, lo, hi) != ADMISSIBLE:
            return None
        reach = self.geo.system_radius + WINDOW_MARGIN
        window = (x[:, 0].min() - reach, x[:, 1].min() - reach,
                  x[:, 0].max() + reach, x[:, 1].max() + reach)
        region = self.geo.local_under_region(lo, hi, window)
        for poly in polygons_of(region):
            if not shapely.intersects_xy(poly, x[0, 0], x[0, 1]):
                continue
            # The start and the goal need only be in the cell; the waypoints
            # shared with a neighbour need room round them for the overlap.
            inner = poly.buffer(-REGION_CLEARANCE)
            held = shapely.contains_xy(inner, x[:, 0], x[:, 1])
            held[0] |= i == 0
            held[-1] |= j == len(w) - 1
            return self._plan_cell(lo, hi, poly) if held.all() else None
        return None

    def _plan_cell(self, lo: np.ndarray, hi: np.ndarray, region: Polygon) -> PlanCell:
        joints, k = [], 1
        for n in self.joint_counts:
            joints.append(tuple((float(lo[k + j]), float(hi[k + j])) for j in range(n)))
            k += n
        # Repeated vertices (the Minkowski sums have some) would make
        # zero-length boundary elements for the robots' harmonic maps.
        region = shapely.remove_repeated_points(shapely.normalize(region), 1e-9)
        return PlanCell(theta=(float(lo[0]), float(hi[0])), joints=tuple(joints),
                        region=MultiPolygon([region]))

    def certify(self, waypoints: np.ndarray,
                out_of_time: Callable[[], bool] = lambda: False) -> CertifiedPath:
        """Cells covering the waypoints from the first to the last (see the
        module's docstring); stops, failed, when ``out_of_time``."""
        self.tried = 0
        w = np.asarray(waypoints, float)
        last = len(w) - 1
        cells: list[PlanCell] = []
        i = 0
        while True:
            if out_of_time():
                return CertifiedPath(tuple(cells), failed_at=i, boxes_tried=self.tried)
            first = min(i + 1, last)
            pad, cell = next(((p, c) for p in PAD_LEVELS
                              if (c := self.cell(w, i, first, p)) is not None),
                             (None, None))
            if cell is None or pad is None:
                return CertifiedPath(tuple(cells), failed_at=i, boxes_tried=self.tried)
            good, bad = first, None
            while good < last and bad is None:       # doubling
                j = min(last, i + 2 * (good - i))
                c = self.cell(w, i, j, pad)
                if c is None:
                    bad = j
                else:
                    good, cell = j, c
            while bad is not None and bad - good > 1:   # bisection
                j = (good + bad) // 2
                c = self.cell(w, i, j, pad)
                if c is None:
                    bad = j
                else:
                    good, cell = j, c
            cells.append(cell)
            if good == last:
                return CertifiedPath(tuple(cells), boxes_tried=self.tried)
            i = good


@dataclass(frozen=True)
class WitnessSchedule:
    """How witness searches are interleaved with the decomposition, by work
    (iterations), never by time. Attempt k (k = 0, 1, ...) uses seed k,
    ``first_iterations`` * 2**min(k, 5) RRT-Connect iterations and the
    clearance CLEARANCES[min(k, 3)]; attempt k + 1 comes after
    ``every`` * 2**(k + 1) more iterations of the decomposition, so on an
    infeasible layout the witness costs about as much as the proof."""

    first_iterations: int = 500
    every: int = 10
    max_attempts: int = 8
    clearances: tuple[float, ...] = (0.05, 0.03, 0.015, 0.008)
    goal_samples: int = 6   # random goal joint vectors tried besides the start's and the middle


class WitnessSearch:
    """Witness paths (witness.py) certified into plans (Certifier)."""

    def __init__(self, geometry: CellGeometry, schedule: WitnessSchedule = WitnessSchedule()):
        self.geo = geometry
        self.schedule = schedule
        self.certifier = Certifier(geometry)
        s = geometry.scenario
        top = schedule.clearances[0]
        levels = tuple(top * 0.5 ** k for k in range(7)) + (0.0,)
        self.checker = CollisionChecker(geometry.vr, geometry.free, geometry.margin,
                                        geometry.part_pairs, levels)
        self.weights = np.concatenate([[1.0, 1.0], geometry.sweep_radii])
        q0 = np.array([v for qk in s.start_joints for v in qk])
        self.start = np.concatenate([s.start_object, q0])
        vr = geometry.vr
        # The format gives no goal joints: the start's, the middle of their
        # ranges, and seeded random ones; the search may end at any free one.
        rng = np.random.default_rng(0)
        joint_choices = [q0, 0.5 * (vr.lower[1:] + vr.upper[1:])] + \
            [rng.uniform(vr.lower[1:], vr.upper[1:]) for _ in range(schedule.goal_samples)]
        self.goals = [np.concatenate([s.goal_object, q]) for q in joint_choices]
        self.attempts = 0
        self.last: CertifiedPath | None = None

    def attempt(self, out_of_time: Callable[[], bool] = lambda: False
                ) -> tuple[PlanCell, ...] | None:
        """The next attempt: a witness path and its cells, or None (also when
        ``out_of_time`` says so: the planner's wall-clock limit, if any)."""
        k = self.attempts
        self.attempts += 1
        sch = self.schedule
        config = WitnessConfig(seed=k, max_iterations=sch.first_iterations * 2 ** min(k, 5),
                               clearance=sch.clearances[min(k, len(sch.clearances) - 1)])
        witness = Witness(self.checker, self.weights, self.geo.free.bounds, config)
        path = witness.search(self.start, self.goals, out_of_time)
        if path is None:
            self.last = None
            return None
        self.last = self.certifier.certify(witness.waypoints(path), out_of_time)
        return self.last.cells if self.last.failed_at is None else None
