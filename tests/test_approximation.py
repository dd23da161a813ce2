"""The footprint approximations against brute force: the over-approximation
contains densely sampled footprints of the slice, the under-approximation lies
inside each of them; the Minkowski difference is exact."""

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from scenario_fixtures import SCENARIOS
from transport_common.footprint import placed_polygons
from transport_common.scenario import Configuration, load_scenario
from transport_planner.approximation import (
    _hull_sample_counts,
    build_virtual_robot,
    centre_footprints,
    disk_centre_hull,
    inscribed_disk,
    over_part,
    over_part_pieces,
    sample_part,
    under_part,
)
from transport_planner.cell_geometry import CellGeometry
from transport_planner.freespace import boundary_edges, dilate_by_convex, erode_by_convex


@pytest.fixture(scope='module', params=['warehouse', 'three_robots', 'corridor_infeasible'])
def vr(request):
    return build_virtual_robot(load_scenario(SCENARIOS / f'{request.param}.yaml'))


def _random_box(vr, rng, with_theta=True):
    lo, hi = vr.lower.copy(), vr.upper.copy()
    for d in range(vr.n_params):
        w = (vr.upper[d] - vr.lower[d]) * rng.choice([0.05, 0.15, 0.4])
        a = rng.uniform(vr.lower[d], vr.upper[d] - w)
        lo[d], hi[d] = a, a + w
    return lo, hi


def _dense_footprints(vr, part, lo, hi, n, rng, with_theta=True):
    """Footprints of ``part`` at n random configurations of the box and at its corners."""
    s = vr.scenario
    qs = [rng.uniform(lo, hi) for _ in range(n)] + [lo.copy(), hi.copy()]
    out = []
    for q in qs:
        theta = q[0] if with_theta else 0.0
        joints, k = [], 1
        for r in s.robots:
            joints.append(tuple(q[k:k + r.n_joints]))
            k += r.n_joints
        out.append(placed_polygons(s, Configuration(0.0, 0.0, theta, tuple(joints)))[part.name])
    return out


def test_over_contains_and_under_is_inside_sampled_footprints(vr):
    rng = np.random.default_rng(7)
    for trial in range(6):
        lo, hi = _random_box(vr, rng)
        for part in vr.parts:
            over = over_part(vr, part, lo, hi, 0.0)
            under = under_part(vr, part, lo, hi, 0.0)
            for fp in _dense_footprints(vr, part, lo, hi, 150, rng):
                assert over.buffer(1e-9).covers(fp), (part.name, lo, hi)
                if under is not None:
                    assert fp.buffer(1e-9).covers(under), (part.name, lo, hi)


def test_object_frame_approximations_for_self_collision(vr):
    rng = np.random.default_rng(11)
    for trial in range(4):
        lo, hi = _random_box(vr, rng)
        for part in vr.parts:
            over = over_part_pieces(vr, part, lo, hi)
            under = under_part(vr, part, lo, hi, 0.0, with_theta=False)
            for fp in _dense_footprints(vr, part, lo, hi, 100, rng, with_theta=False):
                assert over.buffer(1e-9).covers(fp)
                if under is not None:
                    assert fp.buffer(1e-9).covers(under)


def _vertices_at(vr, part, q, with_theta=True):
    """The part's vertices (k, 2) at configuration q, object at the origin."""
    return sample_part(vr, part, q, q, 1.0, 1, 1, with_theta).vertices[0, 0]


def _object_frame_polygon(vr, part, q):
    """The part's footprint at configuration q in the object frame."""
    return Polygon(_vertices_at(vr, part, q, with_theta=False))


