"""The middle route (transport_robot/middle_route.py; docs/method.md,
"Middle route"): through the middle of ways, every segment in the region,
to the target; none where the grid finds no way; and the position law
following it reaches its target without leaving the region."""
from __future__ import annotations

import numpy as np
import pytest
from shapely import unary_union
from shapely.geometry import LineString, Point, box

from transport_robot.controller import ControlGains
from transport_robot.governor import PositionLaw
from transport_robot.middle_route import MiddleRoutes

ROOM = box(0.0, 0.0, 9.0, 5.0).difference(box(4.1, 1.7, 4.9, 3.3))   # a pillar in the way
CAP = 0.5


def _in_region(region, route) -> bool:
    points = route.points
    return all(region.covers(LineString([a, b])) for a, b in zip(points, points[1:]))


def test_the_route_passes_a_pillar_through_the_middle_of_the_gap():
    routes = MiddleRoutes.build(ROOM, (8.0, 2.5), CAP)
    assert routes is not None
    route = routes.route((1.0, 2.5))
    assert route is not None and np.allclose(route.points[-1], (8.0, 2.5))
    assert np.allclose(route.points[0], (1.0, 2.5))
    assert _in_region(ROOM, route)
    line = LineString(route.points)
    # Beside the pillar (x 4.1-4.9) the gap to the wall is 1.7 m wide: the way
    # keeps at least a quarter of it from either side (the cap, 0.5 m, from the pillar).
    beside = line.intersection(box(4.1, 0.0, 4.9, 5.0))
    pillar = box(4.1, 1.7, 4.9, 3.3)
    wall = ROOM.exterior
    assert beside.distance(pillar) >= 0.25 * 1.7 - 0.05
    assert beside.distance(wall) >= 0.25 * 1.7 - 0.05


def test_a_corridor_is_followed_along_its_middle():
    corridor = box(0.0, 0.0, 6.0, 0.3)
    routes = MiddleRoutes.build(corridor, (5.9, 0.05), CAP)
    assert routes is not None
    route = routes.route((0.1, 0.25))
    assert route is not None
    line = LineString(route.points)
    middle = line.intersection(box(1.0, 0.0, 5.0, 0.3))
    ys = np.asarray(middle.coords)[:, 1]
    assert np.all(np.abs(ys - 0.15) <= 0.03), ys


def test_a_detour_through_a_wider_way_is_not_taken():
    # A 0.3 m corridor straight to the target, or a 1 m one round a 20 m
    # loop: the middle way takes the loop, more than twice as long as the
    # fastest way, so the route is the fastest, through the corridor.
    hall = box(0.0, 0.0, 10.0, 6.0).difference(box(1.0, 0.3, 9.0, 5.0))
    routes = MiddleRoutes.build(hall, (9.5, 0.15), 1.0, free_clearance=0.17)
    assert routes is not None
    route = routes.route((0.5, 0.15))
    assert route is not None and _in_region(hall, route)
    assert route.length < 1.5 * 9.0
    assert LineString(route.points).intersection(box(4.0, 0.0, 6.0, 6.0)).bounds[3] < 0.3


def test_a_way_narrower_than_the_grid_gives_no_route():
    # Two rooms joined by a 1 cm slit: the grid (2 cm at least) has no node in it.
    rooms = box(0.0, 0.0, 2.0, 2.0).union(box(2.0, 0.995, 3.0, 1.005)).union(
        box(3.0, 0.0, 5.0, 2.0))
    routes = MiddleRoutes.build(rooms, (4.0, 1.0), CAP)
    assert routes is not None
    assert routes.route((1.0, 1.0)) is None
    assert routes.route((3.5, 0.5)) is not None


def test_a_neck_narrower_than_a_large_region_s_grid_gets_a_finer_one():
    # A 60 m dock whose way to the target runs through a 0.2 m neck: the
    # region's grid (0.3 m, from its area) has no node in it; given the
    # planned entry, the grid is made finer until it has (a dock into an aisle).
    dock = box(0.0, 0.0, 60.0, 60.0).union(box(60.0, 30.15, 66.0, 30.35)).union(
        box(66.0, 25.0, 72.0, 35.0))
    coarse = MiddleRoutes.build(dock, (70.0, 30.0), CAP)
    assert coarse is not None and coarse.route((10.0, 30.0)) is None
    fine = MiddleRoutes.build(dock, (70.0, 30.0), CAP, entry=(10.0, 30.0))
    assert fine is not None and fine.spacing < coarse.spacing
    route = fine.route((10.0, 30.0))
    assert route is not None and _in_region(dock, route)


def _drive_to_target(law, region, entry, dt: float, duration: float, check_every: int) -> None:
    """A point mass (1 kg) driven by ``law`` from ``entry``: fails if it
    leaves ``region`` (checked every ``check_every`` steps) or is not at
    rest at the target within ``duration`` s."""
    p, v = np.array(entry, float), np.zeros(2)
    gov = p.copy()
    for i in range(int(round(duration / dt))):
        gov, _ = law.governor_step(gov, p, v, dt)
        v = v + dt * law.force(1.0, gov, p, v)
        p = p + dt * v
        if i % check_every == 0:
            assert region.covers(Point(*p)), f'left the region at {p}'
        if np.linalg.norm(p - law.target) < 0.01 and np.linalg.norm(v) < 0.01:
            return
    pytest.fail(f'{np.linalg.norm(p - law.target):.3f} m from the target after {duration} s, '
                f'at {p}')


@pytest.mark.parametrize('entry', [(1.0, 2.5), (0.3, 0.3), (4.5, 1.2), (4.5, 4.7)])
def test_the_position_law_on_the_middle_route_reaches_the_target(entry):
    gains = ControlGains.from_parameters({'governor_middle_cap': CAP}).governor
    target = np.array([8.0, 2.5])
    law = PositionLaw(ROOM, target, gains, entry=np.array(entry))
    assert law.middle_route is not None
    _drive_to_target(law, ROOM, entry, dt=0.001, duration=40.0, check_every=10)


def test_the_position_law_follows_a_bent_way_three_centimetres_wide():
    # Two rooms joined by an L-shaped way 3 cm wide: heading for the route's
    # next vertex from a few centimetres before the bend would leave the way
    # (and ΔE >= 0 would hold the governor there); the aim, never further
    # ahead than half the route's clearance, follows the bend.
    rooms = unary_union([box(0.0, 0.0, 0.4, 0.4), box(0.4, 0.185, 0.615, 0.215),
                         box(0.585, 0.185, 0.615, 0.45), box(0.4, 0.45, 0.8, 0.85)])
    gains = ControlGains.from_parameters({'governor_middle_cap': CAP}).governor
    target, entry = np.array([0.6, 0.65]), np.array([0.2, 0.2])
    law = PositionLaw(rooms, target, gains, entry=entry)
    assert law.middle_route is not None
    _drive_to_target(law, rooms, entry, dt=0.002, duration=60.0, check_every=5)
