"""A route through the middle of a cell's region (docs/method.md, "Middle
route"; beyond the paper).

The governor's speed is bounded by its clearance (ΔE >= 0 keeps the object in
the ball of radius d(p_G, ∂F) about p_G), and Eq. 13's straight line in the
disk runs wherever the harmonic map sends it, often a few centimetres from
the region's edge. This module finds, once per cell when the plan arrives, a
way to the cell's target that keeps to the middle of the region, over a grid
of the region, from two paths of least cost, d the clearance, c the cap:

* the middle way, a step ds costing ds / min(d, c): through the middle of
  ways up to 2 c wide, c from the edges of wider ones;
* the fastest way, ds c_v / min(d, c_v), c_v = min(c, the clearance past
  which ΔE no longer holds the governor below its speed cap): about the
  governor's time.

The route is the middle way unless that is more than DETOUR_LIMIT times as
long as the fastest, then the fastest: 1 / min(d, c) alone once took a map's
object round a 27 m detour of a 9 m way through a wider aisle.

A Dijkstra from the target for each gives every node its ways there, so
the route from wherever the object begins the cell is read off at once (the
control loop never searches). The route is a polyline in the world frame whose every
segment lies in the region; the governor follows it (governor.py) by heading
for a point on it a little ahead of the route's point nearest the governor
(``MiddleRoute.aim``), never further ahead than half that point's clearance,
so the governor's heading stays inside the ball about that point that lies
in the region, even through ways a few centimetres wide.

Units: m, world frame.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
import shapely
from shapely.geometry import LineString, Point, Polygon

from transport_common.grid_graph import grid_edges, node_clearance

GRID_NODES = 40_000    # a region's grid has about this many nodes at most (work, not time)
# ... unless the way from the planned entry needs a finer one (a neck narrower
# than the spacing: a dock's region reaching into an aisle): the spacing is then
# halved, up to this many nodes.
FINE_GRID_NODES = 1_000_000
MIN_SPACING = 0.02     # m: the grid's finest spacing
PULL_KEEP = 0.9        # a straightened segment keeps this share of the path's clearance
DETOUR_LIMIT = 2.0     # the middle way, unless longer than this times the fastest
LOOKAHEAD_SHARE = 0.5  # the aim is at most this share of the nearest route point's clearance ahead
MIN_LOOKAHEAD = 0.005  # m: but at least this far (a route point on the edge still leads on)


@dataclass
class MiddleRoute:
    """One way to the target: a polyline from where the object began the
    cell (``points[0]``) to the target (``points[-1]``), m, world frame."""

    points: np.ndarray            # (n, 2) m
    boundary: shapely.Geometry    # the region's boundary, prepared
    along: np.ndarray = field(init=False)   # (n,) m: the way from points[0] to each point

    def __post_init__(self):
        steps = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        self.along = np.concatenate([[0.0], np.cumsum(steps)])

    @property
    def length(self) -> float:
        return float(self.along[-1])

    def nearest(self, p: np.ndarray) -> float:
        """How far along the route (m) its point nearest ``p`` is; the latest
        of equally near ones (a shared vertex counts for the segment after it)."""
        a, b = self.points[:-1], self.points[1:]
        ab = b - a
        sq = np.maximum(np.sum(ab * ab, axis=1), 1e-24)
        t = np.clip(np.sum((p - a) * ab, axis=1) / sq, 0.0, 1.0)
        gaps = np.sum((a + t[:, None] * ab - p) ** 2, axis=1)
        k = len(gaps) - 1 - int(np.argmin(gaps[::-1]))
        return float(self.along[k] + t[k] * np.sqrt(sq[k]))

    def at(self, s: float) -> np.ndarray:
        """The route's point ``s`` m along it (clipped to its ends)."""
        s = min(max(s, 0.0), self.length)
        k = min(int(np.searchsorted(self.along, s, side='right')) - 1, len(self.points) - 2)
        span = self.along[k + 1] - self.along[k]
        t = 0.0 if span <= 0.0 else (s - self.along[k]) / span
        return self.points[k] + t * (self.points[k + 1] - self.points[k])

    def aim(self, p: np.ndarray) -> tuple[np.ndarray, float]:
        """Where a governor at ``p`` heads (m) and the way left from there to
        the target along the route (m): LOOKAHEAD_SHARE of the nearest route
        point's clearance ahead of it (MIN_LOOKAHEAD at least). The aim lies
        in the ball about that point inside the region, so heading for it
        from near the route never cuts a corner out of the region."""
        if len(self.points) < 2:
            return self.points[-1], 0.0
        s = self.nearest(np.asarray(p, float))
        clearance = float(self.boundary.distance(Point(self.at(s))))
        ahead = min(s + max(LOOKAHEAD_SHARE * clearance, MIN_LOOKAHEAD), self.length)
        return self.at(ahead), self.length - ahead


