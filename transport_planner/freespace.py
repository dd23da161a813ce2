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
