"""Conservative over- and under-approximations of the footprint over a slice.

For a compound slice S (a box of object orientations theta and joint values q)
the paper needs (Eq. 6)

* the over-approximation  N̄(S) ⊇ ∪_{q∈S} N(q)   (every footprint of S inside it), and
* the under-approximation N̲(S) ⊆ ∩_{q∈S} N(q)   (inside every footprint of S).

Both must hold exactly, or the planner's guarantees are false. We work per
*part*: a convex piece of one component (the object, a base, a link;
non-convex shapes are triangulated). A part's pose relative to the object
depends only on the joints between it and the object (the virtual robot is a
tree rooted at the object, paper Fig. 3), and theta rotates everything about
the object's origin.

How each is computed, and why it is conservative
------------------------------------------------
Sample every relevant parameter m on a regular grid of its interval with
spacing Δ_m (end points included), so that any configuration q of the slice
has a sample s with |q_m - s_m| <= Δ_m / 2 in every coordinate. Move from s to
q one parameter at a time (all intermediate configurations stay in the box).
Changing a revolute parameter by δ rotates the part about that joint's pivot,
moving each of its points along a chord no longer than r·|δ|, where r bounds
the distance of the part's points from the pivot over the whole slice (a sum
of link lengths along the chain plus the part's radius, by the triangle
inequality). A prismatic joint moves points by exactly |δ|. Summing along the
chain, every point of the part at q lies within

    β = Σ_m r_m Δ_m / 2   (revolute and theta)  +  Σ_m Δ_m / 2   (prismatic)

of the same point at s.

* Over: N_part(q) ⊆ N_part(s) ⊕ disk(β) ⊆ conv(∪_s N_part(s)) ⊕ disk(β). The
  convex hull of the sampled vertices is exact for the union's hull; its
  dilation is circumscribed by a 32-sided polygon (supporting half-planes
  moved out by β), which contains the round one.
* Under: if x lies in N_part(s) ⊖ disk(β) (its β-ball inside the part at s),
  then x ∈ N_part(q): follow the pre-image y_t of x along the motion from s to
  q; while y_t stays in the part it is within β of x, hence inside the β-ball,
  hence strictly inside the part, so it can never leave it. So
  ∩_s (N_part(s) ⊖ β) ⊆ ∩_q N_part(q). For a convex part the erosion is the
  exact inward offset of its edges (half-plane clipping, below).
* The union over parts of the over-approximations is the over-approximation
  of the footprint; the union of the parts' under-approximations is inside
  the intersection (a valid, slightly smaller under-approximation).

The safety margin inflates both (mitre, i.e. outward, for the over; round
with inscribed arcs, i.e. inward, for the under), so that the planner plans
for the system grown by the margin.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.spatial import ConvexHull, QhullError
from shapely.geometry import Polygon

from transport_common.footprint import components, convex_pieces
from transport_common.kinematics import planar_robot_frames, robot_frames, se2
from transport_common.scenario import Scenario
from transport_planner.freespace import clip_halfplane

# Samples per parameter are chosen so that β stays below this (m), within the
# caps below; a finer grid only tightens the over-approximation.
OVER_BETA_TARGET = 0.01
OVER_MAX_SAMPLES = 6000
UNDER_MAX_PER_PARAM = 9
CIRCUMSCRIBED_SIDES = 32   # sides of the over-approximations' polygons
SWEEP_PIECES = 8           # sub-boxes of a self-collision over-approximation


@dataclass(frozen=True, eq=False)
class Part:
    """A convex piece of a component.

    ``params``: indices into the configuration vector (0 = theta, then the
    joints robot-major) that move the part relative to the object, and for
    each the bound ``radii`` on the distance of the part's points from that
    parameter's pivot (m; 0 with ``prismatic`` true means a translation)."""

    name: str
    component: int
    robot: int | None
    link: int | None
    vertices: np.ndarray       # (k, 2), counter-clockwise, in the component frame
    joint_params: tuple[int, ...]  # joint parameters on the chain (global indices)
    radius_theta: float        # bound on |point| about the object origin
    joint_radii: tuple[float, ...]
    joint_prismatic: tuple[bool, ...]