@dataclass
class MiddleRoutes:
    """Every grid node's way to one target through the middle of a region."""

    region: Polygon
    target: np.ndarray            # (2,) m
    origin: np.ndarray            # (2,) m: the node (0, 0)
    spacing: float                # m
    node_of: np.ndarray           # (rows, cols) int: a node's index, -1 outside the region
    nodes: np.ndarray             # (n, 2) m: the nodes' positions
    middle: np.ndarray            # (n,) int: the next node of the middle way, -9999 at the target
    fastest: np.ndarray           # (n,) int: the same for the fastest way
    target_node: int
    kept: np.ndarray              # (n,) m: min(clearance, cap) at each node
    kept_fastest: np.ndarray      # (n,) m: min(clearance, c_v)
    boundary: shapely.Geometry = field(init=False)   # prepared once: route() runs at a cell's start

    def __post_init__(self):
        self.boundary = self.region.boundary
        shapely.prepare(self.boundary)

    @classmethod
    def build(cls, region: Polygon, target, cap: float,
              free_clearance: float = float('inf'), entry=None) -> MiddleRoutes | None:
        """The ways to ``target`` (m) in ``region``, as the module says
        (``cap`` c, m; ``free_clearance``, m: where the governor reaches its
        speed cap); None where the grid holds no node near the target. With
        the planned ``entry`` (m), a grid fine enough for a way from there
        (the spacing halved while there is none, up to FINE_GRID_NODES)."""
        spacing = max(MIN_SPACING, float(np.sqrt(region.area / GRID_NODES)))
        while True:
            routes = cls._build(region, target, cap, free_clearance, spacing)
            finer = max(MIN_SPACING, 0.5 * spacing)
            if entry is None or (routes is not None and routes.route(entry) is not None) \
                    or finer >= spacing or region.area / finer ** 2 > FINE_GRID_NODES:
                return routes
            spacing = finer

    @classmethod
    def _build(cls, region: Polygon, target, cap: float, free_clearance: float,
               spacing: float) -> MiddleRoutes | None:
        """The ways on a grid of ``spacing`` m."""
        minx, miny, maxx, maxy = region.bounds
        xs = np.arange(minx + 0.5 * spacing, maxx, spacing)
        ys = np.arange(miny + 0.5 * spacing, maxy, spacing)
        if len(xs) == 0 or len(ys) == 0:
            return None
        gx, gy = np.meshgrid(xs, ys)             # (rows, cols): row = y, column = x
        inside = shapely.contains_xy(region, gx, gy)
        if not inside.any():
            return None
        node_of = np.full(inside.shape, -1, dtype=np.int64)
        node_of[inside] = np.arange(int(inside.sum()))
        nodes = np.column_stack([gx[inside], gy[inside]])
        clearance = node_clearance(inside, spacing)
        kept = np.minimum(clearance, cap)         # what the middle way tries to keep, m
        c_v = min(cap, free_clearance)
        kept_fastest = np.minimum(clearance, c_v)
        u, v, steps = grid_edges(node_of)
        length = spacing * steps
        target = np.asarray(target, float)
        target_node = int(np.argmin(np.sum((nodes - target) ** 2, axis=1)))

        def ways(per_metre: np.ndarray) -> np.ndarray:
            """Each node's next node on its way of least cost to the target."""
            weights = 0.5 * length * (per_metre[u] + per_metre[v])
            graph = scipy.sparse.csr_matrix((weights, (u, v)), shape=(len(nodes), len(nodes)))
            return scipy.sparse.csgraph.dijkstra(graph, directed=False, indices=target_node,
                                                 return_predecessors=True)[1]

        return cls(region, target, np.array([xs[0], ys[0]]), spacing, node_of, nodes,
                   ways(1.0 / kept), ways(c_v / kept_fastest), target_node, kept, kept_fastest)

    def _nearest_node(self, point: np.ndarray) -> int | None:
        """The grid node nearest ``point`` that has a way to the target."""
        col, row = np.rint((point - self.origin) / self.spacing).astype(int)
        r0, r1 = max(0, row - 2), min(self.node_of.shape[0], row + 3)
        c0, c1 = max(0, col - 2), min(self.node_of.shape[1], col + 3)
        block = self.node_of[r0:r1, c0:c1].ravel()
        inside = block[block >= 0]
        near = inside[(self.middle[inside] >= 0) | (inside == self.target_node)]
        if len(near) == 0:
            return None
        return int(near[np.argmin(np.sum((self.nodes[near] - point) ** 2, axis=1))])

    def _chain(self, node: int, predecessor: np.ndarray) -> list[int]:
        """The nodes from ``node`` to the target along ``predecessor``."""
        chain = [node]
        while node != self.target_node:
            node = int(predecessor[node])
            chain.append(node)
        return chain

    def _length(self, chain: list[int]) -> float:
        return float(np.sum(np.linalg.norm(np.diff(self.nodes[chain], axis=0), axis=1)))

    def route(self, entry) -> MiddleRoute | None:
        """The way from ``entry`` (m) to the target, every segment in the
        region: the middle way, or the fastest where the middle one is more
        than DETOUR_LIMIT times as long; None where the grid gives no way (a
        passage narrower than its spacing) or a segment would leave the region."""
        entry = np.asarray(entry, float)
        node = self._nearest_node(entry)
        if node is None:
            return None
        chain, kept_at = self._chain(node, self.middle), self.kept
        fastest = self._chain(node, self.fastest)
        if self._length(chain) > DETOUR_LIMIT * self._length(fastest):
            chain, kept_at = fastest, self.kept_fastest
        path = [entry] + [self.nodes[k] for k in chain[:-1]] + [self.target]
        kept = [self._clearance(entry)] + [float(kept_at[k]) for k in chain[:-1]] + \
            [self._clearance(self.target)]
        route = self._pulled(path, kept)
        if route is None:
            return None
        return MiddleRoute(np.array(route, dtype=float), self.boundary)

    def _clearance(self, point: np.ndarray) -> float:
        return float(self.boundary.distance(Point(point)))

    def _straight(self, path: list[np.ndarray], kept: list[float], i: int, j: int) -> bool:
        """The segment from vertex i to j lies in the region and keeps, at every
        point (sampled a grid spacing apart), PULL_KEEP of what the path kept
        at the vertex as far along (by index) as that point is along the segment."""
        segment = LineString([path[i], path[j]])
        if not self.region.covers(segment):
            return False
        n = max(2, int(np.ceil(segment.length / self.spacing)) + 1)
        t = np.linspace(0.0, 1.0, n)[1:-1]
        points = shapely.points(np.outer(1.0 - t, path[i]) + np.outer(t, path[j]))
        have = shapely.distance(self.boundary, points)
        need = PULL_KEEP * np.asarray(kept)[np.rint(i + t * (j - i)).astype(int)]
        return bool(np.all(have >= need))

    def _pulled(self, path: list[np.ndarray], kept: list[float]) -> list[np.ndarray] | None:
        """The grid path straightened: from each kept vertex, straight to the
        furthest later one whose segment keeps, all along, PULL_KEEP of what
        the path kept there (``kept``: min(clearance, cap) at each vertex), so
        the grid's 45-degree staircase becomes straight lines without coming
        nearer the edge than the path itself. None: a grid step leaves the
        region (a corner cut between two nodes)."""
        out, i, last = [path[0]], 0, len(path) - 1
        while i < last:
            if not self.region.covers(LineString([path[i], path[i + 1]])):
                return None
            j, step = i + 1, 1
            # Exponential then binary search for the furthest straight reach.
            while j + step <= last and self._straight(path, kept, i, j + step):
                j += step
                step *= 2
            while step > 1:
                step //= 2
                if j + step <= last and self._straight(path, kept, i, j + step):
                    j += step
            out.append(path[j])
            i = j
        return out
