"""A found plan's cells split in orientation where that widens their regions,
or the room the object has along its way through them (beyond the paper;
docs/method.md, "Orientation splits").

A cell's region is where the object may be for *every* configuration of the
cell, so a wide orientation interval sweeps a long object's footprint over
all of it and narrows the region everywhere: a held-out MovingAI warehouse's
last cell, θ in [-0.108, 0.486] rad, left the 1.2 m object 6.6 cm (median)
on its 87 m way along the aisles, where the governor's ΔE >= 0 holds it to
about 5.8 d, 0.3 m/s. The same cell with half the interval has a region as
large or larger (an under-approximation over a smaller box holds the
positions the larger box's holds; the cell's own region is kept in it), and
the object can cross the aisles in the half that holds its heading. A cell
from a dock into an aisle is wide on average (the dock) and a sliver along
the object's leg in the aisle: there the room along the way
(transport_common/way_room.py) is what a split is judged by.

Each half is certified as every cell is, by its own under region
(CellGeometry.under_region, Eq. 8) and self-collision status, and keeps its
cell's region (safe for it: its configurations are the cell's), so every
configuration of the plan stays free; the halves overlap by a quarter of
the interval in orientation (at least the planner's slice overlap), and a
split is kept only where every link of the chain still overlaps in
orientation and in region, the start and the goal still lie in the first
and the last cell (checked, not assumed), and the robots' way through the
chain still keeps to the regions. The work is bounded by the number of
splits made (``PlannerConfig.orientation_splits``), not by time: the same
plan everywhere."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import MultiPolygon

from transport_common.plan import (
    PlanCell,
    cell_overlap,
    interval_overlap,
    largest_polygon,
    transition_way,
)
from transport_common.scenario import Scenario
from transport_common.way_room import (
    WayRoom,
    bottleneck_room,
    crawl_seconds,
    leg_profile,
    leg_room,
)
from transport_planner.cell_geometry import ADMISSIBLE, CellGeometry, plan_region, region_width
from transport_planner.freespace import polygons_of

# A split is kept only where a half kept has a region this much wider (2 area
# / perimeter, cell_geometry.region_width) than the cell's, or leaves the
# object this much more room along its way (way_room.py): each cell added is
# one more transition for the team, about a second of settling.
WIDENING = 1.25
HALF_OVERLAP = 0.25   # of a cell's orientation interval, the two halves' overlap
# The room along the way (along a straight leg, or of the roomiest way round
# where the leg leaves the region) is judged where it is below ROOM_ENOUGH
# (m; the governor's free clearance is 0.17 m with the shipped gains), and a
# split for it must gain at least ROOM_GAIN (m) as well as WIDENING times.
ROOM_ENOUGH = 0.2
ROOM_GAIN = 0.02
# Legs this long (m) are judged by their room; a shorter one only where the
# governor would lose CRAWL_COST s on it at least (crawl_seconds, with the
# shipped gains' free clearance ROOM_FREE m and speed cap ROOM_SPEED m/s):
# along most short legs it loses less than the second or so of settling a
# split adds (the shipped warehouse's thin legs, 0.2-1 m, at most 1.3 s:
# split, 26 -> 29 cells, 18.85 -> 20.94 s to the goal in closed loop), but
# a held-out hairpin's 1.4 m leg round a shelf's end with 6 mm of room took
# 25.7 s.
ROOM_LEG = 2.0
CRAWL_COST = 3.0
ROOM_FREE = 0.17
ROOM_SPEED = 1.0
WINDOW_PAD = 0.5   # m beyond the system's radius: a half's region is exact this far in


@dataclass(frozen=True)
class SplitConfig:
    """``splits``: how many splits at most (0: none); ``overlap``: how far
    the two halves overlap in orientation at least (rad; HALF_OVERLAP of the
    interval where that is more); ``min_region_overlap``: the
    area (m²) consecutive cells' regions must share."""

    splits: int
    overlap: float
    min_region_overlap: float


