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
their positions. The pad is chosen once per cell among the widest of
PAD_LEVELS that hold waypoints i and i + 1 (wide cells leave the controller
room), the one whose cell reaches furthest; j grows by doubling and
bisection. The next cell starts at a waypoint
of this one that lies REGION_CLEARANCE inside both cells' regions, so
consecutive cells share a configuration with a pad around it in every
interval and a disk of radius REGION_CLEARANCE in their regions: they
overlap properly, as transitions need. With a room asked
(PlannerConfig.witness_room), a cell holds a waypoint only that far inside
its region, where some cell can (docs/method.md, "Room in the cells").

On large floors (more than LOCAL_ABOVE_EDGES boundary edges) the regions are
computed in the free space clipped to a window round the waypoints
(CellGeometry.under_region_holding), a subset of the exact region, so that a
cell's cost depends on the obstacles near it, not on the floor's size; in a
room the whole region is used (wider cells, holes round pillars kept).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from transport_common.plan import PlanCell
from transport_planner.cell_geometry import ADMISSIBLE, CellGeometry, plan_region
from transport_planner.freespace import polygons_of
from transport_planner.witness import CollisionChecker, Witness, WitnessConfig

# m of footprint motion each interval is padded by around the waypoints, widest first
PAD_LEVELS = (0.16, 0.08, 0.04, 0.02, 0.01, 0.005, 0.002, 0.0005)
REGION_CLEARANCE = 0.005  # m: a waypoint shared by two cells lies this far inside both
WINDOW_MARGIN = 1.5       # m of positions kept round the waypoints beyond the system's radius
LOCAL_ABOVE_EDGES = 400   # workspaces with more boundary edges get windowed regions
APPROACH_STEPS = (0.02, 0.05, 0.1, 0.2)   # m: translations tried away from a close end
APPROACH_DIRECTIONS = 16
PAD_TRIES = 2            # pads compared for each cell
GOAL_REACH = 16          # waypoints from the goal within which narrower pads are tried too
JUNCTION_RETRIES = 8      # first waypoints tried for a cell before the witness is given up


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two configurations are equal, orientations modulo 2 pi."""
    return bool(np.allclose(a[:2], b[:2]) and np.allclose(a[3:], b[3:])
                and abs(math.remainder(float(a[2] - b[2]), 2.0 * math.pi)) < 1e-9)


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
        self._last_run = 1      # waypoints the last cell held beyond its first
        self._continued = False  # the first waypoint joins cells certified before
        self._room: np.ndarray | None = None    # m each waypoint asks inside its cell's region
        self._asked: np.ndarray | None = None   # the room the cheap test asks now (None: none)
        self._admissible: list = []     # joint boxes seen while one reach is searched
        self._inadmissible: list = []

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
        """A cell holding the waypoints w[i..j] (configurations), or None:
        all their positions in one component of the box's under region, the
        first REGION_CLEARANCE inside it unless it is the start (it is shared
        with the previous cell)."""
        x = w[i:j + 1]
        lo, hi = self.box(x, pad)
        window = None
        if len(self.geo.edges) > LOCAL_ABOVE_EDGES:   # a large floor: a window round x
            reach = self.geo.system_radius + WINDOW_MARGIN
            window = (x[:, 0].min() - reach, x[:, 1].min() - reach,
                      x[:, 0].max() + reach, x[:, 1].max() + reach)
        region = self.geo.under_region_holding(lo, hi, x[:, :2], window)
        if region is None:
            return None
        poly = next((p for p in polygons_of(region)
                     if shapely.intersects_xy(p, x[0, 0], x[0, 1])), None)
        if poly is None or not shapely.intersects_xy(poly, x[:, 0], x[:, 1]).all():
            return None
        if (i > 0 or self._continued) and not self.inside(poly, x[0]):
            return None
        if self.geo.self_collision_status(lo, hi, lo, hi) != ADMISSIBLE:
            return None
        return self._plan_cell(lo, hi, poly)

    @staticmethod
    def inside(poly: Polygon, x: np.ndarray) -> bool:
        """Whether the position of configuration x is REGION_CLEARANCE inside."""
        point = shapely.Point(x[0], x[1])
        return poly.covers(point) and poly.boundary.distance(point) >= REGION_CLEARANCE

    def _plan_cell(self, lo: np.ndarray, hi: np.ndarray, region: Polygon) -> PlanCell:
        joints, k = [], 1
        for n in self.joint_counts:
            joints.append(tuple((float(lo[k + j]), float(hi[k + j])) for j in range(n)))
            k += n
        return PlanCell(theta=(float(lo[0]), float(hi[0])), joints=tuple(joints),
                        region=MultiPolygon([plan_region(region)]))

    def certify(self, waypoints: np.ndarray, out_of_time: Callable[[], bool] = lambda: False,
                continued: bool = False, room: np.ndarray | None = None) -> CertifiedPath:
        """Cells covering the waypoints from the first to the last (see the
        module's docstring); stops, failed, when ``out_of_time``.
        ``continued``: the first waypoint is a junction with cells certified
        before, so the first cell must hold it REGION_CLEARANCE inside too.
        ``room`` (one per waypoint, m): a cell holds a waypoint only that far
        inside its region, where some cell from its first waypoint can (else
        that cell is grown without it): a cell that holds more waypoints has
        a longer box and a narrower region, and where the way is narrow the
        governor's speed shrinks with the clearance (docs/method.md,
        "Room in the cells").

        From waypoint i: of the widest pads that hold waypoints i and i + 1,
        the one whose cell holds the most waypoints, up to J (doubling and
        bisection, :meth:`_grow`); the next cell starts at the last
        waypoint up to J that lies REGION_CLEARANCE inside this cell's
        region (J itself at the goal), or, if that next cell cannot be made,
        at the ones before it (JUNCTION_RETRIES). On failure the cells so far
        are returned with ``failed_at``, a waypoint REGION_CLEARANCE inside
        the last of them (or the first waypoint): where to go on from."""
        self.tried = 0
        self._last_run = 1
        self._continued = continued
        self._room = None if room is None or not np.any(room > 0.0) else np.asarray(room, float)
        w = np.asarray(waypoints, float)
        last = len(w) - 1
        cells: list[PlanCell] = []
        firsts: list[int] = []   # each cell's first waypoint
        starts = [0]            # candidate first waypoints of the next cell, best first
        while True:
            if out_of_time():
                return CertifiedPath(tuple(cells), failed_at=starts[0], boxes_tried=self.tried)
            grown = next((g for i in starts[:JUNCTION_RETRIES]
                          if (g := self._grow(w, i)) is not None), None)
            if grown is None:
                return CertifiedPath(tuple(cells), failed_at=starts[0], boxes_tried=self.tried)
            i, J, cell = grown
            starts = self._junctions(w, i, J, cell)
            if not starts and J < last:
                # The waypoints it holds beyond its first all run along its
                # region's edge (the path hugs an obstacle, and the longer the
                # box the narrower its region): grow it again to a last
                # waypoint that keeps the junction's clearance.
                regrown = self._grow(w, i, end_clear=True)
                if regrown is not None:
                    i, J, cell = regrown
                    starts = self._junctions(w, i, J, cell)
            if not starts and J < last:   # no way on: go on from this cell's first
                return CertifiedPath(tuple(cells), failed_at=i, boxes_tried=self.tried)
            cells.append(cell)
            firsts.append(i)
            if J == last:
                return CertifiedPath(tuple(cells), boxes_tried=self.tried)

    def _junctions(self, w: np.ndarray, i: int, J: int, cell: PlanCell) -> list[int]:
        """The waypoints i < j <= J REGION_CLEARANCE inside the cell's region,
        last first: where the next cell may begin."""
        poly = cell.region.geoms[0]
        return [j for j in range(J, i, -1) if self.inside(poly, w[j])]

    def _grow(self, w: np.ndarray, i: int, end_clear: bool = False
              ) -> tuple[int, int, PlanCell] | None:
        """The cell from waypoint i holding the most waypoints, (i, J, cell):
        of the PAD_TRIES widest pads whose under region holds waypoints i and
        i + 1, the one that reaches furthest (a wide pad grows the
        over-approximation and may stop the cell early; the widest wins a
        tie), then the next PAD_TRIES if no cell can be made with those; the
        reach is found with the cheap test (box_may_hold and self-collision),
        the cell then made at it, or nearer where its region is not one
        piece. With a room asked (``certify``), first with it, then without."""
        for asked in ((self._room, None) if self._room is not None else (None,)):
            self._asked = asked
            grown = self._grow_with(w, i, end_clear)
            if grown is not None:
                return grown
        return None

    def _grow_with(self, w: np.ndarray, i: int, end_clear: bool
                   ) -> tuple[int, int, PlanCell] | None:
        """:meth:`_grow` for the room the cheap test asks now."""
        pads = list(PAD_LEVELS)
        while pads:
            reach: list[tuple[int, float]] = []
            last = len(w) - 1
            # PAD_TRIES pads; more while one may still reach the goal, close by
            # (its last steps may need a narrower pad than the way to it)
            while pads and (len(reach) < PAD_TRIES or last - max(reach)[0] <= GOAL_REACH):
                pad = pads.pop(0)
                # A narrower pad's boxes lie inside a wider one's: it reaches
                # at least as far (up to sampling), so its search starts there.
                known = max(reach)[0] if reach else None
                far = self._reach(w, i, pad, self._last_run, known, end_clear)
                if far is not None:
                    reach.append((far, pad))
                    if far == last:
                        break
            for far, pad in sorted(reach, key=lambda r: -r[0]):   # stable: widest first on ties
                while far > i:
                    cell = self.cell(w, i, far, pad)
                    if cell is not None:
                        self._last_run = far - i
                        return i, far, cell
                    far = i + (far - i) // 2
        return None

    def _holds(self, w: np.ndarray, i: int, j: int, pad: float,
               end_clear: bool = False) -> bool:
        """The cheap test: the box's under region holds the waypoints'
        positions, and the box is self-collision admissible (told, while
        the reach is searched, from boxes already seen where it can be: the
        joint box inside an admissible one, or round one that is not)."""
        self.tried += 1
        x = w[i:j + 1]
        lo, hi = self.box(x, pad)
        room = None if self._asked is None else self._asked[i:j + 1]
        if not self.geo.box_may_hold(lo, hi, x[:, :2], room):
            return False
        # A junction with the cell before must lie well inside this one too
        # (cell() asks it of the region; a little more here, for round-off).
        if (i > 0 or self._continued) and \
                not self.geo.box_keeps_clear(lo, hi, x[0, :2], REGION_CLEARANCE + 1e-6):
            return False
        # With end_clear the last waypoint must be a junction for the next cell.
        if end_clear and j < len(w) - 1 and \
                not self.geo.box_keeps_clear(lo, hi, x[-1, :2], REGION_CLEARANCE + 1e-6):
            return False
        q_lo, q_hi = lo[1:], hi[1:]
        if any(np.all(a <= q_lo) and np.all(q_hi <= b) for a, b in self._admissible):
            return True
        if any(np.all(q_lo <= a) and np.all(b <= q_hi) for a, b in self._inadmissible):
            return False
        ok = self.geo.self_collision_status(lo, hi, lo, hi) == ADMISSIBLE
        (self._admissible if ok else self._inadmissible).append((q_lo, q_hi))
        return ok

    def _reach(self, w: np.ndarray, i: int, pad: float, guess: int,
               known: int | None = None, end_clear: bool = False) -> int | None:
        """The furthest waypoint J whose box from i with this pad passes
        the cheap test, by doubling and bisection from i + ``guess`` (the
        previous cell's run: neighbouring cells tend to reach alike), or
        from ``known``, a waypoint taken to pass (a wider pad's reach);
        None when i + 1 fails. The cell is then made at J and checked in
        full (:meth:`cell`): a wrong guess here costs time, never safety."""
        last = len(w) - 1
        first = min(i + 1, last)
        self._admissible, self._inadmissible = [], []
        if known is not None and known >= first:
            good, bad = known, None
            guess = 2 * (known - i)
        elif not self._holds(w, i, first, pad, end_clear):
            return None
        else:
            good, bad = first, None
        probe = min(last, i + guess)
        if probe > good:
            if self._holds(w, i, probe, pad, end_clear):
                good = probe
            else:
                bad = probe
        while good < last and bad is None:       # doubling
            j = min(last, i + 2 * (good - i))
            if self._holds(w, i, j, pad, end_clear):
                good = j
            else:
                bad = j
        # bisection, to within an eighth of the reach (the next cell takes the rest)
        while bad is not None and bad - good > max(1, (good - i) // 8):
            j = (good + bad) // 2
            if self._holds(w, i, j, pad, end_clear):
                good = j
            else:
                bad = j
        return good


@dataclass(frozen=True)
class WitnessSchedule:
    """How witness searches are interleaved with the decomposition, by work,
    never by time. Attempt k (k = 0, 1, ...) uses seed k, a budget of
    ``first_iterations`` * 2**min(k, 5) polls of RRT-Connect's termination
    condition (about two an iteration; "iterations" below) and the clearance
    ``clearances[k % len]`` (lower clearances reach narrower passages but
    leave the cells less room, so they alternate). The witness goes first;
    each later attempt comes once the decomposition has made
    ``1 / iterations_per_slice`` slices per iteration granted to the earlier
    ones, a slice of a floor with n > ``obstacles_per_slice`` obstacles
    counting as n / obstacles_per_slice slices. A slice's classification
    costs about as much as 10 iterations, so the witness gets about two
    thirds of the work, the decomposition the rest; a proof pays the first
    attempt (docs/method.md, "Interleaving")."""

    first_iterations: int = 1000
    iterations_per_slice: float = 20.0
    obstacles_per_slice: float = 40.0   # beyond this many obstacles a slice counts as more work
    max_attempts: int = 8
    clearances: tuple[float, ...] = (0.05, 0.05, 0.015, 0.03, 0.008)   # attempt k: [k % 5]
    goal_samples: int = 6   # random goal joint vectors tried besides the start's and the middle
    room_cap: float = 0.05  # m: the most room a waypoint asks (PlannerConfig.witness_room)

    def budget(self, k: int) -> int:
        """Attempt k's budget of polls."""
        return self.first_iterations * 2 ** min(k, 5)


class WitnessSearch:
    """Witness paths (witness.py) certified into plans (Certifier)."""

    def __init__(self, geometry: CellGeometry, schedule: WitnessSchedule = WitnessSchedule(),
                 room: float = 0.0):
        """``room``: the share of each waypoint's clearance its cell must
        keep inside its region (PlannerConfig.witness_room)."""
        self.geo = geometry
        self.schedule = schedule
        self.room = room
        self.certifier = Certifier(geometry)
        s = geometry.scenario
        top = max(schedule.clearances)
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
        if s.goal_joints is not None:    # a whole goal configuration (start_margin.py)
            joint_choices = [np.array([v for qk in s.goal_joints for v in qk])]
        self.goals = [np.concatenate([s.goal_object, q]) for q in joint_choices]
        self.attempts = 0
        self.iterations = 0     # RRT-Connect iterations granted so far
        # A slice's work in units of a slice of a floor of at most
        # schedule.obstacles_per_slice obstacles (the whole 200-shelf MovingAI
        # floor: 5; a slice there took 0.6 s against 15 ms on the warehouse).
        self.slice_work = max(1.0, len(s.workspace.obstacles) / schedule.obstacles_per_slice)
        self.last: CertifiedPath | None = None
        self._prefix: tuple[PlanCell, ...] = ()   # cells certified by earlier attempts
        self._resume: np.ndarray | None = None    # the configuration they end at

    def due(self, slices_made: int) -> bool:
        """Whether the next attempt is due, the decomposition having made
        ``slices_made`` slices so far: once it has had as much work as the
        witness has had (so the witness goes first, and each then catches up
        with the other). A slice's work grows with the obstacles (its regions
        cost a convex sum per obstacle and part), an iteration's hardly."""
        return slices_made * self.slice_work * self.schedule.iterations_per_slice \
            >= self.iterations

    def attempt(self, out_of_time: Callable[[], bool] = lambda: False
                ) -> tuple[PlanCell, ...] | None:
        """The next attempt: a witness path and its cells, or None (also when
        ``out_of_time`` says so: the planner's wall-clock limit, if any).

        Where the last attempt's certification stopped part way, this one
        goes on from there (from a waypoint well inside the last cell it
        certified, whose cells it keeps); a continuation that certifies
        nothing new gives them up, and the next attempt begins afresh."""
        k = self.attempts
        self.attempts += 1
        sch = self.schedule
        budget = sch.budget(k)
        self.iterations += budget
        config = WitnessConfig(seed=k, max_iterations=budget,
                               clearance=sch.clearances[k % len(sch.clearances)])
        witness = Witness(self.checker, self.weights, self.geo.free.bounds, config)
        origin = self.start if self._resume is None else self._resume
        continued = self._resume is not None
        start = self.clear_of_obstacles(origin, config.clearance)
        ends = [(g, self.clear_of_obstacles(g, config.clearance)) for g in self.goals]
        path = witness.search(start, [e for _, e in ends], out_of_time)
        self._resume, prefix, self._prefix = None, self._prefix, ()
        if path is None:
            self.last = None
            return None
        # From the real end points to the cleared ones and back, by translations.
        goal, cleared = next((g, e) for g, e in ends if _same(e, path[-1]))
        path = ([origin] if start is not origin else []) + list(path) + \
            ([goal] if cleared is not goal else [])
        waypoints = witness.waypoints(path)
        room = None
        if self.room > 0.0:
            own = np.maximum(self.checker.clearances_of(waypoints), 0.0)
            room = self.room * np.minimum(own, sch.room_cap)
        self.last = self.certifier.certify(waypoints, out_of_time, continued, room)
        cells = prefix + self.last.cells
        if self.last.failed_at is None:
            return cells
        if self.last.cells:
            self._prefix, self._resume = cells, waypoints[self.last.failed_at]
        return None

    def clear_of_obstacles(self, x: np.ndarray, clearance: float) -> np.ndarray:
        """x moved by a pure translation (at most APPROACH_STEPS[-1] m, along a
        free straight line) to where the footprint keeps ``clearance``, or
        as close to that as possible; x itself when it keeps it already or
        is not free. A start or goal close to an obstacle is then left and
        reached at its own orientation and joints, which a cell with narrow
        intervals round them holds (its region is wide away from the
        obstacle), where a motion that turned while it approached would
        need room the obstacle does not leave."""
        have = self.checker.clearance_of(x)
        if have < 0.0 or have >= clearance:
            return x
        best, best_c = x, have
        angles = 2.0 * np.pi * np.arange(APPROACH_DIRECTIONS) / APPROACH_DIRECTIONS
        directions = np.column_stack([np.cos(angles), np.sin(angles)])
        for d in APPROACH_STEPS:
            ys = np.repeat(x[None, :], len(angles), axis=0)
            ys[:, :2] += d * directions
            for y, c in zip(ys, self.checker.clearances_of(ys)):
                if c <= best_c:
                    continue
                t = np.linspace(0.0, 1.0, int(np.ceil(d / 0.01)) + 1)[:, None]
                if self.checker.valid(x + t * (y - x), 0.0).all():
                    best, best_c = y, c
            if best_c >= clearance:
                break
        return best
