"""A team's plan cut into lanes, so that what it reserves is local.

A cell's swept area (reservation.swept_area) covers its whole region grown
by the team's footprint: a plan across an open room is often one cell, and
its area is the room, so a second team could never move while the first
holds it. Any part of a cell's region is a cell too (with the same box:
every configuration of it is one of the cell's, so it is free), so each
cell is cut along its leg of the way (start or transition point to
transition point or goal, plan.transition_way) into pieces at most
LANE_LENGTH long: the region within LANE_HALF_WIDTH of the piece,
extended by LANE_OVERLAP at each end so
that consecutive pieces share area; where the straight leg leaves the
region (it bends round a shelf's end), along the shortest way round inside
the region instead. The governor's speed is bounded by the room only below
its free clearance (0.17 m with the shipped gains), far below
LANE_HALF_WIDTH, so lanes do not slow a team. A cell whose way is short is
kept whole.

Pure: shapely, numpy and scipy; no rclpy.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import shapely
import shapely.ops
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import LineString, MultiPolygon, Point
from shapely.ops import substring

from transport_common.plan import CellPlan, PlanCell, largest_polygon, transition_way
from transport_common.way_room import leg_profile

LANE_LENGTH = 2.0       # m of the way a lane holds at most
LANE_HALF_WIDTH = 0.5   # m each side of the way
LANE_OVERLAP = 0.5      # m by which consecutive lanes overlap along the way
WAY_CLEARANCES = (0.4, 0.2, 0.1, 0.0)   # m from the region's edge a way round keeps, tried in turn


def lanes_of(cell: PlanCell, a, b) -> list[PlanCell]:
    """``cell`` cut along its way from ``a`` to ``b`` (x, y): the straight leg
    where it stays in the region, else the shortest way round inside it
    (:func:`way_round`); ``[cell]`` where that way is short or not found."""
    region = largest_polygon(cell.region)
    a2, b2 = np.asarray(a[:2], float), np.asarray(b[:2], float)
    _, _, room = leg_profile(region, a2, b2)
    way = LineString([a2, b2]) if room[1:-1].min(initial=1.0) > 0.0 else _way_clear(region, a2, b2)
    if way is None or way.length <= LANE_LENGTH:
        return [cell]
    pieces = int(np.ceil(way.length / LANE_LENGTH))
    out = []
    for k in range(pieces):
        s0 = max(0.0, k * way.length / pieces - LANE_OVERLAP)
        s1 = min(way.length, (k + 1) * way.length / pieces + LANE_OVERLAP)
        stretch = substring(way, s0, s1)
        ends = shapely.points([stretch.coords[0], stretch.coords[-1]])
        lane = region.intersection(stretch.buffer(LANE_HALF_WIDTH))
        # (the way round runs along the region's edge: its points lie on it to
        # the rounding, so "covers" is asked with a tolerance)
        piece = next((q for q in getattr(lane, 'geoms', [lane])
                      if q.geom_type == 'Polygon' and shapely.distance(q, ends).max() < 1e-9),
                     None)
        if piece is None:
            return [cell]
        out.append(replace(cell, region=MultiPolygon([shapely.normalize(piece)])))
    return out


def _way_clear(region, a: np.ndarray, b: np.ndarray) -> LineString | None:
    """The way round kept WAY_CLEARANCE (or as much of it as joins the ends)
    from the region's edge, so that no lane pinches at a corner the bare
    shortest way grazes (the governor's speed falls with the room there):
    the shortest way in the region eroded, from each end straight to it."""
    for clearance in WAY_CLEARANCES:
        eroded = region.buffer(-clearance) if clearance > 0.0 else region
        for piece in getattr(eroded, 'geoms', [eroded]):
            if piece.is_empty or piece.geom_type != 'Polygon':
                continue
            ea, eb = (np.asarray(shapely.ops.nearest_points(piece, Point(p))[0].coords[0])
                      for p in (a, b))
            if not (region.covers(LineString([a, ea])) and region.covers(LineString([eb, b]))):
                continue
            middle = way_round(piece, ea, eb)
            if middle is not None:
                return LineString([a, *middle.coords, b])
    return None


def way_round(region, a: np.ndarray, b: np.ndarray) -> LineString | None:
    """The shortest way from ``a`` to ``b`` inside ``region`` (a polygon): a
    shortest path bends only at the region's vertices, so it is the
    shortest path over the graph of the region's vertices and the two ends
    joined where the segment between them lies in the region (Dijkstra,
    scipy). None where the ends are not joined."""
    rings = [region.exterior, *region.interiors]
    corners = np.concatenate([np.asarray(r.coords)[:-1] for r in rings])
    nodes = np.vstack([a, b, corners])
    i, j = np.triu_indices(len(nodes), 1)
    segments = shapely.linestrings(np.stack([nodes[i], nodes[j]], axis=1))
    shapely.prepare(region)
    inside = shapely.covers(region, segments)
    lengths = np.hypot(*(nodes[i] - nodes[j]).T)
    n = len(nodes)
    graph = csr_matrix((lengths[inside] + 1e-12, (i[inside], j[inside])), shape=(n, n))
    dist, before = dijkstra(graph, directed=False, indices=0, return_predecessors=True)
    if not np.isfinite(dist[1]):
        return None
    path, k = [1], 1
    while k != 0:
        k = int(before[k])
        path.append(k)
    return LineString(nodes[path[::-1]])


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
