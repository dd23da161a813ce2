"""Eight-neighbour graphs over a regular grid of a planar region, for
shortest ways through it (the middle route, transport_robot/middle_route.py;
the transition points' geodesic pull, transport_common/plan.py).

Units: a step's length is in grid spacings (1 or sqrt 2); clearances in m.
"""
from __future__ import annotations

import numpy as np
import scipy.ndimage

# The eight neighbours of a node, as (row, column) offsets; four suffice for an undirected graph.
_STEPS = ((0, 1), (1, 0), (1, 1), (1, -1))


def grid_edges(node_of: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The undirected edges between neighbouring nodes of ``node_of``
    ((rows, cols) int, a node's index, -1 where there is none): (u, v,
    length in spacings), each edge once. A diagonal step only where both
    nodes beside it are nodes too, so a way never cuts across a corner of a
    region (an L bend of a way one node wide)."""
    # node_of padded by -1 (one row below, a column each side), so that
    # every step's neighbours are one shifted block of it.
    grid = np.pad(node_of, ((0, 1), (1, 1)), constant_values=-1)
    rows_, cols_ = node_of.shape

    def shifted(dr: int, dc: int) -> np.ndarray:
        return grid[dr:dr + rows_, 1 + dc:1 + dc + cols_]

    us, vs, lengths = [], [], []
    for dr, dc in _STEPS:    # dr >= 0: b is a's neighbour at (dr, dc)
        a, b = node_of, shifted(dr, dc)
        both = (a >= 0) & (b >= 0)
        if dr and dc:
            both &= (shifted(dr, 0) >= 0) & (shifted(0, dc) >= 0)
        us.append(a[both])
        vs.append(b[both])
        lengths.append(np.full(int(both.sum()), float(np.hypot(dr, dc))))
    return np.concatenate(us), np.concatenate(vs), np.concatenate(lengths)


def node_clearance(mask: np.ndarray, spacing: float) -> np.ndarray:
    """Each node's clearance (m; the nodes of ``mask``, (rows, cols) bool,
    row-major): its distance to the nearest point off the mask, less half a
    spacing, a quarter spacing at least. Within a spacing of the true
    distance to the region's edge, and never 0 at a node."""
    depth = scipy.ndimage.distance_transform_edt(np.pad(mask, 1))[1:-1, 1:-1] * spacing
    return np.maximum(depth[mask] - 0.5 * spacing, 0.25 * spacing)