def _box(cell: PlanCell) -> tuple[np.ndarray, np.ndarray]:
    """The cell's box as the planner's parameter vectors (θ, then every joint)."""
    lo = [cell.theta[0]] + [a for box in cell.joints for a, _ in box]
    hi = [cell.theta[1]] + [b for box in cell.joints for _, b in box]
    return np.array(lo, float), np.array(hi, float)


def _half(geo: CellGeometry, cell: PlanCell, theta: tuple[float, float]) -> PlanCell | None:
    """``cell`` over the orientations ``theta`` only. Its region is the
    component of its own under region that holds the cell's region,
    within the cell's region's bounding box (a witness cell's region is
    computed in a window round its waypoints: the half's must not be wider
    only for being computed over the whole floor), united with the cell's
    region: every configuration of the half is one of the cell's, so the
    cell's region is safe for it too, and the union keeps
    every overlap of the chain at least as large as it was (the half's own
    under region alone may fall a few millimetres short of the cell's at an
    edge, where the over-approximations are sampled differently). None if
    it has no such component or the box is not self-collision admissible."""
    lo, hi = _box(cell)
    lo[0], hi[0] = theta
    if geo.self_collision_status(lo, hi, lo, hi) != ADMISSIBLE:
        return None
    old = largest_polygon(cell.region)
    frame = shapely.box(*old.bounds)
    # Computed in a window round that box, exact inside it: on a 318 x 122 m
    # floor the whole floor's region of a half cost about a second.
    reach = geo.system_radius + WINDOW_PAD
    minx, miny, maxx, maxy = old.bounds
    window = (minx - reach, miny - reach, maxx + reach, maxy + reach)
    # The cell's region lies in one component of the half's (a smaller box's
    # under region holds the larger's): the pieces of it inside the box are
    # those that share area with the cell's region.
    shared = [p for p in polygons_of(geo.under_region_within(lo, hi, window).intersection(frame))
              if p.intersection(old).area > 0.0]
    if not shared:
        return None
    own = shapely.union_all(shared)
    region = largest_polygon(own.union(old))
    return PlanCell(theta=theta, joints=cell.joints, region=MultiPolygon([plan_region(region)]))


def _holds(cell: PlanCell, pose) -> bool:
    """Whether the object pose (x, y, θ) lies in the cell (the project's one
    membership rule, PlanCell.contains_states; the joints are the cell's own)."""
    return bool(cell.contains_states([pose[:3]], {})[0])


def _joined(a: PlanCell, b: PlanCell, min_area: float) -> bool:
    """Whether consecutive cells overlap in orientation and in region."""
    return interval_overlap(a.theta, b.theta, periodic=True) > 0.0 and \
        cell_overlap(a, b).area >= min_area


def _chain_holds(seq: list[PlanCell], before: PlanCell | None, after: PlanCell | None,
                 start, goal, min_area: float) -> bool:
    """Whether ``seq`` can replace a cell between ``before`` and ``after``
    (None: ``seq`` begins at the start pose, or ends at the goal pose)."""
    if before is None and not _holds(seq[0], start):
        return False
    if after is None and not _holds(seq[-1], goal):
        return False
    links = list(zip(seq, seq[1:]))
    if before is not None:
        links.append((before, seq[0]))
    if after is not None:
        links.append((seq[-1], after))
    return all(_joined(a, b, min_area) for a, b in links)


def _room_along(seq: list[PlanCell], leg: tuple, straight: bool) -> float:
    """The least room (m) along the cell's ``leg`` (a, b) when the object may
    be in any cell of ``seq``: along the straight leg, the largest of their
    rooms at each point; round it (not ``straight``), the roomiest way
    through the union of their regions (way_room.bottleneck_room)."""
    if not straight:
        union = shapely.union_all([largest_polygon(c.region) for c in seq])
        return bottleneck_room(union, *leg)
    return float(np.max([leg_profile(c.region, *leg)[2] for c in seq], axis=0).min())


def _roomier(seq: list[PlanCell], leg: tuple | None, own: WayRoom | None) -> bool:
    """Whether ``seq`` leaves the object more room along the cell's ``leg``
    than the cell does (``own``; None: not judged, _judged_room): WIDENING
    times and ROOM_GAIN more, where it is below ROOM_ENOUGH."""
    if leg is None or own is None or own.least >= ROOM_ENOUGH:
        return False
    return _room_along(seq, leg, own.straight) >= max(WIDENING * own.least,
                                                      own.least + ROOM_GAIN)