@dataclass(frozen=True, eq=False)
class VirtualRobot:
    """The system as the planner sees it: its parts and its parameter domains."""

    scenario: Scenario
    parts: tuple[Part, ...]
    joint_offsets: tuple[int, ...]   # global index of each robot's first joint
    lower: np.ndarray                # domain lower bounds: theta 0, joint limits
    upper: np.ndarray                # domain upper bounds: theta 2 pi, joint limits

    @property
    def n_params(self) -> int:
        return len(self.lower)

    @property
    def widths(self) -> np.ndarray:
        return self.upper - self.lower


def build_virtual_robot(scenario: Scenario) -> VirtualRobot:
    """The parts of the system with their chains and radius bounds."""
    offsets, n = [], 1
    for robot in scenario.robots:
        offsets.append(n)
        n += robot.n_joints
    lower = [0.0] + [j.limits[0] for r in scenario.robots for j in r.arm.joints]
    upper = [2.0 * math.pi] + [j.limits[1] for r in scenario.robots for j in r.arm.joints]

    parts = []
    for ci, comp in enumerate(components(scenario)):
        for vertices in convex_pieces(comp.shape):
            radius = float(np.max(np.linalg.norm(vertices, axis=1)))
            if comp.robot is None:
                parts.append(Part(comp.name, ci, None, None, vertices, (), radius, (), ()))
                continue
            robot = scenario.robots[comp.robot]
            n_links = len(robot.arm.links)
            first_link = 0 if comp.link is None else comp.link
            # Joints between the part and the object: first_link .. n_links - 2.
            chain = tuple(range(first_link, n_links - 1))
            # Distance from the origin of link m+1 (pivot of joint m) to the part's
            # frame origin, by the triangle inequality along the chain.
            seg = []
            for m in range(n_links - 1):
                joint = robot.arm.joints[m]
                ext = max(abs(joint.limits[0]), abs(joint.limits[1])) if not joint.revolute else 0.0
                seg.append(robot.arm.links[m].length + ext)
            to_frame = 0.0 if comp.link is not None else math.hypot(*robot.arm.mount[:2])
            radii = []
            for m in chain:
                # Pivot m -> link m origin -> ... -> link first_link origin (-> base origin).
                radii.append(sum(seg[first_link:m + 1]) + to_frame + radius)
            grasp_reach = math.hypot(*robot.grasp[:2]) + robot.arm.links[-1].length
            radius_theta = grasp_reach + sum(seg[first_link:]) + to_frame + radius
            parts.append(Part(
                comp.name, ci, comp.robot, comp.link, vertices,
                tuple(offsets[comp.robot] + m for m in chain), radius_theta, tuple(radii),
                tuple(not robot.arm.joints[m].revolute for m in chain)))
    return VirtualRobot(scenario, tuple(parts), tuple(offsets), np.array(lower),
                        np.array(upper))


# ---------------------------------------------------------------------------
# Sampling


def _grid(lo: float, hi: float, n: int) -> tuple[np.ndarray, float]:
    """n samples of [lo, hi] (end points included) and the half spacing."""
    if hi - lo <= 0.0 or n <= 1:
        return np.array([0.5 * (lo + hi)]), 0.5 * (hi - lo)
    return np.linspace(lo, hi, n), 0.5 * (hi - lo) / (n - 1)


def _sample_counts(widths: list[float], radii: list[float], prismatic: list[bool],
                   beta_target: float, max_total: int, max_each: int) -> list[int]:
    """Samples per parameter so that Σ r_m Δ_m / 2 stays near ``beta_target``."""
    k = max(1, len(widths))
    counts = []
    for w, r, p in zip(widths, radii, prismatic):
        scale = 1.0 if p else r
        need = scale * w / (2.0 * beta_target / k) + 1.0 if w > 0 else 1.0
        counts.append(int(min(max_each, max(2 if w > 0 else 1, math.ceil(need)))))
    while math.prod(counts) > max_total:
        i = int(np.argmax(counts))
        counts[i] = max(2, int(counts[i] * 0.8))
        if all(c <= 2 for c in counts):
            break
    return counts


