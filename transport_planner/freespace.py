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


def erode_by_convex(free: shapely.Geometry, edges: np.ndarray, part: Polygon):
    """``free ⊖ part`` for a convex polygon ``part`` (object at the origin)."""
    verts = np.asarray(part.exterior.coords)[:-1]
    # e_start - B and e_end - B for every edge: (n_edges, 2 * k, 2)
    pts = (edges[:, :, None, :] - verts[None, None, :, :]).reshape(len(edges), -1, 2)
    hulls = shapely.convex_hull(shapely.multipoints(pts))
    swept = shapely.union_all(hulls)
    b = verts[0]
    shifted = shapely.affinity.translate(free, -b[0], -b[1])
    return shifted.difference(swept)


def dilate_by_convex(region: shapely.Geometry, part: Polygon):
    """``region ⊕ part`` for a convex polygon ``part``: exact, by
    ``A ⊕ K = (A + k0) ∪ (∂A ⊕ K)`` (a point x with x - K meeting A either has
    x - K inside A, so x - k0 in A, or x - K crosses the boundary), and
    ``∂A ⊕ K`` is the union over boundary edges of the hull of both ends + K."""
    if region.is_empty:
        return region
    verts = np.asarray(part.exterior.coords)[:-1]
    edges = boundary_edges(region)
    pts = (edges[:, :, None, :] + verts[None, None, :, :]).reshape(len(edges), -1, 2)
    hulls = shapely.convex_hull(shapely.multipoints(pts))
    shifted = shapely.affinity.translate(region, verts[0][0], verts[0][1])
    return shapely.union_all([shifted, *hulls])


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