def test_the_second_order_hull_bound_holds_with_few_samples(vr):
    # The hull's bound is sum r h^2 / 8 (interpolation error), not the grid's
    # sum r h / 2: with two to four samples a parameter on wide boxes, every
    # vertex of every configuration stays within it of the samples' hull,
    # and the bound is far below the first-order one.
    rng = np.random.default_rng(17)
    for trial in range(6):
        lo, hi = _random_box(vr, rng)
        for part in vr.parts:
            smp = sample_part(vr, part, lo, hi, 0.05, 64, 4, count_rule=_hull_sample_counts)
            hull = shapely.convex_hull(shapely.multipoints(smp.vertices.reshape(-1, 2)))
            assert smp.hull_beta <= smp.beta
            for _ in range(120):
                q = rng.uniform(lo, hi)
                d = shapely.distance(hull, shapely.points(_vertices_at(vr, part, q)))
                assert (d <= smp.hull_beta + 1e-9).all(), (part.name, lo, hi, q)


def test_centre_footprints_and_the_pair_motion_bound(vr):
    # centre_footprints are the parts at the box's centre joints; the
    # distance of two parts that must not overlap changes over the box by
    # at most the pair's bound (joints they share move them together).
    geo = CellGeometry(vr.scenario, 0.03)
    rng = np.random.default_rng(19)
    shared = 0
    for trial in range(6):
        lo, hi = _random_box(vr, rng)
        centres = centre_footprints(vr, lo, hi)
        mid = 0.5 * (lo + hi)
        for part, centre in zip(vr.parts, centres):
            assert np.allclose(centre, _vertices_at(vr, part, mid, with_theta=False))
        bounds = geo._pair_motion @ (0.5 * (hi - lo))
        for (i, j), bound in zip(geo.part_pairs, bounds):
            a, b = vr.parts[i], vr.parts[j]
            shared += bool(set(a.joint_params) & set(b.joint_params))
            gap = Polygon(centres[i]).distance(Polygon(centres[j]))
            for _ in range(20):
                q = rng.uniform(lo, hi)
                d = _object_frame_polygon(vr, a, q).distance(_object_frame_polygon(vr, b, q))
                assert abs(d - gap) <= bound + 1e-9, (a.name, b.name, q)
    assert shared > 0 or vr.scenario.robots[0].n_joints < 2


def test_pairs_told_apart_cheaply_never_overlap(vr):
    # The cheap self-collision test leaves out only pairs that cannot overlap.
    geo = CellGeometry(vr.scenario, 0.03)
    rng = np.random.default_rng(23)
    left_out = 0
    for trial in range(20):
        lo, hi = _random_box(vr, rng)
        near = set(geo._pairs_near(lo, hi))
        for i, j in geo.part_pairs:
            if (i, j) in near:
                continue
            left_out += 1
            for _ in range(20):
                q = rng.uniform(lo, hi)
                a = _object_frame_polygon(vr, vr.parts[i], q)
                b = _object_frame_polygon(vr, vr.parts[j], q)
                assert not a.intersects(b), (vr.parts[i].name, vr.parts[j].name, q)
    assert left_out > 0


def test_margin_grows_both_approximations(vr):
    rng = np.random.default_rng(3)
    lo, hi = _random_box(vr, rng)
    part = vr.parts[0]
    assert over_part(vr, part, lo, hi, 0.1).area > over_part(vr, part, lo, hi, 0.0).area
    narrow_lo, narrow_hi = lo.copy(), lo.copy() + 1e-3
    under0 = under_part(vr, part, narrow_lo, narrow_hi, 0.0)
    under1 = under_part(vr, part, narrow_lo, narrow_hi, 0.1)
    assert under0 is not None and under1.area > under0.area


def test_minkowski_difference_is_exact():
    scenario = load_scenario(SCENARIOS / 'warehouse.yaml')
    free = scenario.workspace.free
    edges = boundary_edges(free)
    part = Polygon([(-0.3, -0.2), (0.5, -0.1), (0.4, 0.3), (-0.2, 0.25)])
    region = erode_by_convex(free, edges, part)
    rng = np.random.default_rng(5)
    minx, miny, maxx, maxy = free.bounds
    inside = outside = 0
    for _ in range(3000):
        p = (rng.uniform(minx, maxx), rng.uniform(miny, maxy))
        placed = shapely.affinity.translate(part, *p)
        fits = free.contains(placed)
        pt = shapely.Point(p)
        if region.contains(pt):
            assert fits
            inside += 1
        elif not region.boundary.distance(pt) < 1e-9:
            assert not free.contains_properly(placed)
            outside += 1
    assert inside > 100 and outside > 100


