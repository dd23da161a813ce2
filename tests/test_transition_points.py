"""Where the robots send the object at each transition
(transport_common.plan.transition_points): inside the overlap of the two
cells' regions with room to spare, and along the way rather than at each
overlap's centre."""
import math

import pytest
import shapely
from shapely.geometry import MultiPolygon, Point, box

from transport_common.plan import (
    TRANSITION_CLEARANCE,
    TRANSITION_PASSING_CLEARANCE,
    PlanCell,
    cell_overlap,
    transition_points,
    transition_way,
)

ROOM = box(0.0, 0.0, 9.0, 5.0).difference(box(4.0, 2.0, 5.0, 3.0))   # a pillar in the middle


def _cell(region):
    return PlanCell((0.0, 0.1), ((),), MultiPolygon([region]))


def _the_point_across(room, start, goal):
    """The one transition point of two cells that both hold ``room``."""
    (point,) = transition_points([_cell(room)] * 2, start, goal)
    return point


def _travel(start, points, goal):
    route = [start[:2]] + points + [goal[:2]]
    return sum(math.dist(a, b) for a, b in zip(route, route[1:]))


def test_points_lie_well_inside_both_regions():
    # an aisle of cells, each overlapping the next by 0.6 m
    cells = [_cell(box(1.5 * k, 0.0, 1.5 * k + 2.1, 1.0)) for k in range(5)]
    points = transition_points(cells, (0.5, 0.5, 0.0), (7.5, 0.5, 0.0))
    assert len(points) == len(cells) - 1
    for (a, b), p in zip(zip(cells, cells[1:]), points):
        overlap = cell_overlap(a, b)
        radius = min(TRANSITION_CLEARANCE, 0.5 * 0.3)        # the overlaps are 0.6 m wide
        assert overlap.exterior.distance(Point(p)) >= radius - 1e-6
        assert overlap.covers(Point(p))


def test_a_room_covered_by_every_cell_is_crossed_along_the_way():
    # Every cell holds the whole room: each overlap's centre is the room's
    # deepest point, on the pillar's far side; the pulled points lie on the
    # straight way from the start to the goal.
    cells = [_cell(ROOM)] * 4
    start, goal = (7.5, 1.0, 0.0), (7.5, 4.0, 0.0)
    pulled = transition_points(cells, start, goal)
    centres = [shapely.maximum_inscribed_circle(cell_overlap(a, b)).coords[0]
               for a, b in zip(cells, cells[1:])]
    assert all(c[0] < 4.0 for c in centres)                  # across the pillar
    assert _travel(start, centres, goal) > 9.0
    assert _travel(start, pulled, goal) == pytest.approx(3.0, abs=1e-6)
    for p in pulled:
        assert ROOM.exterior.distance(Point(p)) >= TRANSITION_CLEARANCE - 1e-6


def test_an_overlap_eroded_into_two_pieces_offers_both():
    # Two rooms joined by a 0.4 m passage, the right one the larger: the
    # erosion by 0.3 m leaves a piece in each room, the inscribed circle's
    # centre in the right one. With start and goal in the left room the
    # point lies in the left piece, not across the passage and back.
    rooms = box(0.0, 0.0, 3.0, 3.0).union(box(3.0, 1.3, 4.0, 1.7)).union(box(4.0, 0.0, 8.0, 4.0))
    cells = [_cell(rooms)] * 2
    start, goal = (1.0, 1.0, 0.0), (2.0, 2.0, 0.0)
    centre = shapely.maximum_inscribed_circle(cell_overlap(*cells)).coords[0]
    assert centre[0] > 4.0
    (point,) = transition_points(cells, start, goal)
    assert point == pytest.approx((1.5, 1.5), abs=1e-6)


def test_one_cell_has_no_transition():
    assert transition_points([_cell(ROOM)], (1.0, 1.0), (8.0, 4.0)) == []


def test_a_pull_across_a_rack_takes_the_short_way_round_it():
    # A room with a rack across its middle, open at both ends (a 1 m gap at
    # the left, 1 m at the right); start and goal either side of the rack
    # near its left end. The straight pull leaves the point beside the rack,
    # at (2, 2.2), with a leg through it (the object would go the long way
    # round, whichever way the governor takes); the geodesic pull puts it on
    # the short way, round the rack's left end.
    room = box(0.0, 0.0, 10.0, 6.0).difference(box(1.0, 2.5, 9.0, 3.5))
    left_gap = box(0.0, 2.5, 1.0, 3.5)
    point = _the_point_across(room, (2.0, 1.0), (2.0, 5.0))
    assert room.boundary.distance(Point(point)) >= TRANSITION_CLEARANCE - 1e-6
    assert room.covers(Point(point))
    assert left_gap.distance(Point(point)) < 0.5
    assert point[0] < 2.0


