"""A witness path turned into its lanes: the same positions, with each
waypoint's orientation and joints moved towards more clearance (beyond the
paper; docs/method.md, "Lanes").

RRT-Connect's path, shortened by OMPL's vertex reduction, interpolates the
orientation linearly over metres: a long object can pass a 2 m aisle 0.4 rad
off its direction with a few centimetres to spare. Every cell grown round
such a path (witness_cells.py) holds those headings, its region in the aisle
is a sliver, and the governor, whose speed ΔE >= 0 bounds by the clearance
(Eq. 15), creeps. Here the path's orientation and joints are moved, by
coordinate ascent on the footprint's clearance with a smoothing pass, until
each waypoint keeps ``target`` beyond the safety margin or can gain no more:
in an aisle the object's heading turns along the aisle.

Only the waypoints' orientation and joints change, never their positions,
so the path keeps its way between the obstacles; the start and the last
waypoint (the goal configuration) are kept. The result is a list of
waypoints for the certifier like any other: safety comes from the cells
(each certified by its own under region, Eq. 8), not from this path, and
where the turned path is not free at every fine waypoint the original is
returned. Bounded by iterations, not time: the same path everywhere.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from transport_planner.witness import CollisionChecker


@dataclass(frozen=True)
class LaneConfig:
    """``target``: clearance (m beyond the safety margin) past which a
    waypoint is left as it is; ``step``: the first step (m of footprint
    motion; per coordinate step / its sweep radius), halved every
    ``halve_every`` iterations; ``iterations``: how many at most;
    ``spacing``: m of footprint motion between the waypoints optimised (the
    fine waypoints in between follow by interpolation)."""

    target: float = 0.6
    step: float = 0.08
    iterations: int = 40
    halve_every: int = 10
    spacing: float = 0.25


class Clearance:
    """The footprint's clearance (m beyond the safety margin) at
    configurations x = (px, py, θ, q...), -1 where a configuration is not
    free (CollisionChecker.valid at clearance 0), capped at ``cap``."""

    def __init__(self, checker: CollisionChecker, cap: float):
        self.checker = checker
        self.cap = cap
        free = checker.eroded[int(np.argmin(checker.levels))]   # eroded by the margin only
        rings = [free.exterior] if free.geom_type == 'Polygon' else \
            [p.exterior for p in free.geoms]
        rings += [r for p in ([free] if free.geom_type == 'Polygon' else free.geoms)
                  for r in p.interiors]
        coords = [np.asarray(r.coords) for r in rings]
        segments = np.concatenate([np.stack([c[:-1], c[1:]], axis=1) for c in coords])
        self._edges = shapely.linestrings(segments)
        self._tree = shapely.STRtree(self._edges)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        out = np.full(len(x), -1.0)
        ok = self.checker.valid(x, 0.0)
        if not ok.any():
            return out
        polys = self.checker.part_polygons(x[ok])              # (m, P)
        flat = polys.ravel()
        # the nearest boundary edge within the cap; farther counts as the cap
        index, dist = self._tree.query_nearest(flat, max_distance=self.cap,
                                               return_distance=True, all_matches=False)
        d = np.full(len(flat), self.cap)
        np.minimum.at(d, index[0], dist)
        out[ok] = d.reshape(polys.shape).min(axis=1)
        return out


def _coarse(w: np.ndarray, weights: np.ndarray, spacing: float) -> np.ndarray:
    """Indices of waypoints about ``spacing`` m of footprint motion apart,
    the first and the last included."""
    motion = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(w, axis=0)) @ weights)])
    marks = np.searchsorted(motion, np.arange(0.0, motion[-1], spacing))
    return np.unique(np.concatenate([marks, [len(w) - 1]]))


def _smoothed(x: np.ndarray) -> np.ndarray:
    """Each inner waypoint's orientation and joints halfway to its
    neighbours' mean (positions kept)."""
    y = x.copy()
    y[1:-1, 2:] = 0.5 * x[1:-1, 2:] + 0.25 * (x[:-2, 2:] + x[2:, 2:])
    return y


def into_lanes(waypoints: np.ndarray, checker: CollisionChecker, weights: np.ndarray,
               config: LaneConfig = LaneConfig()) -> np.ndarray:
    """The waypoints (n, 3 + joints; θ unwrapped) with orientation and
    joints moved towards ``config.target`` clearance (see the module's
    docstring); the waypoints themselves where that leaves one not free."""
    w = np.asarray(waypoints, float)
    if len(w) < 3 or w.shape[1] < 3:
        return w
    clearance = Clearance(checker, config.target)
    idx = _coarse(w, weights, config.spacing)
    x = w[idx].copy()
    lower = np.concatenate([[-np.inf], checker.vr.lower[1:]])
    upper = np.concatenate([[np.inf], checker.vr.upper[1:]])
    radii = np.maximum(weights[2:], 1e-3)
    c = clearance(x)
    inner = np.arange(1, len(x) - 1)
    dims = x.shape[1] - 2
    for it in range(config.iterations):
        todo = inner[c[inner] < config.target]
        if not len(todo):
            break
        step = config.step * 0.5 ** (it // config.halve_every) / radii       # per coordinate
        # every inner waypoint below the target: each coordinate up and down
        trials = np.repeat(x[todo][None, :, :], 2 * dims, axis=0)          # (2 dims, m, d)
        for k in range(dims):
            trials[2 * k, :, 2 + k] += step[k]
            trials[2 * k + 1, :, 2 + k] -= step[k]
        trials[..., 2:] = np.clip(trials[..., 2:], lower, upper)
        tc = clearance(trials.reshape(-1, x.shape[1])).reshape(2 * dims, len(todo))
        best = tc.argmax(axis=0)
        gain = tc[best, np.arange(len(todo))] > c[todo]
        x[todo[gain]] = trials[best[gain], np.flatnonzero(gain)]
        c[todo[gain]] = tc[best[gain], np.flatnonzero(gain)]
        # smoothing where it keeps the clearance (or the target)
        s = _smoothed(x)
        sc = clearance(s[inner])
        keep = sc >= np.minimum(c[inner], config.target)
        x[inner[keep]], c[inner[keep]] = s[inner[keep]], sc[keep]
    out = w.copy()
    for a, b, xa, xb in zip(idx, idx[1:], x, x[1:]):   # the fine waypoints follow
        t = np.linspace(0.0, 1.0, b - a + 1)[:, None]
        out[a:b + 1, 2:] = xa[2:] + t * (xb[2:] - xa[2:])
    if not checker.valid(out, 0.0).all():
        return w
    return out