def _hull_sample_counts(widths: list[float], radii: list[float], prismatic: list[bool],
                        target: float, max_total: int, max_each: int) -> list[int]:
    """Samples per parameter so that the hull bound Σ r_m Δ_m² / 8 (second
    order: see the module's docstring) stays near ``target``; a slide needs
    only its end points (points move linearly along it)."""
    k = max(1, len(widths))
    counts = []
    for w, r, p in zip(widths, radii, prismatic):
        if w <= 0.0:
            counts.append(1)
        elif p:
            counts.append(2)
        else:
            need = w * math.sqrt(r / (8.0 * target / k)) + 1.0
            counts.append(int(min(max_each, max(2, math.ceil(need)))))
    while math.prod(counts) > max_total and max(counts) > 2:
        i = int(np.argmax(counts))
        counts[i] = max(2, int(counts[i] * 0.8))
    return counts


def placed_vertices(vr: VirtualRobot, part: Part, q_samples: np.ndarray) -> np.ndarray:
    """Part vertices in the object frame (theta = 0) for joint samples of its
    robot (n, N_A - 1): (n, k, 2)."""
    if part.robot is None:
        return part.vertices[None, :, :]
    robot = vr.scenario.robots[part.robot]
    base, links = planar_robot_frames(robot, np.complex128(1.0), np.complex128(0.0), q_samples)
    r, t = base if part.link is None else links[part.link]
    w = r[:, None] * (part.vertices[:, 0] + 1j * part.vertices[:, 1]) + t[:, None]
    return np.stack([w.real, w.imag], axis=-1)


def centre_footprints(vr: VirtualRobot, lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    """Every part's vertices (k, 2) in the object frame (theta = 0) at the
    box's centre joints: one forward kinematics per robot."""
    mid = 0.5 * (np.asarray(lo, float) + np.asarray(hi, float))
    frames = []
    for r, robot in enumerate(vr.scenario.robots):
        off = vr.joint_offsets[r]
        frames.append(robot_frames(robot, se2(0.0, 0.0, 0.0), mid[None, off:off + robot.n_joints]))
    out = []
    for part in vr.parts:
        if part.robot is None:
            out.append(part.vertices)
            continue
        f = frames[part.robot]
        T = (f.base if part.link is None else f.links[part.link])[0]
        out.append(part.vertices @ T[:2, :2].T + T[:2, 2])
    return out


@dataclass(frozen=True)
class PartSamples:
    """Vertices of a part over a sample grid of a slice: (n_theta, n_q, k, 2),
    world orientation applied, object at the origin; ``beta`` is the bound on
    the distance of any configuration's points from the nearest sample's."""

    vertices: np.ndarray
    beta: float
    hull_beta: float   # bound on the distance of any configuration's points from the samples' hull
    counts: tuple[int, ...] = ()   # samples per parameter (theta first if sampled), grid order


def sample_part(vr: VirtualRobot, part: Part, lo: np.ndarray, hi: np.ndarray,
                beta_target: float, max_total: int, max_each: int,
                with_theta: bool = True, count_rule=_sample_counts) -> PartSamples:
    """Sample ``part`` over the box [lo, hi] (global parameter vectors), as
    many samples per parameter as ``count_rule`` asks for ``beta_target``
    (_sample_counts: the first-order bound β, for the under-approximations;
    _hull_sample_counts: the second-order one, for hulls).

    With ``with_theta`` false the object frame is used (theta fixed at 0), as
    for self-collision, which theta cannot change."""
    widths = [hi[m] - lo[m] for m in part.joint_params]
    radii = list(part.joint_radii)
    prism = list(part.joint_prismatic)
    if with_theta:
        widths = [hi[0] - lo[0]] + widths
        radii = [part.radius_theta] + radii
        prism = [False] + prism
    counts = count_rule(widths, radii, prism, beta_target, max_total, max_each)
    grids, beta, hull_beta = [], 0.0, 0.0
    dims = ([0] if with_theta else []) + list(part.joint_params)
    for m, r, p, n in zip(dims, radii, prism, counts):
        g, half = _grid(lo[m], hi[m], n)
        grids.append(g)
        beta += (1.0 if p else r) * half  # chord <= r * angle; a slide moves by its length
        if len(g) > 1:      # interpolation error (2 half)^2 / 8 times |d2p/dq2| <= r
            hull_beta += 0.0 if p else 0.5 * r * half * half
        else:
            hull_beta += (1.0 if p else r) * half
    theta_grid = grids.pop(0) if with_theta else np.array([0.0])
    if part.robot is None:
        q_samples = np.zeros((1, 0))
    else:
        robot = vr.scenario.robots[part.robot]
        off = vr.joint_offsets[part.robot]
        # Joints off the part's chain do not move it: hold them at their middle.
        base_q = np.array([0.5 * (lo[off + j] + hi[off + j]) for j in range(robot.n_joints)])
        mesh = np.meshgrid(*grids, indexing='ij') if grids else []
        n_q = mesh[0].size if grids else 1
        q_samples = np.tile(base_q, (n_q, 1))
        for g, m in zip(mesh, part.joint_params):
            q_samples[:, m - off] = g.ravel()
    verts = placed_vertices(vr, part, q_samples)             # (n_q, k, 2)
    c, s = np.cos(theta_grid), np.sin(theta_grid)
    R = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)  # (n_t, 2, 2)
    rotated = np.einsum('tij,nkj->tnki', R, verts)
    return PartSamples(vertices=rotated, beta=beta, hull_beta=hull_beta, counts=tuple(counts))


