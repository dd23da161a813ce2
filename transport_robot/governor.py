"""The object's position law: the harmonic-map field (Eq. 13) lifted to the
object's second-order dynamics by a reference governor (Eqs. 14-16, after
Arslan and Koditschek, paper ref. [41]; docs/method.md).

    v(p)   = J(p)^-1 (q_G - T(p))                                  (13)
    f_des  = -M_L (K_p (p_L - p_G) + ξ ṗ_L)                         (14a)
    ṗ_G    = v/|v| · min(k_v |v|, k_G max(ΔE, 0), v_max), v = v(p_G) (14b)
    ΔE     = ½ K_p d(p_G, ∂F)² - E                                  (15)
    E      = ½ (|ṗ_L|² + K_p |p_L - p_G|²)                           (16)

ΔE >= 0 keeps |p_L - p_G| <= d(p_G, ∂F), so the object stays in the ball
around p_G that lies inside the cell's region F. The cap v_max and the
field gain k_v (1 in the paper) are ours (docs/method.md): they change the
governor's speed along the same field lines, never past k_G ΔE, so the
argument is unchanged. The margin bound is ours too: where k_G ΔE is less,
the governor may go as fast as keeps ΔE from falling faster than at the
rate κ, so ΔE >= 0 still holds, yet the speed does not collapse near the
region's edge while the governor moves along it or away from it
(docs/method.md, "Governor margin bound").
F is the cell's region itself and q_G = T(p*) for a point p* well inside the
goal set (docs/method.md, transition point). Units: m, s, kg; world frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from transport_robot.disk_route import disk_route, target_on_route
from transport_robot.harmonic_map import HarmonicMap
from transport_robot.middle_route import MiddleRoute, MiddleRoutes

# Disk units: a waypoint of the route counts as passed this close (the field
# vanishes at the point it aims at, so the governor would only creep onto it).
WAYPOINT_REACHED = 0.02
# s: the governor's longest Euler step. A robot that paused (lost states, a
# brake, a frozen process) integrates the gap in such steps, each checking ΔE
# anew, instead of jumping past the point where ΔE reaches 0.
GOVERNOR_STEP = 0.01
GOVERNOR_MAX_STEPS = 50
# The margin bound's step is found to 1/2^MARGIN_BISECTIONS of the longest step.
MARGIN_BISECTIONS = 8


@dataclass(frozen=True)
class GovernorGains:
    """K_p (1/s²), ξ (1/s), k_G; their values are the robot node's parameters
    governor_* (config/parameters.yaml; paper Table 2: 50, 5, 5). The OCR
    leaves open whether Eq. 14b caps the speed by ΔE / K_p,G or by K_p,G ΔE
    (docs/method.md); we read it as k_G = K_p,G = 5: with 0.2 the governor
    creeps wherever the region is narrow (ΔE grows with the squared
    clearance), and the safety argument (ΔE >= 0) holds for any positive k_G."""

    k_p: float
    xi: float
    k_g: float
    max_speed: float = float('inf')   # m/s, the governor's speed cap (docs/method.md)
    recovery_rate: float = 0.0        # 1/s, towards the object while ΔE < 0 (docs/method.md)
    recovery_delay: float = 0.0       # s of ΔE < 0 before the recovery acts
    field_gain: float = 1.0           # 1/s, k_v on Eq. 13's field in Eq. 14b (docs/method.md)
    margin_rate: float = 0.0          # 1/s, κ of the margin bound (0: the paper's bound only)
    middle_cap: float = 0.0           # m, the middle route's cap (0: the disk's route only)

    @property
    def free_clearance(self) -> float:
        """The clearance d (m) past which ΔE >= 0 no longer holds the governor
        below v_max along an edge: tracking at speed s, ΔE >= 0 asks
        s <= d (K_p / (1 + ξ²/K_p))^½ (docs/method.md, "Governor margin bound"),
        0.17 m with the shipped gains."""
        return self.max_speed * math.sqrt((1.0 + self.xi ** 2 / self.k_p) / self.k_p)


class PositionLaw:
    """The field and the governor for one cell (map built once, when the plan
    arrives)."""

    def __init__(self, region: Polygon, target: np.ndarray, gains: GovernorGains,
                 hmap: HarmonicMap | None = None, entry: np.ndarray | None = None):
        self.region = region
        self.boundary = region.boundary
        shapely.prepare(self.boundary)
        self.map = hmap or HarmonicMap(region)
        self.target = np.asarray(target, float)
        self.q_goal = self.map.value(self.target)
        self.gains = gains
        # The middle route (docs/method.md, "Middle route"): every way to the
        # target at once, read off when the cell begins.
        self.middle = MiddleRoutes.build(region, self.target, gains.middle_cap,
                                         gains.free_clearance, entry) \
            if gains.middle_cap > 0.0 else None
        self.middle_route: MiddleRoute | None = None
        # The route around the holes' punctures from the cell's entry point
        # (docs/method.md, "Holes"); without holes or entry, Eq. 13's straight line.
        self.q_entry, self.route = self.q_goal, [self.q_goal]
        if entry is not None:
            self.start_from(np.asarray(entry, float))

    def start_from(self, entry: np.ndarray) -> None:
        """Route from ``entry`` (m, world frame), where the object begins the
        cell: the planned entry when the plan arrives, the object's position
        when the cell begins (the same state on every robot, docs/method.md
        "Holes"), which may lie far from the planned one. The middle route
        where there is one, else the route in the disk."""
        entry = np.asarray(entry, float)
        self.middle_route = self.middle.route(entry) if self.middle is not None else None
        self.q_entry = self.map.value(entry)
        self.route = disk_route(self.q_entry, self.q_goal, self.map.punctures) \
            if len(self.map.punctures) else [self.q_goal]

    def field(self, p: np.ndarray) -> np.ndarray:
        """v(p) (m/s per unit gain): along the middle route where there is one,
        else Eq. 13's, towards the next point of the route in the disk (the
        target's image once past every hole)."""
        if self.middle_route is not None:
            return self._middle_field(p)
        q = self.map.value(p)
        aim = target_on_route(q, self.q_entry, self.route, WAYPOINT_REACHED)
        return np.linalg.solve(self.map.jacobian(p), aim - q)

    def _middle_field(self, p: np.ndarray) -> np.ndarray:
        """Straight at the middle route's aim a little ahead of ``p``
        (MiddleRoute.aim), as long as the way left to the target through it
        (m), as Eq. 13's field is about as long as the way to the target: the
        same speed law."""
        assert self.middle_route is not None
        aim, rest = self.middle_route.aim(p)
        to_aim = aim - p
        gap = float(np.linalg.norm(to_aim))
        if gap < 1e-12:
            return np.zeros(2)
        return to_aim * (gap + rest) / gap

    def clearance(self, p: np.ndarray) -> float:
        """d(p, ∂F), m (0 outside F)."""
        if not self.region.contains(Point(p[0], p[1])):
            return 0.0
        return float(self.boundary.distance(Point(p[0], p[1])))

    def energy_margin(self, p_gov, p_obj, v_obj) -> float:
        """ΔE of Eq. 15."""
        k = self.gains.k_p
        d = self.clearance(p_gov)
        energy = 0.5 * (float(v_obj @ v_obj) + k * float((p_obj - p_gov) @ (p_obj - p_gov)))
        return 0.5 * k * d * d - energy

    def governor_step(self, p_gov, p_obj, v_obj, dt: float, stalled_for: float = 0.0
                      ) -> tuple[np.ndarray, float]:
        """p_G after dt s (m, world frame), and how long ΔE has been < 0 then
        (s; ``stalled_for`` is that before this step, 0 at a cell's start).
        Where ΔE >= 0, Eq. 14b. Where a disturbance (noise, delay, a
        teammate's disagreeing governor) has left ΔE < 0, Eq. 14b stops the
        governor, and with the object outside the ball about p_G it may never
        move again. Once that has lasted recovery_delay, the recovery (beyond
        the paper, docs/method.md "Governor recovery") moves p_G towards p_L
        at ``recovery_rate``, a step taken only if it raises ΔE, so that
        {ΔE >= 0} is attractive as well as invariant. Integrated in Euler steps
        of at most GOVERNOR_STEP (GOVERNOR_MAX_STEPS of them at most), each
        with ΔE anew."""
        n = min(GOVERNOR_MAX_STEPS, max(1, math.ceil(dt / GOVERNOR_STEP - 1e-9)))
        stalled = self.energy_margin(p_gov, p_obj, v_obj) < 0.0
        recover = stalled and stalled_for >= self.gains.recovery_delay
        for _ in range(n):
            p_gov = self._governor_substep(p_gov, p_obj, v_obj, dt / n, recover)
        return p_gov, stalled_for + dt if stalled else 0.0

    def _governor_substep(self, p_gov, p_obj, v_obj, dt: float, recover: bool) -> np.ndarray:
        margin = self.energy_margin(p_gov, p_obj, v_obj)
        if margin >= 0.0:
            return p_gov + self._advance(p_gov, p_obj, v_obj, margin, dt)
        if not recover:
            return p_gov   # Eq. 14b: min(..., k_G max(ΔE, 0)) = 0
        gap = p_obj - p_gov
        step = min(self.gains.recovery_rate * dt, 1.0) * gap
        norm = float(np.linalg.norm(step))
        if norm > self.gains.max_speed * dt:
            step *= self.gains.max_speed * dt / norm
        moved = p_gov + step
        return moved if self.energy_margin(moved, p_obj, v_obj) > margin else p_gov

    def _advance(self, p_gov, p_obj, v_obj, margin: float, dt: float) -> np.ndarray:
        """One Euler step of Eq. 14b where ΔE = margin >= 0 (m, world frame):
        along the field, as long as k_v |v| dt and v_max dt allow, and either
        k_G ΔE dt (the paper's bound) or the longest step after which ΔE, the
        object's state held, is still at least (1 - κ dt) ΔE (the margin
        bound, κ = margin_rate; docs/method.md, "Governor margin bound"),
        whichever is longer."""
        if float(np.linalg.norm(p_gov - self.target)) < 1e-9:
            return np.zeros(2)
        v = self.field(p_gov)
        speed = float(np.linalg.norm(v))
        if speed < 1e-12:
            return np.zeros(2)
        u = v / speed
        # The cap v_max and the field gain k_v are ours (docs/method.md).
        longest = dt * min(self.gains.field_gain * speed, self.gains.max_speed)
        paper = min(dt * self.gains.k_g * margin, longest)                  # Eq. 14b
        if self.gains.margin_rate <= 0.0 or paper >= longest:
            return u * paper
        return u * max(paper, self._longest_keeping_margin(p_gov, u, longest, p_obj, v_obj,
                                                          margin, dt))

    def _longest_keeping_margin(self, p_gov, u, longest: float, p_obj, v_obj,
                                margin: float, dt: float) -> float:
        """A step σ <= longest (m) along u after which ΔE >= (1 - κ dt) ΔE
        before: ``longest`` if it keeps that promise, else one found by
        bisection (the longest where ΔE falls steadily along u). Each step
        taken keeps the promise exactly, whatever the region's shape (the
        continuous law and its argument: docs/method.md, "Governor margin
        bound")."""
        floor = max(0.0, 1.0 - self.gains.margin_rate * dt) * margin

        def keeps(sigma: float) -> bool:
            return self.energy_margin(p_gov + sigma * u, p_obj, v_obj) >= floor

        if keeps(longest):
            return longest
        lo, hi = 0.0, longest
        for _ in range(MARGIN_BISECTIONS):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if keeps(mid) else (lo, mid)
        return lo

    def force(self, mass: float, p_gov, p_obj, v_obj) -> np.ndarray:
        """Desired total force on the object, N (Eq. 14a)."""
        g = self.gains
        return -mass * (g.k_p * (p_obj - p_gov) + g.xi * v_obj)
