"""Free-space approximations by Minkowski difference (paper Eqs. 8-9).

``W ⊖ B = {p | p + B ⊆ W}``: the object positions at which a footprint B
(placed with the object at the origin) fits in the free workspace W.

* ``W̲_S = W ⊖ N̄(S)``: positions safe for every configuration of slice S
  (from the over-approximated footprint), the under-approximation cells;
* ``W̄_S = W ⊖ N̲(S)``: positions that may be safe for some configuration
  (from the under-approximated footprint), the over-approximation cells.

Since ``W ⊖ (A ∪ B) = (W ⊖ A) ∩ (W ⊖ B)``, each is the intersection over the
footprint's convex parts. For a convex part B and any point b of B, p + B is
connected, so p + B ⊆ W exactly when p + b ∈ W and p + B meets no boundary
ring of W:  ``W ⊖ B = (W - b) \\ (∂W ⊕ (-B))``, and ``∂W ⊕ (-B)`` is the union,
over the boundary edges e, of the convex hull of (e_start - B) ∪ (e_end - B).
This is exact (no sampling). Touching counts as a collision: the planner
always uses a positive margin, so every point of a closed region it returns
keeps a positive clearance.
"""
from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon


def boundary_edges(free: shapely.Geometry) -> np.ndarray:
    """All edges of every ring of the free workspace: (n, 2, 2)."""
    polys = free.geoms if isinstance(free, MultiPolygon) else [free]
    edges = []
    for poly in polys:
        for ring in [poly.exterior, *poly.interiors]:
            pts = np.asarray(ring.coords)
            edges.append(np.stack([pts[:-1], pts[1:]], axis=1))
    return np.concatenate(edges)


def convex_vertices(part: Polygon) -> np.ndarray:
    """The vertices (k, 2) of a convex polygon, counter-clockwise, not closed."""
    ring = np.asarray(shapely.geometry.polygon.orient(part, 1.0).exterior.coords)
    return ring[:-1]


def segment_sums(starts: np.ndarray, steps: np.ndarray, verts: np.ndarray):
    """The polygons ``[a, a + d] ⊕ P`` for segments (a, d) (n, 2) each and one
    convex polygon P (k, 2, counter-clockwise), built directly: P's vertices
    whose both edges face away from d stay, those whose both edges face d
    move by d, and the two where the facing changes appear at both places
    (2k vertices, some repeated). Vectorised over the segments."""
    e = np.roll(verts, -1, axis=0) - verts
    normals = np.stack([e[:, 1], -e[:, 0]], axis=1)             # outward, (k, 2)
    forward = steps @ normals.T > 0.0                           # edge i faces d, (n, k)
    before = np.roll(forward, 1, axis=1)                        # edge i - 1
    v = starts[:, None, :] + verts[None, :, :]                  # (n, k, 2)
    moved = v + steps[:, None, :]
    first = np.where(before[..., None], moved, v)
    second = np.where(forward[..., None], moved, v)
    ring = np.stack([first, second], axis=2).reshape(len(starts), -1, 2)
    return shapely.polygons(ring)


def erode_by_convex(free: shapely.Geometry, edges: np.ndarray, part: Polygon):
    """``free ⊖ part`` for a convex polygon ``part`` (object at the origin)."""
    verts = convex_vertices(part)
    # ∂W ⊕ (-B): every edge swept by the reflected part
    swept = shapely.union_all(segment_sums(edges[:, 0], edges[:, 1] - edges[:, 0], -verts))
    b = verts[0]
    shifted = shapely.affinity.translate(free, -b[0], -b[1])
    return shifted.difference(swept)


def is_convex(poly: Polygon) -> bool:
    """Whether a simple polygon is convex (up to float rounding)."""
    return poly.convex_hull.area - poly.area <= 1e-9 * max(poly.area, 1e-12)


def clip_halfplane(poly: np.ndarray, n: np.ndarray, c: float) -> np.ndarray:
    """Convex polygon ``poly`` (k, 2) cut by the half-plane n·x <= c."""
    d = poly @ n - c
    inside = d <= 0.0
    if inside.all():
        return poly
    if not inside.any():
        return np.zeros((0, 2))
    out = []
    k = len(poly)
    for i in range(k):
        a, b = poly[i], poly[(i + 1) % k]
        da, db = d[i], d[(i + 1) % k]
        if da <= 0.0:
            out.append(a)
        if (da <= 0.0) != (db <= 0.0):
            t = da / (da - db)
            out.append(a + t * (b - a))
    return np.array(out) if out else np.zeros((0, 2))


