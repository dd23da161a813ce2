"""The geometry of cells: what the planner knows of one compound slice.

For a compound slice (a box of object orientations theta and joint values q,
``lo``/``hi`` global parameter vectors: theta first, then the joints
robot-major) this module computes, for any box the planner asks about (a
leaf of the cover, cover.py, or a cell grown around a witness path,
witness_cells.py):

* the *under region* W ⊖ N̄(S): object positions safe for every
  configuration of the box (paper Eq. 8), from each part's
  over-approximation; its connected components are under cells;
* the *over region* W ⊖ N̲(S): positions where some configuration of the box
  may be free (Eq. 9), from each part's under-approximation and the parts'
  inscribed disks; its components are over cells;
* the self-collision status: admissible (no two parts that must not overlap
  can overlap anywhere in the box), excluded (some pair overlaps for every
  configuration), or obscure.

Everything here is conservative in the direction the planner's statements
need (approximation.py, freespace.py); nothing depends on how the box was
chosen. Results are cached by box (a part's footprint depends only on its
ancestors' parameters, so boxes differing elsewhere share entries).
"""
from __future__ import annotations

import enum
from collections.abc import Callable
from functools import partial

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry import box as rectangle

from transport_common.footprint import collision_pairs
from transport_common.scenario import Scenario
from transport_planner.approximation import (
    InscribedDisk,
    VirtualRobot,
    build_virtual_robot,
    centre_footprints,
    disk_centre_hull,
    inscribed_disk,
    over_part,
    over_part_pieces,
    under_part,
)
from transport_planner.freespace import (
    WorkspaceErosion,
    boundary_edges,
    dilate_by_convex,
    erode_by_convex,
    polygons_of,
)


class LeafStatus(enum.StrEnum):
    """A slice's classification (paper Section 5)."""

    ADMISSIBLE = 'admissible'   # its under-approximation is not empty
    OBSCURE = 'obscure'         # only its over-approximation is not empty
    EXCLUDED = 'excluded'       # its over-approximation is empty: no free configuration


ADMISSIBLE, OBSCURE, EXCLUDED = LeafStatus


def region_width(region: Polygon) -> float:
    """A cheap width of a region: 2 area / perimeter (the width of a long strip), m."""
    return 2.0 * region.area / max(region.length, 1e-12)


def plan_region(region: Polygon) -> Polygon:
    """A cell's region as a plan stores it: normalised, without the repeated
    vertices the Minkowski sums leave, which would make zero-length boundary
    elements for the robots' harmonic maps."""
    return shapely.remove_repeated_points(shapely.normalize(region), 1e-9)


