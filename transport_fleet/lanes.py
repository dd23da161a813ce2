"""A team's plan cut into lanes, so that what it reserves is local.

A cell's swept area (reservation.swept_area) covers its whole region grown
by the team's footprint: a plan across an open room is often one cell, and
its area is the room, so a second team could never move while the first
holds it. Any part of a cell's region is a cell too (with the same box:
every configuration of it is one of the cell's, so it is free), so each
cell whose leg of the way (start or transition point to transition point
or goal, plan.transition_way) is straight inside its region is cut along
that leg into pieces at most LANE_LENGTH long: the region within
LANE_HALF_WIDTH of the piece, extended by LANE_OVERLAP at each end so
that consecutive pieces share area. The governor's speed is bounded by the
room only below its free clearance (0.17 m with the shipped gains), far
below LANE_HALF_WIDTH, so lanes do not slow a team. A cell whose leg is
not straight, or short, is kept whole.

Pure: shapely and numpy; no rclpy.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Point

from transport_common.plan import CellPlan, PlanCell, largest_polygon, transition_way
from transport_common.way_room import leg_profile

LANE_LENGTH = 2.0       # m of the way a lane holds at most
LANE_HALF_WIDTH = 0.5   # m each side of the way
LANE_OVERLAP = 0.5      # m by which consecutive lanes overlap along the way


def lanes_of(cell: PlanCell, a, b) -> list[PlanCell]:
    """``cell`` cut along its straight leg from ``a`` to ``b`` (x, y), or
    ``[cell]`` where the leg is short or leaves the region."""
    a2, b2 = np.asarray(a[:2], float), np.asarray(b[:2], float)
    length = float(np.hypot(*(b2 - a2)))
    pieces = int(np.ceil(length / LANE_LENGTH))
    if pieces <= 1:
        return [cell]
    _, _, room = leg_profile(cell.region, a, b)
    if room[1:-1].min(initial=1.0) <= 0.0:
        return [cell]
    region = largest_polygon(cell.region)
    u = (b2 - a2) / length
    out = []
    for k in range(pieces):
        s0 = max(0.0, k * length / pieces - LANE_OVERLAP)
        s1 = min(length, (k + 1) * length / pieces + LANE_OVERLAP)
        p0, p1 = a2 + s0 * u, a2 + s1 * u
        lane = region.intersection(LineString([p0, p1]).buffer(LANE_HALF_WIDTH))
        piece = next((q for q in getattr(lane, 'geoms', [lane])
                      if q.geom_type == 'Polygon' and q.covers(Point(p0))
                      and q.covers(Point(p1))), None)
        if piece is None:
            return [cell]
        out.append(replace(cell, region=MultiPolygon([shapely.normalize(piece)])))
    return out


def lane_plan(plan: CellPlan, start, goal) -> CellPlan:
    """``plan`` (found) with every long straight leg's cell cut into lanes;
    ``start`` and ``goal`` the object's poses (x, y, ...)."""
    if not plan.cells:
        return plan
    points, _ = transition_way(plan.cells, start, goal)
    way = [tuple(start[:2])] + [tuple(p) for p in points] + [tuple(goal[:2])]
    cells: list[PlanCell] = []
    for k, cell in enumerate(plan.cells):
        cells.extend(lanes_of(cell, way[k], way[k + 1]))
    return replace(plan, cells=tuple(cells), stats=replace(plan.stats, cells=len(cells)))