# ---------------------------------------------------------------------------
# The two approximations of one part


def _mitre_grow(poly: Polygon, distance: float) -> Polygon:
    """Outward offset containing the round dilation (for over-approximations)."""
    if distance <= 0.0:
        return poly
    return poly.buffer(distance, join_style='mitre', mitre_limit=10.0)


def _round_grow_outside(poly: Polygon, distance: float, quad_segs: int = 4) -> Polygon:
    """Dilation containing the round one, close to it at corners too (where
    a mitre offset pokes out by up to (sqrt 2 - 1) distance at a right
    angle): GEOS's round joins are chords of arcs of at most pi / (2
    quad_segs), whose nearest points are cos(pi / (4 quad_segs)) of the
    radius from the corner, so growing by distance / cos(...) keeps every
    chord outside the round dilation."""
    if distance <= 0.0:
        return poly
    return poly.buffer(distance / math.cos(math.pi / (4 * quad_segs)), quad_segs=quad_segs,
                       join_style='round')


def _round_grow_inside(poly: Polygon, distance: float) -> Polygon:
    """Dilation contained in the round one (inscribed arcs; for under-approximations)."""
    if distance <= 0.0 or poly.is_empty:
        return poly
    return poly.buffer(distance, quad_segs=8, join_style='round')


def circumscribed(points: np.ndarray, grow: float, n_directions: int = CIRCUMSCRIBED_SIDES
                  ) -> Polygon:
    """A convex polygon of at most ``n_directions`` sides containing the
    points' hull grown by ``grow``: the intersection of the supporting
    half-planes u·x <= max(u·p) + grow at evenly spaced directions u. Every
    point within ``grow`` of the hull satisfies each of them, so it contains
    the round dilation; its sides touch it, so it stays tight (for a sweep of
    radius R the gap is at most R (1 / cos(pi / n) - 1), 4.8 mm for R = 1 m
    at n = 32). Few vertices keep the Minkowski differences cheap."""
    angles = 2.0 * math.pi * np.arange(n_directions) / n_directions
    u = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    h = (points @ u.T).max(axis=0) + grow
    # Vertex between consecutive supporting lines u_i·x = h_i and u_j·x = h_j.
    j = np.roll(np.arange(n_directions), -1)
    det = u[:, 0] * u[j, 1] - u[:, 1] * u[j, 0]
    vx = (h * u[j, 1] - h[j] * u[:, 1]) / det
    vy = (u[:, 0] * h[j] - u[j, 0] * h) / det
    return Polygon(np.stack([vx, vy], axis=1))


