"""A sampling guide for the decomposition: where to refine first.

The complete planner (decomposition.py) must refine the cover until a chain
of under cells joins start and goal; Algorithm 2 finds where to refine by
following chains of over cells, one break at a time, which in wide open
halls and long aisles costs hundreds of iterations. A configuration path
found by sampling shows where a chain of under cells can be: refining the
leaves along it first (until an under cell holds each of its configurations)
usually gives the under search its path at once.

The guide only chooses where to refine. Every cell of a plan still comes
from the conservative under-approximation and every infeasibility proof from
the over-approximation, so the planner's guarantees do not depend on it; when
it finds nothing (within its work budget), the planner goes on as without it.

The sampler is RRT-Connect (Kuffner and LaValle, 2000) over (x, y, theta,
joints), checked with the planner's own safety margin plus ``clearance``
(so that the path keeps away from where under cells are hard to get), with a
fixed seed and an iteration budget: the same input gives the same guide on
every machine. Collision checks are vectorised over configurations: every
convex part of the virtual robot (approximation.py) placed by numpy, tested
with one shapely call.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from transport_common.plan import TWO_PI
from transport_planner.approximation import VirtualRobot, placed_vertices


@dataclass(frozen=True)
class GuideConfig:
    """Work budget and resolution of the guide (units: m of footprint motion)."""

    seed: int = 0
    max_iterations: int = 3000      # RRT-Connect extensions (each tree once per iteration)
    step: float = 0.4               # largest footprint motion of one extension, m
    resolution: float = 0.04        # largest footprint motion between checked configurations, m
    clearance: float = 0.05         # m kept beyond the planner's safety margin
    shortcut_attempts: int = 200


class CollisionChecker:
    """Vectorised validity of configurations x = (px, py, theta, q...): every
    part strictly inside the free workspace eroded by the margin, and no two
    parts that must not overlap overlapping (as the planner's rule)."""

    def __init__(self, vr: VirtualRobot, free, margin: float, pairs: list[tuple[int, int]]):
        self.vr = vr
        self.free = free.buffer(-margin, quad_segs=4) if margin > 0 else free
        shapely.prepare(self.free)
        self.pairs = pairs

    def part_vertices(self, x: np.ndarray) -> list[np.ndarray]:
        """World vertices of every part for configurations x (n, 3 + joints): (n, k, 2) each."""
        c, s = np.cos(x[:, 2]), np.sin(x[:, 2])
        R = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)   # (n, 2, 2)
        out = []
        for part in self.vr.parts:
            q: np.ndarray = np.zeros((len(x), 0))
            if part.robot is not None:     # the robot's own joints (x skips theta's slot)
                off = 2 + self.vr.joint_offsets[part.robot]
                q = x[:, off:off + self.vr.scenario.robots[part.robot].n_joints]
            local = placed_vertices(self.vr, part, q)           # object frame, (n or 1, k, 2)
            out.append(np.einsum('nij,nkj->nki', R, np.broadcast_to(
                local, (len(x), *local.shape[1:]))) + x[:, None, :2])
        return out

    def valid(self, x: np.ndarray) -> np.ndarray:
        """Boolean (n,): which configurations are free."""
        x = np.atleast_2d(x)
        ok = np.all((x[:, 3:] >= self.vr.lower[1:]) & (x[:, 3:] <= self.vr.upper[1:]), axis=1)
        polys = [shapely.polygons(v) for v in self.part_vertices(x)]
        for p in polys:
            ok &= shapely.contains_properly(self.free, p)
        for i, j in self.pairs:
            inter = shapely.intersection(polys[i], polys[j])
            ok &= shapely.area(inter) <= 1e-12
        return ok


def _wrap(d: np.ndarray) -> np.ndarray:
    return (d + math.pi) % TWO_PI - math.pi


