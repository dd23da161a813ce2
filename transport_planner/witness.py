"""A witness path: a free configuration path found by sampling (OMPL).

The complete planner answers "found" with a chain of cells that are safe for
every configuration in them; sampling cannot give that, but it finds *where*
such a chain can be at sampling speed, because it only looks along one path.
This module finds that path, a sequence of configurations x = (px, py,
theta, q...) (m, rad; world frame; theta unwrapped along the path), with
OMPL's RRT-Connect (Kuffner and LaValle, 2000) over SE(2) x the joints;
witness_cells.py then certifies it by growing cells around it, each from the
conservative under-approximation.

Collision rule: the planner's own (every convex part of the virtual robot
strictly inside the free workspace eroded by the safety margin plus a
*clearance*, no two parts that must not overlap overlapping), vectorised
over the configurations of a motion, so that OMPL calls Python once per
motion rather than once per state. The clearance keeps the path where cells
can hold it; it is lowered towards a start or goal that is itself closer to
an obstacle (by at most the footprint motion from it: moving the footprint
by d m changes its clearance by at most d m), so a valid start 1 cm beyond
the margin is joined, not refused.

Determinism: OMPL's generator is seeded before every search and the search
is bounded by a number of iterations, not by time, so the same input gives
the same path on every machine and whatever the load.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import shapely
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from transport_common.kinematics import planar_robot_frames
from transport_common.plan import TWO_PI
from transport_planner.approximation import VirtualRobot


@dataclass(frozen=True)
class WitnessConfig:
    """One witness search. Units: m of footprint motion."""

    seed: int = 0
    max_iterations: int = 1500      # RRT-Connect iterations (each grows both trees)
    clearance: float = 0.05         # m kept beyond the safety margin along the path
    resolution: float = 0.04        # largest footprint motion between checked states, m
    spacing: float = 0.02           # largest footprint motion between waypoints, m
    range: float = 1.0              # longest tree extension, m of footprint motion


def wrap(d: np.ndarray) -> np.ndarray:
    """Angles to [-pi, pi)."""
    return (d + math.pi) % TWO_PI - math.pi


class CollisionChecker:
    """Vectorised validity of configurations x = (px, py, theta, q...): every
    part strictly inside the free workspace eroded by ``margin`` plus the
    clearance required at that configuration, and no two parts that must not
    overlap overlapping (the scenario model's rule, grown by the margin).

    ``levels``: the clearances (m, decreasing) for which the eroded free
    space is prepared; a configuration asks for the largest level not above
    its required clearance (:meth:`valid` takes it per configuration)."""

    def __init__(self, vr: VirtualRobot, free, margin: float, pairs: list[tuple[int, int]],
                 levels: tuple[float, ...] = (0.0,)):
        self.vr = vr
        self.levels = np.asarray(levels, float)
        self.eroded = []
        for c in levels:
            region = free.buffer(-(margin + c), quad_segs=4) if margin + c > 0 else free
            shapely.prepare(region)
            self.eroded.append(region)
        self.pairs = pairs
        # Every part's vertices padded to one count (the last one repeated: a
        # polygon with a repeated vertex is the same polygon), so that all
        # the parts of all the configurations are made and tested in one call.
        k = max(len(part.vertices) for part in vr.parts)
        padded = np.array([np.concatenate([v, np.repeat(v[-1:], k - len(v), 0)])
                           for v in (part.vertices for part in vr.parts)])    # (P, k, 2)
        self._vertices = padded[..., 0] + 1j * padded[..., 1]                  # (P, k) complex
        self._pair_i = np.array([i for i, _ in pairs], int)
        self._pair_j = np.array([j for _, j in pairs], int)

    def part_polygons(self, x: np.ndarray) -> np.ndarray:
        """Every part's polygon (world frame) for configurations x (n, 3 +
        joints): (n, P). Transforms as complex numbers (kinematics.py)."""
        obj_r, obj_t = np.exp(1j * x[:, 2]), x[:, 0] + 1j * x[:, 1]
        frames = {}
        for r, robot in enumerate(self.vr.scenario.robots):   # once per robot, not per part
            off = 2 + self.vr.joint_offsets[r]                  # x skips theta's slot
            frames[r] = planar_robot_frames(robot, obj_r, obj_t, x[:, off:off + robot.n_joints])
        rot, pos = [], []
        for part in self.vr.parts:
            if part.robot is None:
                f = (obj_r, obj_t)
            else:
                base, links = frames[part.robot]
                f = base if part.link is None else links[part.link]
            rot.append(f[0])
            pos.append(f[1])
        w = np.stack(rot, 1)[:, :, None] * self._vertices + np.stack(pos, 1)[:, :, None]
        v = np.stack([w.real, w.imag], axis=-1)                         # (n, P, k, 2)
        return shapely.polygons(v.reshape(-1, *v.shape[2:])).reshape(v.shape[:2])

    def level_of(self, clearance: np.ndarray) -> np.ndarray:
        """Index of the largest prepared level not above each clearance."""
        below = self.levels[None, :] <= np.asarray(clearance, float)[:, None] + 1e-12
        return np.where(below.any(axis=1), below.argmax(axis=1), len(self.levels) - 1)

    def valid(self, x: np.ndarray, clearance=None) -> np.ndarray:
        """Boolean (n,): which configurations are free with the required
        clearance (m, per configuration or one for all; default the first level)."""
        x = np.atleast_2d(x)
        level = self.level_of(np.broadcast_to(
            self.levels[0] if clearance is None else clearance, (len(x),)))
        ok = np.all((x[:, 3:] >= self.vr.lower[1:]) & (x[:, 3:] <= self.vr.upper[1:]), axis=1)
        polys = self.part_polygons(x)
        for k in np.unique(level):
            rows = level == k
            ok[rows] &= shapely.contains_properly(self.eroded[k], polys[rows]).all(axis=1)
        if len(self._pair_i) and ok.any():
            # interiors overlapping (touching is allowed between parts, as in
            # the scenario model); most pairs are apart, so test cheaply first
            a, b = polys[:, self._pair_i], polys[:, self._pair_j]
            near = shapely.intersects(a, b) & ok[:, None]
            if near.any():
                overlap = np.zeros(near.shape, bool)
                overlap[near] = shapely.area(shapely.intersection(a[near], b[near])) > 1e-12
                ok &= ~overlap.any(axis=1)
        return ok

    def clearance_of(self, x: np.ndarray) -> float:
        """The largest prepared level at which configuration x is valid, or -1."""
        return float(self.clearances_of(np.atleast_2d(x))[0])

    def clearances_of(self, x: np.ndarray) -> np.ndarray:
        """:meth:`clearance_of` for configurations x (n, ...): (n,), one
        validity test per level for all of them."""
        out = np.full(len(x), -1.0)
        todo = np.arange(len(x))
        for c in self.levels:          # decreasing
            if not len(todo):
                break
            ok = self.valid(x[todo], c)
            out[todo[ok]] = c
            todo = todo[~ok]
        return out


class Witness:
    """RRT-Connect (OMPL) from a start configuration to one of some goal
    configurations, with the clearance schedule above. ``weights``: footprint
    motion per unit of each coordinate (m per m or rad)."""

    def __init__(self, checker: CollisionChecker, weights: np.ndarray, bounds: tuple,
                 config: WitnessConfig = WitnessConfig()):
        self.checker = checker
        self.w = np.asarray(weights, float)
        self.bounds = bounds          # (minx, miny, maxx, maxy) of the positions, m
        self.cfg = config
        self._ends: list[tuple[np.ndarray, float]] = []

    def delta(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """b - a with the orientation's difference wrapped to [-pi, pi)."""
        d = b - a
        d[..., 2] = wrap(d[..., 2])
        return d

    def motion(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Bound on the footprint's motion from a to b, m (weighted sum)."""
        return np.abs(self.delta(a, b)) @ self.w

    def required_clearance(self, x: np.ndarray) -> np.ndarray:
        """Clearance required at configurations x (n, ...): the witness's,
        lowered near an end point whose own clearance is smaller."""
        need = np.full(len(x), self.cfg.clearance)
        if self._ends:
            ends = np.array([e for e, _ in self._ends])                      # (E, d)
            own = np.array([c for _, c in self._ends])
            moved = np.abs(self.delta(x[:, None, :], ends[None, :, :])) @ self.w   # (n, E)
            need = np.minimum(need, (own + moved).min(axis=1))
        return need

    def states_free(self, x: np.ndarray) -> np.ndarray:
        return self.checker.valid(x, self.required_clearance(x))

    def motion_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether the straight motion from a to b is free, checked every
        ``resolution`` m of footprint motion, coarse to fine: the first few
        states (most motions that collide do so early), then every eighth,
        then the rest, so that a long motion blocked half way costs about an
        eighth of its states."""
        n = max(1, int(math.ceil(float(self.motion(a, b)) / self.cfg.resolution)))
        x = a + np.linspace(0.0, 1.0, n + 1)[1:, None] * self.delta(a, b)
        if n <= 8:
            return bool(self.states_free(x).all())
        coarse = np.zeros(n, bool)
        coarse[8::8] = True
        coarse[-1] = True
        return bool(self.states_free(x[:8]).all() and self.states_free(x[coarse]).all()
                    and self.states_free(x[8:][~coarse[8:]]).all())

    def search(self, start: np.ndarray, goals: list[np.ndarray],
               out_of_time: Callable[[], bool] = lambda: False) -> list[np.ndarray] | None:
        """A free path (its vertices) from start to one of the goals, or None
        within the iteration budget (or when no end point is free at all)."""
        points = [start] + list(goals)
        ends = list(zip(points, self.checker.clearances_of(np.array(points)).tolist()))
        if ends[0][1] < 0.0:
            return None
        self._ends = [(e, c) for e, c in ends if c >= 0.0]   # only the free ones
        goals = [e for e, _ in self._ends[1:]]
        if not goals:
            return None
        for g in goals:
            if self.motion_free(start, g):
                return [start, g]
        n = len(start) - 3
        space = self._space(n)

        def to_array(state) -> np.ndarray:
            q = [state[2][i] for i in range(n)] if n else []
            return np.array([state[0][0], state[0][1], state[1].value, *q])

        def to_state(x: np.ndarray, state) -> None:
            state[0][0] = float(x[0])
            state[0][1] = float(x[1])
            state[1].value = float(math.remainder(x[2], TWO_PI))
            for i in range(n):
                state[2][i] = float(x[3 + i])

        witness = self

        class Motions(ob.MotionValidator):
            """Checks a whole motion in one vectorised call."""

            def checkMotion(self, s1, s2, *_):
                return witness.motion_free(to_array(s1), to_array(s2))

        level = ou.getLogLevel()
        ou.setLogLevel(ou.LOG_NONE)   # OMPL warns on every re-seed: noise, not news
        try:
            ou.RNG.setSeed(self.cfg.seed + 1)   # 0 would mean "random"
            ss = og.SimpleSetup(space)
            ss.setStateValidityChecker(
                lambda s: bool(self.states_free(to_array(s)[None, :])[0]))
            si = ss.getSpaceInformation()
            validator = Motions(si)
            si.setMotionValidator(validator)
            st = space.allocState()
            to_state(start, st)
            ss.setStartState(st)
            goal_states = ob.GoalStates(si)
            for g in goals:
                gs = space.allocState()
                to_state(g, gs)
                goal_states.addState(gs)
            ss.setGoal(goal_states)
            planner = og.RRTConnect(si)
            planner.setRange(self.cfg.range)
            ss.setPlanner(planner)
            count = [0]

            def exhausted() -> bool:
                count[0] += 1
                return count[0] > self.cfg.max_iterations or out_of_time()
            ss.solve(ob.PlannerTerminationCondition(exhausted))
            if not ss.haveExactSolutionPath():
                return None
            path = ss.getSolutionPath()
            og.PathSimplifier(si).reduceVertices(path)
            out = [to_array(path.getState(i)) for i in range(path.getStateCount())]
        finally:
            ou.setLogLevel(level)
        out[0] = start.copy()   # OMPL's copies wrap theta; keep the caller's
        return out

    def _space(self, n: int):
        """OMPL's space: positions x SO(2) x the n joints, weighted so that its
        distance is about the footprint motion (m): SE2StateSpace would count
        a radian of the object's turn as 0.5 m where the team's ends move
        sweep-radius metres, and its trees' long turning extensions would
        fail in an aisle. The range (m) is then one of footprint motion."""
        space = ob.CompoundStateSpace()
        xy = ob.RealVectorStateSpace(2)
        b = ob.RealVectorBounds(2)
        b.setLow(0, self.bounds[0])
        b.setLow(1, self.bounds[1])
        b.setHigh(0, self.bounds[2])
        b.setHigh(1, self.bounds[3])
        xy.setBounds(b)
        space.addSubspace(xy, 1.0)
        space.addSubspace(ob.SO2StateSpace(), float(self.w[2]))
        if n:
            joints = ob.RealVectorStateSpace(n)
            jb = ob.RealVectorBounds(n)
            for i in range(n):
                jb.setLow(i, float(self.checker.vr.lower[1 + i]))
                jb.setHigh(i, float(self.checker.vr.upper[1 + i]))
            joints.setBounds(jb)
            # one weight for all joints (OMPL's Euclidean norm): the largest sweep
            space.addSubspace(joints, float(self.w[3:].max()))
        return space

    def waypoints(self, path: list[np.ndarray]) -> np.ndarray:
        """The path resampled so that the footprint moves at most ``spacing`` m
        between consecutive waypoints, theta unwrapped along the path from the
        start's value (so that cells can take theta intervals as they come)."""
        out = [np.asarray(path[0], float)]
        for a, b in zip(path, path[1:]):
            a = out[-1]
            d = self.delta(a, np.asarray(b, float))
            n = max(1, int(math.ceil(float(np.abs(d) @ self.w) / self.cfg.spacing)))
            out += [a + t * d for t in np.linspace(0.0, 1.0, n + 1)[1:]]
        return np.asarray(out)