def _judged_room(cell: PlanCell, leg: tuple) -> WayRoom | None:
    """The room along ``leg`` where a split is judged by it (ROOM_LEG,
    CRAWL_COST), else None. Measured only there: the way round costs a
    dozen erosions of the region."""
    if np.hypot(leg[1][0] - leg[0][0], leg[1][1] - leg[0][1]) >= ROOM_LEG or \
            crawl_seconds(cell.region, leg[0], leg[1], ROOM_FREE, ROOM_SPEED) >= CRAWL_COST:
        return leg_room(cell.region, leg[0], leg[1])
    return None


def widened(geo: CellGeometry, cells: list[PlanCell], k: int, start, goal,
            config: SplitConfig, way: list | None = None) -> list[PlanCell] | None:
    """What replaces cell ``k``: one half of its orientation interval, or
    both in the order the chain needs, where a half kept has a region
    WIDENING times wider than the cell's, or (with ``way``, the object's way
    through the chain: the start, the transition points, the goal) where the
    halves leave the object more room along the cell's leg (_roomier);
    None where no split helps or holds."""
    cell = cells[k]
    lo, hi = cell.theta
    if hi - lo <= 2.0 * config.overlap:
        return None
    mid = 0.5 * (lo + hi)
    # The halves overlap by a quarter of the interval: the team settles its
    # orientation into the overlap before it switches, and the slice overlap
    # alone (50 mrad) cost the MovingAI map's first cell 1.3 s.
    overlap = max(config.overlap, HALF_OVERLAP * (hi - lo))
    lower = _half(geo, cell, (lo, mid + 0.5 * overlap))
    upper = _half(geo, cell, (mid - 0.5 * overlap, hi))
    if lower is None or upper is None:
        return None
    wide = WIDENING * region_width(largest_polygon(cell.region))
    leg = (way[k], way[k + 1]) if way is not None else None
    own = None if leg is None else _judged_room(cell, leg)
    before = cells[k - 1] if k > 0 else None
    after = cells[k + 1] if k + 1 < len(cells) else None
    for seq in ([lower], [upper], [lower, upper], [upper, lower]):
        helps = max(region_width(largest_polygon(h.region)) for h in seq) >= wide or \
            _roomier(seq, leg, own)
        if helps and _chain_holds(seq, before, after, start, goal, config.min_region_overlap):
            return seq
    return None


def split_orientations(geo: CellGeometry, scenario: Scenario, cells: tuple[PlanCell, ...],
                       config: SplitConfig) -> tuple[PlanCell, ...]:
    """``cells`` (a found plan's, from the start pose to the goal pose) with
    up to ``config.splits`` cells split in orientation, in passes along the
    chain; a half may be split again. A pass is made again while the last
    one split a cell: the transition points are pulled along the whole
    chain, so a split moves the legs of the cells before it too, and a leg
    that had room may have none now (a held-out dock-to-aisle layout's
    27 m leg fell from 0.26 m to 1.6 cm once a later cell was split)."""
    if config.splits <= 0:
        return cells
    out, made = list(cells), 0
    start, goal = scenario.start_object, scenario.goal_object
    points, way_kept = transition_way(out, start, goal)
    split_in_pass = True
    while split_in_pass and made < config.splits:
        split_in_pass, k = False, 0
        while k < len(out) and made < config.splits:
            way = [tuple(start[:2])] + [tuple(p) for p in points] + [tuple(goal[:2])]
            seq = widened(geo, out, k, start, goal, config, way)
            if seq is None:
                k += 1
                continue
            trial = out[:k] + seq + out[k + 1:]
            # The robots' way through the chain must still keep to the regions if
            # it did: larger regions change the geodesic grid's spacing, and a
            # passage as narrow as it can lose its nodes (docs/method.md).
            trial_way = transition_way(trial, start, goal)
            if way_kept and not trial_way[1]:
                k += 1
                continue
            out, points = trial, trial_way[0]
            made += 1
            split_in_pass = True
    return tuple(out)