QHULL_ABOVE = 128   # points: fewer go to GEOS, whose call costs a quarter of scipy's


def _hull(points: np.ndarray):
    """The convex hull of points (n, 2). Most calls have a few dozen points
    (a small box's samples: median 8 while a witness is certified), where
    GEOS's hull is four times faster than building scipy's ConvexHull; for
    thousands of samples qhull on the array is (no shapely point objects),
    and GEOS takes the degenerate sets qhull refuses (collinear points).
    Both return input points: the hull is exact either way."""
    if len(points) <= QHULL_ABOVE:
        return shapely.convex_hull(shapely.multipoints(points))
    try:
        return Polygon(points[ConvexHull(points).vertices])
    except QhullError:
        return shapely.convex_hull(shapely.multipoints(points))


def over_part(vr: VirtualRobot, part: Part, lo, hi, margin: float,
              with_theta: bool = True) -> Polygon:
    """Convex polygon containing the part's footprint at every configuration
    of the box (object at the origin), grown by ``margin``: the sampled
    vertices' hull, grown by the sampling bound and the margin, circumscribed."""
    smp = sample_part(vr, part, lo, hi, OVER_BETA_TARGET, OVER_MAX_SAMPLES, 4096, with_theta,
                      _hull_sample_counts)
    points = smp.vertices.reshape(-1, 2)
    hull = _hull(points)
    if isinstance(hull, Polygon) and len(hull.exterior.coords) <= 2 * CIRCUMSCRIBED_SIDES + 1:
        # Few vertices already (a small box: nearly the part itself): the
        # hull's own round offset is nearly exact, where a circumscribed
        # polygon would give away up to R (1 / cos(pi / n) - 1) near corners.
        return _round_grow_outside(hull, smp.hull_beta + margin)
    return circumscribed(points, smp.hull_beta + margin)


def over_part_pieces(vr: VirtualRobot, part: Part, lo, hi, pieces: int = SWEEP_PIECES,
                     with_theta: bool = False) -> Polygon:
    """Like :func:`over_part` without the margin, but the union of the hulls
    of ``pieces`` consecutive sub-boxes along the parameter that sweeps the
    part furthest: tighter where the sweep is not convex (a base turning
    about its arm's joint), used for self-collision. One sampling of the
    whole box, its grid split at sample points, so that the second-order
    bound holds in each piece; the union is grown by it (round, outside)."""
    dims = ([0] if with_theta else []) + list(part.joint_params)
    radii = ([part.radius_theta] if with_theta else []) + list(part.joint_radii)
    prism = ([False] if with_theta else []) + list(part.joint_prismatic)
    reach = [(1.0 if p else r) * (hi[d] - lo[d]) for d, r, p in zip(dims, radii, prism)]
    if not reach or max(reach) <= 0.0:
        return over_part(vr, part, lo, hi, 0.0, with_theta)
    axis = int(np.argmax(reach))

    def counts(*args) -> list[int]:
        out = _hull_sample_counts(*args)
        out[axis] = pieces * max(1, math.ceil((out[axis] - 1) / pieces)) + 1
        return out                       # piece boundaries on samples
    smp = sample_part(vr, part, lo, hi, OVER_BETA_TARGET, OVER_MAX_SAMPLES, 4096, with_theta,
                      counts)
    grid = smp.vertices.reshape(*smp.counts, *smp.vertices.shape[-2:])
    step = (smp.counts[axis] - 1) // pieces
    hulls = [_hull(np.take(grid, np.arange(a * step, (a + 1) * step + 1), axis=axis)
                   .reshape(-1, 2)) for a in range(pieces)]
    return _round_grow_outside(shapely.union_all(hulls), smp.hull_beta)