def convex_sum(p: np.ndarray, q: np.ndarray) -> Polygon:
    """The Minkowski sum of two convex polygons (k, 2) and (m, 2),
    counter-clockwise: their edges merged by angle from each one's lowest
    vertex (exact, O(k + m) after the sort)."""
    def edges_from_lowest(v):
        start = int(np.lexsort((v[:, 0], v[:, 1]))[0])
        v = np.roll(v, -start, axis=0)
        return v[0], np.roll(v, -1, axis=0) - v
    p0, pe = edges_from_lowest(p)
    q0, qe = edges_from_lowest(q)
    e = np.concatenate([pe, qe])
    e = e[np.hypot(e[:, 0], e[:, 1]) > 0.0]
    angle = np.mod(np.arctan2(e[:, 1], e[:, 0]), 2.0 * np.pi)
    steps = e[np.argsort(angle, kind='stable')]
    verts = p0 + q0 + np.concatenate([[np.zeros(2)], np.cumsum(steps, axis=0)[:-1]])
    return Polygon(verts)


class WorkspaceErosion:
    """``W ⊖ B`` for convex parts B, from the workspace's own pieces: with
    W = boundary minus the obstacles, ``p + B ⊆ W`` exactly when p + B lies
    in the boundary and meets no obstacle, so

        ``W ⊖ B = (boundary ⊖ B) \\ ∪_k (O_k ⊕ (-B))``.

    A convex boundary's ``⊖ B`` is its own half-planes moved in by B's
    support; a convex obstacle's ``⊕ (-B)`` is the convex hull of the vertex
    sums. Neither needs the union of one swept polygon per boundary edge
    that erode_by_convex builds (the rooms of the planner benchmark have
    round pillars of 32 edges each), so the same set costs a few convex
    polygons; a non-convex piece falls back to the swept edges."""

    def __init__(self, boundary: np.ndarray, obstacles):
        self.boundary = shapely.geometry.polygon.orient(Polygon(boundary), 1.0)
        self.boundary_convex = is_convex(self.boundary)
        self.boundary_edges = boundary_edges(self.boundary)
        ring = np.asarray(self.boundary.exterior.coords)[:-1]
        e = np.roll(ring, -1, axis=0) - ring
        self._ring = ring
        self._normals = np.stack([e[:, 1], -e[:, 0]], axis=1)     # outward (counter-clockwise)
        self._offsets = np.einsum('ij,ij->i', self._normals, ring)
        self.obstacles = []
        for o in obstacles:
            poly = Polygon(o)
            if poly.area <= 0.0:
                continue
            convex = is_convex(poly)
            self.obstacles.append((poly, convex_vertices(poly) if convex else None))

    def __call__(self, part: Polygon):
        verts = convex_vertices(part)
        inner = self._inner(verts)
        if inner.is_empty or not self.obstacles:
            return inner
        grown = []
        reflected = -verts   # still counter-clockwise (a point reflection turns by pi)
        for poly, convex_verts in self.obstacles:
            if convex_verts is not None:
                grown.append(convex_sum(convex_verts, reflected))
            else:
                grown.append(dilate_by_convex(poly, Polygon(-verts)))
        return inner.difference(shapely.union_all(grown))

    def _inner(self, verts: np.ndarray):
        """boundary ⊖ B."""
        if not self.boundary_convex:
            return erode_by_convex(self.boundary, self.boundary_edges, Polygon(verts))
        support = (verts @ self._normals.T).max(axis=0)
        poly = self._ring - verts[0]   # ⊇ boundary ⊖ B (B need not hold the origin)
        for n, c in zip(self._normals, self._offsets - support):
            poly = clip_halfplane(poly, n, float(c))
            if len(poly) < 3:
                return Polygon()
        return Polygon(poly)


def dilate_by_convex(region: shapely.Geometry, part: Polygon):
    """``region ⊕ part`` for a convex polygon ``part``: exact, by
    ``A ⊕ K = (A + k0) ∪ (∂A ⊕ K)`` (a point x with x - K meeting A either has
    x - K inside A, so x - k0 in A, or x - K crosses the boundary), and
    ``∂A ⊕ K`` is the union over boundary edges of the edge swept by K."""
    if region.is_empty:
        return region
    verts = convex_vertices(part)
    edges = boundary_edges(region)
    sums = segment_sums(edges[:, 0], edges[:, 1] - edges[:, 0], verts)
    shifted = shapely.affinity.translate(region, verts[0][0], verts[0][1])
    return shapely.union_all([shifted, *sums])


def polygons_of(geom) -> list[Polygon]:
    """The connected components (polygons with positive area) of ``geom``."""
    if geom is None or geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom] if geom.area > 0 else []
    out = []
    for g in getattr(geom, 'geoms', []):
        out.extend(polygons_of(g))
    return out