class CellGeometry:
    """Under and over regions and self-collision of boxes for one scenario,
    with a safety ``margin`` (m, > 0: touching is a collision)."""

    def __init__(self, scenario: Scenario, margin: float):
        self.scenario = scenario
        self.vr: VirtualRobot = build_virtual_robot(scenario)
        self.free = scenario.workspace.free
        self.edges = boundary_edges(self.free)
        # W ⊖ B from the boundary and the obstacles themselves (exact, faster).
        self.erode = WorkspaceErosion(scenario.workspace.boundary, scenario.workspace.obstacles)
        self._obstacle_shapes = np.array([Polygon(o) for o in scenario.workspace.obstacles],
                                         dtype=object)
        self.margin = max(margin, 1e-6)
        obj_radius = max(p.radius_theta for p in self.vr.parts if p.robot is None)
        self.position_bound = self.free.buffer(obj_radius + 1e-6)
        self._free_boundary = self.free.boundary
        # The largest distance of any point of the system from the object's origin.
        self.system_radius = max(p.radius_theta for p in self.vr.parts)
        self.sweep_radii = self._sweep_radii()
        self.part_pairs = self._part_pairs()
        self._pair_motion = self._pair_motion_coefficients()
        self._disks = self._inscribed_disks()
        self._over_cache: dict = {}
        self._last_failed = 0   # the part box_may_hold found outside last
        self._safe_cache: dict = {}
        self._possible_cache: dict = {}
        self._disk_cache: dict = {}
        self._self_over_cache: dict = {}
        self._self_hull_cache: dict = {}
        self._self_under_cache: dict = {}

    # ------------------------------------------------------------ set-up

    def _sweep_radii(self) -> np.ndarray:
        """Per parameter, the largest distance of any point of the system from
        that parameter's pivot (m; 1 for a prismatic joint, which moves points
        by its own change): footprint motion per unit of each parameter."""
        radii = np.zeros(self.vr.n_params)
        for part in self.vr.parts:
            radii[0] = max(radii[0], part.radius_theta)
            for m, r, prismatic in zip(part.joint_params, part.joint_radii,
                                       part.joint_prismatic):
                radii[m] = max(radii[m], 1.0 if prismatic else r)
        return radii

    def _part_pairs(self) -> list[tuple[int, int]]:
        """Part index pairs from components that must not overlap."""
        by_component: dict[int, list[int]] = {}
        for i, part in enumerate(self.vr.parts):
            by_component.setdefault(part.component, []).append(i)
        out = []
        for ca, cb in collision_pairs(self.scenario):
            out += [(i, j) for i in by_component[ca] for j in by_component[cb]]
        return out

    def _inscribed_disks(self) -> dict[int, tuple[InscribedDisk, object]]:
        """Per component, the part with the largest inscribed disk, if that disk
        is at least half the largest of all (a thin link's disk bounds little):
        part index -> (disk, W ⊖ disk grown by the margin). Round joins with
        chords on the arcs: the chords cut into the excluded disks, so the
        eroded region is a superset, as an over-approximation needs."""
        best: dict[int, tuple[float, int, InscribedDisk]] = {}
        for i, part in enumerate(self.vr.parts):
            disk = inscribed_disk(part)
            if part.component not in best or disk.radius > best[part.component][0]:
                best[part.component] = (disk.radius, i, disk)
        largest = max(r for r, _, _ in best.values())
        out = {}
        for radius, i, disk in sorted(best.values(), key=lambda b: b[1]):
            if radius >= 0.5 * largest:
                out[i] = (disk, self.free.buffer(-(radius + self.margin), quad_segs=2))
        return out

    # ------------------------------------------------------------ per part

    def _key(self, part_index: int, lo: np.ndarray, hi: np.ndarray, with_theta: bool) -> tuple:
        dims = ([0] if with_theta else []) + list(self.vr.parts[part_index].joint_params)
        return (part_index,) + tuple((round(float(lo[d]), 12), round(float(hi[d]), 12))
                                     for d in dims)

    def over(self, part_index: int, lo: np.ndarray, hi: np.ndarray):
        """The part's over-approximation on the box, grown by the margin
        (object at the origin). Cached by the part's own coordinates of the
        box: a box that changes only along other dimensions (a cell grown
        along one joint) reuses it."""
        key = self._key(part_index, lo, hi, True)
        hit = self._over_cache.get(key)
        if hit is None:
            hit = self._over_cache[key] = over_part(self.vr, self.vr.parts[part_index],
                                                    lo, hi, self.margin)
        return hit

    def safe_region(self, part_index: int, lo: np.ndarray, hi: np.ndarray):
        """W ⊖ (over-approximation of the part on the box): positions where the
        part is safe for every configuration of the box."""
        key = self._key(part_index, lo, hi, True)
        hit = self._safe_cache.get(key)
        if hit is None:
            hit = self._safe_cache[key] = self.erode(self.over(part_index, lo, hi))
        return hit

    def possible_region(self, part_index: int, lo: np.ndarray, hi: np.ndarray):
        """W ⊖ (under-approximation of the part on the box), or None when that
        is empty: every position where the part may fit for some configuration
        of the box."""
        key = self._key(part_index, lo, hi, True)
        if key not in self._possible_cache:
            under = under_part(self.vr, self.vr.parts[part_index], lo, hi, self.margin)
            self._possible_cache[key] = None if under is None else self.erode(under)
        return self._possible_cache[key]

    def disk_region(self, part_index: int, lo: np.ndarray, hi: np.ndarray):
        """Positions of the object at which the part's inscribed disk, grown by
        the margin, can be free for some configuration of the box:
        ``(W ⊖ D) ⊕ (-C)`` with C ⊇ the disk centre's positions relative to
        the object. A superset of the part's own possible positions (the disk
        is inside the part whatever the configuration), and a tight one where
        the part turns about a distant pivot, whose under-approximation
        (the intersection of its footprints) is nearly empty: a doorway
        narrower than a base is closed for every slice, not only for thin ones."""
        key = self._key(part_index, lo, hi, True)
        hit = self._disk_cache.get(key)
        if hit is None:
            disk, eroded = self._disks[part_index]
            centres = disk_centre_hull(self.vr, disk, lo, hi)
            hit = self._disk_cache[key] = dilate_by_convex(
                eroded, shapely.affinity.scale(centres, -1.0, -1.0, origin=(0.0, 0.0)))
        return hit

    def _self_over(self, part_index: int, lo: np.ndarray, hi: np.ndarray):
        """Over-approximation of a part in the object frame (theta cannot
        change self-collision: it turns the whole system rigidly)."""
        key = self._key(part_index, lo, hi, False)
        hit = self._self_over_cache.get(key)
        if hit is None:
            hit = over_part_pieces(self.vr, self.vr.parts[part_index], lo, hi)
            shapely.prepare(hit)
            self._self_over_cache[key] = hit
        return hit

    def _self_hull(self, part_index: int, lo: np.ndarray, hi: np.ndarray):
        """Convex over-approximation of a part in the object frame: looser
        than _self_over where the sweep is not convex, far cheaper."""
        key = self._key(part_index, lo, hi, False)
        hit = self._self_hull_cache.get(key)
        if hit is None:
            hit = over_part(self.vr, self.vr.parts[part_index], lo, hi, 0.0, with_theta=False)
            shapely.prepare(hit)
            self._self_hull_cache[key] = hit
        return hit

    def _self_under(self, part_index: int, lo: np.ndarray, hi: np.ndarray):
        """Under-approximation of a part in the object frame."""
        key = self._key(part_index, lo, hi, False)
        if key not in self._self_under_cache:
            self._self_under_cache[key] = under_part(self.vr, self.vr.parts[part_index],
                                                     lo, hi, 0.0, with_theta=False)
        return self._self_under_cache[key]

    # ------------------------------------------------------------ per box

    def self_collision_status(self, lo: np.ndarray, hi: np.ndarray,
                              alo: np.ndarray, ahi: np.ndarray) -> LeafStatus:
        """EXCLUDED when two parts that must not overlap overlap for every
        configuration of the box [lo, hi]; ADMISSIBLE when no such pair can
        overlap anywhere in the (larger) box [alo, ahi]; OBSCURE otherwise."""
        unknown = False
        for i, j in self._pairs_near(alo, ahi):
            # The convex over-approximations first (cheap), the pieces' unions where they meet.
            if not shapely.relate_pattern(self._self_hull(i, alo, ahi),
                                          self._self_hull(j, alo, ahi), 'T********'):
                continue
            if not shapely.relate_pattern(self._self_over(i, alo, ahi),
                                          self._self_over(j, alo, ahi), 'T********'):
                continue
            under_i, under_j = self._self_under(i, lo, hi), self._self_under(j, lo, hi)
            if under_i is not None and under_j is not None and \
                    shapely.relate_pattern(under_i, under_j, 'T********'):
                return EXCLUDED
            unknown = True
        return OBSCURE if unknown else ADMISSIBLE

    def _pairs_near(self, lo: np.ndarray, hi: np.ndarray) -> list[tuple[int, int]]:
        """The pairs that may overlap somewhere in the box, by the cheap
        test: two parts further apart at the box's centre than the box can
        change their distance (the parameters moving one but not the other,
        radius x half-width each: _pair_motion_coefficients) cannot overlap
        anywhere in it (a proof, as the sampled test is; far cheaper, and
        enough for most pairs of the small boxes a witness is covered by)."""
        if not self.part_pairs:
            return []
        centres = np.array([shapely.polygons(v) for v in centre_footprints(self.vr, lo, hi)])
        half = 0.5 * (np.asarray(hi, float) - np.asarray(lo, float))
        first, second = (list(side) for side in zip(*self.part_pairs))
        gaps = shapely.distance(centres[first], centres[second])
        bounds = self._pair_motion @ half
        return [pair for pair, gap, bound in zip(self.part_pairs, gaps, bounds)
                if not gap > bound]

    def _pair_motion_coefficients(self) -> np.ndarray:
        """Per pair of parts that must not overlap, per parameter: how far
        (m per unit of half-width) the parameter can change their distance.
        A joint on both parts' chains (the same robot's joints nearer the
        object) moves them together rigidly, which keeps their distance; any
        other joint moves one of them by at most its radius about it (1 for
        a slide). (pairs, parameters); theta turns everything: 0."""
        out = np.zeros((len(self.part_pairs), self.vr.n_params))
        for row, (i, j) in enumerate(self.part_pairs):
            a, b = self.vr.parts[i], self.vr.parts[j]
            shared = set(a.joint_params) & set(b.joint_params)
            for part in (a, b):
                for m, r, prismatic in zip(part.joint_params, part.joint_radii,
                                           part.joint_prismatic):
                    if m not in shared:
                        out[row, m] += 1.0 if prismatic else r
        return out

    def over_region(self, lo: np.ndarray, hi: np.ndarray):
        """W̄_S for the box: every object position at which some configuration
        of the box may be free (the union of its over cells)."""
        region = self.position_bound
        for i in self._disks:
            if region.is_empty:
                return region
            region = region.intersection(self.disk_region(i, lo, hi))
        for i in range(len(self.vr.parts)):
            if region.is_empty:
                return region
            possible = self.possible_region(i, lo, hi)
            if possible is not None:
                region = region.intersection(possible)
        return region

    def under_region(self, lo: np.ndarray, hi: np.ndarray):
        """W̲_S for the box: the object positions safe for every configuration
        of the box (self-collision aside: see self_collision_status)."""
        region = self.safe_region(0, lo, hi)
        for i in range(1, len(self.vr.parts)):
            if region.is_empty:
                break
            region = region.intersection(self.safe_region(i, lo, hi))
        return region

    def box_may_hold(self, lo: np.ndarray, hi: np.ndarray, points: np.ndarray,
                     room: np.ndarray | None = None) -> bool:
        """Whether every part's over-approximation on the box, placed at each
        of ``points`` (n, 2: object positions, m), lies strictly inside the
        free workspace: exactly whether every point lies in the box's under
        region (Eq. 8), without computing the region (a test, not a cell:
        whether the points share one component is not known). With ``room``
        (n,: m) each point must also lie that far inside the region (as in
        :meth:`box_keeps_clear`)."""
        # The part that failed last first: boxes tried one after another (a
        # reach searched by doubling) tend to fail on the same part, and a
        # part's over-approximation costs a sampling of it.
        order = [self._last_failed, *(i for i in range(len(self.vr.parts))
                                      if i != self._last_failed)]
        for i in order:
            verts = np.asarray(self.over(i, lo, hi).exterior.coords)
            placed = shapely.polygons(verts[None, :, :] + points[:, None, :])
            if not shapely.contains_properly(self.free, placed).all() or (
                    room is not None and
                    (shapely.distance(self._free_boundary, placed) < room).any()):
                self._last_failed = i
                return False
        return True

    def box_keeps_clear(self, lo: np.ndarray, hi: np.ndarray, point: np.ndarray,
                        distance: float) -> bool:
        """Whether the object position ``point`` (2,) lies at least
        ``distance`` m inside the box's under region: every part's
        over-approximation placed there is inside the free workspace and that
        far from its boundary (the disk of that radius about the point is in
        W ⊖ O exactly when O grown by it is in W)."""
        for i in range(len(self.vr.parts)):
            placed = shapely.polygons(np.asarray(self.over(i, lo, hi).exterior.coords) + point)
            if not (shapely.contains_properly(self.free, placed)
                    and shapely.distance(self._free_boundary, placed) >= distance):
                return False
        return True

    def under_region_within(self, lo: np.ndarray, hi: np.ndarray, window: tuple):
        """W̲_S for the box with the free workspace clipped to ``window``
        (minx, miny, maxx, maxy, m): a subset of :meth:`under_region`, exact
        farther than the system's radius inside the window, at a cost that
        depends on the obstacles near it only (empty where it holds none)."""
        erode = self._pieces_erosion_in(window)
        if erode is None:
            return Polygon()
        region = erode(self.over(0, lo, hi))
        for i in range(1, len(self.vr.parts)):
            if region.is_empty:
                break
            region = region.intersection(erode(self.over(i, lo, hi)))
        return region

    def _pieces_erosion_in(self, window: tuple) -> Callable[[Polygon], shapely.Geometry] | None:
        """As :meth:`_erosion_in`, from the workspace's pieces (WorkspaceErosion):
        the boundary clipped to the window and the obstacles that meet it,
        the same set at the cost of a few convex polygons per obstacle. None
        where the window holds no free workspace; the swept edges where the
        clipped boundary is not one polygon."""
        rect = rectangle(*window)
        inner = Polygon(self.scenario.workspace.boundary).intersection(rect)
        if inner.is_empty:
            return None
        if not isinstance(inner, Polygon):
            return self._erosion_in(window)
        obstacles = self.scenario.workspace.obstacles
        near = shapely.intersects(self._obstacle_shapes, rect)
        return WorkspaceErosion(np.asarray(inner.exterior.coords)[:-1],
                                [o for o, hit in zip(obstacles, near) if hit])

    def _erosion_in(self, window: tuple | None) -> Callable[[Polygon], shapely.Geometry] | None:
        """W ⊖ (a convex part) with W clipped to ``window`` (None: the whole
        free workspace), or None where the window holds no free workspace."""
        if window is None:
            return self.erode
        pieces = polygons_of(self.free.intersection(rectangle(*window)))
        if not pieces:
            return None
        free = MultiPolygon(pieces)
        return partial(erode_by_convex, free, boundary_edges(free))

    def under_region_holding(self, lo: np.ndarray, hi: np.ndarray, points: np.ndarray,
                             window: tuple | None = None):
        """W̲_S for the box if it holds every one of ``points`` (n, 2: object
        positions, m), else None, found out part by part (most boxes that
        fail, fail on the first parts). With ``window`` (minx, miny, maxx,
        maxy, m) the free workspace is clipped to it first: a subset of
        W̲_S (the window's edge counts as a wall), exact farther than the
        system's radius inside it, at a cost that depends on the obstacles
        near the window only, however large the floor. Not cached."""
        erode = self._erosion_in(window)
        if erode is None:
            return None
        region = None
        for i in range(len(self.vr.parts)):
            safe = erode(self.over(i, lo, hi))
            if not shapely.intersects_xy(safe, points[:, 0], points[:, 1]).all():
                return None
            region = safe if region is None else region.intersection(safe)
        return region