def clip_convex(poly: np.ndarray, normals: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Intersect convex polygon ``poly`` (k, 2) with half-planes n·x <= c.

    Only half-planes that cut the current polygon matter (the others contain
    it), so it is cut by the most violated one until none is violated: the
    same intersection as cutting by all of them in turn, with as many cuts
    as the result has edges, not as many as there are half-planes. A cut
    point may lie round-off outside its own line, so violations below 1e-12 m
    (far below any geometry here) end the cutting."""
    while len(poly):
        violation = (poly @ normals.T - offsets).max(axis=0)   # per half-plane
        worst = int(np.argmax(violation))
        if violation[worst] <= 1e-12:
            break
        poly = clip_halfplane(poly, normals[worst], offsets[worst])
    return poly


def _halfplanes(vertices: np.ndarray, inset: float) -> tuple[np.ndarray, np.ndarray]:
    """Half-planes n·x <= c of counter-clockwise convex polygons (..., k, 2),
    each edge moved inward by ``inset``: normals (m, 2) and offsets (m,)."""
    a = vertices.reshape(-1, *vertices.shape[-2:])
    e = np.roll(a, -1, axis=1) - a
    length = np.linalg.norm(e, axis=2)
    keep = length > 1e-15
    n = np.stack([e[..., 1], -e[..., 0]], axis=-1)[keep] / length[keep][:, None]  # outward
    c = np.einsum('ij,ij->i', n, a[keep]) - inset
    return n, c


def under_part(vr: VirtualRobot, part: Part, lo, hi, margin: float,
               with_theta: bool = True) -> Polygon | None:
    """Convex polygon inside the part's footprint at every configuration of
    the box, grown (inward-safely) by ``margin``; None when empty."""
    smp = sample_part(vr, part, lo, hi, 1e-3, UNDER_MAX_PER_PARAM ** 3, UNDER_MAX_PER_PARAM,
                      with_theta)
    samples = smp.vertices.reshape(-1, *smp.vertices.shape[-2:])  # (n, k, 2)
    normals, offsets = _halfplanes(samples, smp.beta)
    poly = clip_convex(samples[0], normals, offsets)
    if len(poly) < 3:
        return None
    out = Polygon(poly)
    if out.area <= 1e-12:
        return None
    return _round_grow_inside(out, margin)


# ---------------------------------------------------------------------------
# Where a part's inscribed disk can be


@dataclass(frozen=True)
class InscribedDisk:
    """A disk inside a part, whatever the configuration: its centre as a
    one-point :class:`Part` (same chain and radius bounds as the part, so the
    sampling bounds hold for it) and its radius (m)."""

    centre: Part
    radius: float


def inscribed_disk(part: Part) -> InscribedDisk:
    """The part's largest inscribed disk (GEOS's maximum inscribed circle: the
    radius is the centre's distance to the boundary, so the disk is inside)."""
    line = shapely.maximum_inscribed_circle(Polygon(part.vertices))
    centre = np.asarray(line.coords[0])
    radius = float(Polygon(part.vertices).exterior.distance(shapely.Point(centre)))
    point = Part(part.name, part.component, part.robot, part.link, centre[None, :],
                 part.joint_params, part.radius_theta, part.joint_radii, part.joint_prismatic)
    return InscribedDisk(point, radius)


def disk_centre_hull(vr: VirtualRobot, disk: InscribedDisk, lo, hi) -> Polygon:
    """Convex polygon containing every position of the disk's centre over the
    box (object at the origin, world orientation): the hull of the sampled
    centres grown (mitre) by the sampling bound β."""
    smp = sample_part(vr, disk.centre, lo, hi, OVER_BETA_TARGET, OVER_MAX_SAMPLES, 4096,
                      count_rule=_hull_sample_counts)
    return circumscribed(smp.vertices.reshape(-1, 2), smp.hull_beta + 1e-9, 16)