def test_a_leg_that_cannot_be_straight_keeps_its_point_in_its_set():
    # The way from the lower aisle to the upper one runs round the rack's
    # right end, through the end bay both cells hold; no single point there
    # sees both the start and the goal, so no pull straightens both legs:
    # the point stays where the geodesic put it, in the bay, in its set.
    lower, upper = box(0.0, 0.0, 10.0, 2.5), box(0.0, 3.5, 10.0, 6.0)
    bay = box(8.0, 0.0, 10.0, 6.0)
    cells = [_cell(lower.union(bay)), _cell(upper.union(bay))]
    start, goal = (1.0, 1.0, 0.0), (1.0, 5.0, 0.0)
    (point,) = transition_points(cells, start, goal)
    overlap = cell_overlap(*cells)
    assert overlap.exterior.distance(Point(point)) >= TRANSITION_CLEARANCE - 1e-6
    assert overlap.covers(Point(point)) and bay.covers(Point(point))


def test_the_geodesic_pull_takes_the_quicker_way_not_the_shorter():
    # The rack is 3 m deep; round its left end runs a 4 cm slot (6.4 m of
    # way, where the governor moves at 5.8 d, about 0.1 m/s), round its
    # right end a 1 m aisle (18 m). The object is sent round the right.
    room = box(0.0, 0.0, 10.0, 6.0).difference(box(0.04, 1.5, 9.0, 4.5))
    right_aisle = box(9.0, 1.5, 10.0, 4.5)
    point = _the_point_across(room, (2.0, 0.75), (2.0, 5.25))
    assert right_aisle.distance(Point(point)) < 0.5


def test_the_way_may_pass_to_the_next_cell_where_their_overlap_is_narrow():
    # A lower and an upper hall joined by an aisle by the right wall. The
    # first cell holds the lower hall and the aisle 12 cm wide, up to 0.3 m
    # into the upper hall; the second holds both halls but only a 3 cm
    # strip of the aisle (a wider orientation interval). Their overlap is
    # the lower hall, the strip and the aisle's top: eroded by its
    # transition clearance (0.25 m) only the lower hall is left, and the
    # object would be sent up the strip in the second cell, 1.5 cm from its
    # edges (the governor at 5.8 d, 9 cm/s, for 2 m). The geodesic way goes
    # up the aisle in the first cell and passes to the second at its top,
    # 6 cm from the overlap's edge.
    lower, upper = box(0.0, 0.0, 4.0, 1.0), box(0.0, 3.0, 4.0, 4.0)
    first = lower.union(box(3.88, 0.9, 4.0, 3.3))
    second = lower.union(box(3.97, 0.9, 4.0, 3.1)).union(upper)
    cells = [_cell(first), _cell(second)]
    (point,) = transition_points(cells, (0.5, 0.5, 0.0), (0.5, 3.5, 0.0))
    overlap = cell_overlap(*cells)
    assert overlap.buffer(-TRANSITION_CLEARANCE).is_empty or \
        overlap.buffer(-TRANSITION_CLEARANCE).distance(Point(point)) > 1.0
    assert point[1] > 2.9                                   # at the aisle's top
    assert overlap.exterior.distance(Point(point)) >= TRANSITION_PASSING_CLEARANCE - 1e-6
    assert overlap.covers(Point(point))


def test_a_leg_across_an_obstacle_with_no_geodesic_way_is_reported():
    # Both cells hold a room cut in two by a rack but for a 7 mm slot at its
    # left end, narrower than the geodesic grid's spacing (2 cm: no node in
    # it). The pulled point's leg from the start crosses the rack and the
    # grid has no way round: the pulled point is kept, in its set, and the
    # way says it does not keep to the regions.
    room = box(0.0, 0.0, 10.0, 6.0).difference(box(0.019, 2.5, 10.0, 3.5)).difference(
        box(0.0, 2.5, 0.012, 3.5))
    start, goal = (5.0, 1.0, 0.0), (5.0, 5.0, 0.0)
    (point,), kept = transition_way([_cell(room)] * 2, start, goal)
    assert not kept
    overlap = cell_overlap(_cell(room), _cell(room))
    assert overlap.buffer(-TRANSITION_CLEARANCE).covers(Point(point))
    assert not room.covers(shapely.LineString([start[:2], point])) or \
        not room.covers(shapely.LineString([point, goal[:2]]))