def test_inscribed_disk_stays_inside_the_part_and_its_centre_inside_the_hull(vr):
    # The two facts the disk bound on over cells rests on: whatever the
    # configuration of the box, the part contains the disk about its centre,
    # and the centre lies in disk_centre_hull.
    rng = np.random.default_rng(13)
    for trial in range(5):
        lo, hi = _random_box(vr, rng)
        for part in vr.parts:
            disk = inscribed_disk(part)
            assert disk.radius > 0.0
            hull = disk_centre_hull(vr, disk, lo, hi).buffer(1e-9)
            for _ in range(60):
                q = rng.uniform(lo, hi)
                centre = sample_part(vr, disk.centre, q, q, 1.0, 1, 1).vertices.reshape(2)
                footprint = Polygon(sample_part(vr, part, q, q, 1.0, 1, 1).vertices[0, 0])
                c = shapely.Point(centre)
                assert hull.covers(c), (part.name, lo, hi, q)
                assert footprint.covers(c.buffer(disk.radius * (1 - 1e-9), quad_segs=16))


def test_minkowski_sum_with_a_convex_polygon_is_exact():
    free = load_scenario(SCENARIOS / 'warehouse.yaml').workspace.free
    region = free.buffer(-0.4, quad_segs=2)          # several components, with corners
    part = Polygon([(-0.3, -0.2), (0.5, -0.1), (0.4, 0.3), (-0.2, 0.25)])
    grown = dilate_by_convex(region, part)
    rng = np.random.default_rng(9)
    minx, miny, maxx, maxy = free.bounds
    inside = outside = 0
    for _ in range(3000):
        p = np.array([rng.uniform(minx, maxx), rng.uniform(miny, maxy)])
        # p is in region + part exactly when p - part meets region.
        reflected = Polygon(p - np.asarray(part.exterior.coords))
        pt = shapely.Point(p)
        if grown.boundary.distance(pt) < 1e-9:
            continue
        if grown.contains(pt):
            assert reflected.intersects(region)
            inside += 1
        else:
            assert not reflected.intersects(region)
            outside += 1
    assert inside > 100 and outside > 100


@pytest.mark.parametrize('boundary, obstacles', [
    ([(0, 0), (10, 0), (10, 8), (0, 8)], [[(4, 0), (5, 0), (5, 2), (4, 2)]]),   # convex pieces
    ([(0, 0), (10, 0), (10, 8), (5, 8), (5, 4), (0, 4)],   # an L-shaped room
     [[(2, 1), (3, 1), (3, 3), (2, 3)], [(6, 1), (9, 1), (9, 2), (7, 2), (7, 6), (6, 6)]]),
])
def test_the_workspace_erosion_is_the_edge_sweep_erosion(boundary, obstacles):
    """WorkspaceErosion (the pieces: a convex boundary's half-planes, convex
    obstacles' vertex sums) gives the same set as erode_by_convex (every
    boundary edge swept), for parts that do not hold the origin too."""
    from transport_planner.freespace import WorkspaceErosion
    free = Polygon(boundary).difference(shapely.union_all([Polygon(o) for o in obstacles]))
    erosion = WorkspaceErosion(np.array(boundary, float), [np.array(o, float) for o in obstacles])
    rng = np.random.default_rng(3)
    for _ in range(20):
        centre = rng.uniform(-1.5, 1.5, 2)
        part = shapely.convex_hull(shapely.multipoints(centre + rng.uniform(-0.6, 0.6, (7, 2))))
        expected = erode_by_convex(free, boundary_edges(free), part)
        got = erosion(part)
        assert got.symmetric_difference(expected).area < 1e-9 * max(expected.area, 1.0)