class Guide:
    """RRT-Connect between the start and the goal configuration."""

    def __init__(self, vr: VirtualRobot, checker: CollisionChecker, weights: np.ndarray,
                 config: GuideConfig = GuideConfig()):
        self.vr = vr
        self.checker = checker
        self.w = weights              # per coordinate: footprint motion per unit (m per m or rad)
        self.cfg = config
        self.rng = np.random.default_rng(config.seed)
        minx, miny, maxx, maxy = checker.free.bounds
        self.lo = np.concatenate([[minx, miny, 0.0], vr.lower[1:]])
        self.hi = np.concatenate([[maxx, maxy, TWO_PI], vr.upper[1:]])

    def delta(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """b - a with the orientation's difference wrapped to [-pi, pi)."""
        d = b - a
        d[..., 2] = _wrap(d[..., 2])
        return d

    def motion(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Bound on the footprint's motion from a to b, m (weighted sum)."""
        return np.abs(self.delta(a, b)) @ self.w

    def edge_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        n = max(1, int(math.ceil(float(self.motion(a, b)) / self.cfg.resolution)))
        t = np.linspace(0.0, 1.0, n + 1)[1:, None]
        return bool(self.checker.valid(a + t * self.delta(a, b)).all())

    def _extend(self, nodes: list, parents: list, target: np.ndarray) -> tuple[int, bool]:
        """Step the nearest node towards target; (index of the new node or -1, reached)."""
        arr = np.asarray(nodes)
        dist = np.abs(self.delta(arr, target[None, :])) @ self.w
        near = int(np.argmin(dist))
        a = arr[near]
        d = float(dist[near])
        reached = d <= self.cfg.step
        b = target.copy() if reached else a + self.delta(a, target) * (self.cfg.step / d)
        if not self.edge_free(a, b):
            return -1, False
        nodes.append(b)
        parents.append(near)
        return len(nodes) - 1, reached

    def _connect(self, nodes, parents, target) -> int:
        """Extend towards target until reached (its index) or blocked (-1)."""
        while True:
            idx, reached = self._extend(nodes, parents, target)
            if idx < 0:
                return -1
            if reached:
                return idx

    @staticmethod
    def _branch(nodes, parents, idx) -> list:
        out = []
        while idx >= 0:
            out.append(nodes[idx])
            idx = parents[idx]
        return out

    def plan(self, start: np.ndarray, goal: np.ndarray) -> list[np.ndarray] | None:
        """A free path from start to goal, shortcut, or None within the budget."""
        if not self.checker.valid(np.stack([start, goal])).all():
            return None
        if self.edge_free(start, goal):
            return [start, goal]
        trees = [([start.copy()], [-1]), ([goal.copy()], [-1])]
        for _ in range(self.cfg.max_iterations):
            sample = self.rng.uniform(self.lo, self.hi)
            a, b = trees
            idx, _ = self._extend(a[0], a[1], sample)
            if idx >= 0:
                other = self._connect(b[0], b[1], a[0][idx])
                if other >= 0:
                    first = self._branch(a[0], a[1], idx)[::-1]
                    second = self._branch(b[0], b[1], other)[1:]
                    path = first + second
                    if not np.array_equal(path[0], start):   # a was the goal's tree
                        path = path[::-1]
                    return self.shortcut(path)
            trees = [b, a]
        return None

    def shortcut(self, path: list) -> list:
        """Random shortcuts (deterministic: the guide's own generator)."""
        path = list(path)
        for _ in range(self.cfg.shortcut_attempts):
            if len(path) <= 2:
                break
            i, j = sorted(self.rng.choice(len(path), 2, replace=False))
            if j - i < 2:
                continue
            if self.edge_free(path[i], path[j]):
                path = path[:i + 1] + path[j:]
        return path

    def waypoints(self, path: list, spacing: float) -> np.ndarray:
        """The path resampled so that the footprint moves at most ``spacing`` m
        between consecutive waypoints (theta unwrapped along the path)."""
        out = [path[0]]
        for a, b in zip(path, path[1:]):
            n = max(1, int(math.ceil(float(self.motion(a, b)) / spacing)))
            d = self.delta(a, b)
            out += [a + t * d for t in np.linspace(0.0, 1.0, n + 1)[1:]]
        return np.asarray(out)
