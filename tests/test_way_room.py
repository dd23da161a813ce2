"""The room along the object's way through the cells (transport_common.way_room):
the least distance from the way to the region's edge, where it is, the words
a robot logs for a thin way, and the metrics' entries."""
import math

from shapely.geometry import MultiPolygon, Polygon, box

from transport_common.plan import PlanCell
from transport_common.way_room import (
    bottleneck_room,
    crawl_seconds,
    leg_room,
    thin_way_note,
    way_rooms,
)
from transport_planner.orientation_split import _judged_room

JOINTS = (((-1.0, 0.0),), ((-1.0, 0.0),))


def _necked(neck: float) -> Polygon:
    """A 10 x 2 m strip along x whose middle (x in [4.5, 5.5]) is ``neck`` m wide."""
    h = (2.0 - neck) / 2.0
    return Polygon([(0, 0), (4.5, 0), (4.5, h), (5.5, h), (5.5, 0), (10, 0), (10, 2),
                    (5.5, 2), (5.5, 2 - h), (4.5, 2 - h), (4.5, 2), (0, 2)])


def test_the_least_room_is_at_the_neck_of_the_region_not_its_average():
    region = _necked(0.1)
    room = leg_room(region, (1.0, 1.0), (9.0, 1.0))
    assert math.isclose(room.least, 0.05, abs_tol=1e-9)
    assert 4.5 <= room.at[0] <= 5.5 and math.isclose(room.at[1], 1.0)
    assert math.isclose(room.length, 8.0) and room.median > 0.5
    # the region's width averaged over it (2 area / perimeter) does not see the neck
    assert 2 * region.area / region.length > 0.8


def test_a_leg_round_a_corner_has_the_room_of_the_way_round():
    # an L of two 2 m corridors: the straight leg between their ends cuts the
    # corner; the way round keeps 1 m from the walls, and 0.3 m where the
    # second corridor narrows to 0.6 m
    ell = Polygon([(0, 0), (10, 0), (10, 2), (2, 2), (2, 10), (0, 10)])
    room = leg_room(ell, (8.0, 1.0), (1.0, 8.0))
    assert not room.straight and room.at is None
    assert math.isclose(room.least, 1.0, abs_tol=0.01)
    neck = ell.difference(box(0, 5, 0.7, 6)).difference(box(1.3, 5, 2, 6))
    assert math.isclose(bottleneck_room(neck, (8.0, 1.0), (1.0, 8.0)), 0.3, abs_tol=0.01)
    note = thin_way_note(leg_room(neck, (8.0, 1.0), (1.0, 8.0)), free_room=0.8, max_speed=0.6)
    assert note is not None and 'on its way round' in note
    # an end outside the region: no way at all
    assert bottleneck_room(box(0, 0, 4, 2), (1.0, 1.0), (5.0, 1.0)) == 0.0


def test_every_cell_of_a_chain_has_its_leg():
    a = PlanCell(theta=(-0.5, 0.5), joints=JOINTS, region=MultiPolygon([box(0, 0, 6, 2)]))
    b = PlanCell(theta=(-0.5, 0.5), joints=JOINTS, region=MultiPolygon([_necked(0.3)]))
    rooms = way_rooms([a, b], (1.0, 1.0, 0.0), (9.0, 1.0, 0.0))
    assert len(rooms) == 2
    assert rooms[0].least > 0.3                      # the wide first cell
    assert math.isclose(rooms[1].least, 0.15, abs_tol=1e-6)   # the neck of the second
    assert math.isclose(rooms[0].length + rooms[1].length, 8.0, rel_tol=0.05)


def test_a_robot_names_a_thin_way_and_the_speed_it_leaves():
    room = leg_room(_necked(0.1), (1.0, 1.0), (9.0, 1.0))
    note = thin_way_note(room, free_room=0.17, max_speed=0.6)
    assert note is not None and '5.0 cm' in note and '8.0 m way' in note
    assert f'{0.6 * 0.05 / 0.17:.2f} m/s' in note
    assert thin_way_note(leg_room(box(0, 0, 10, 2), (1, 1), (9, 1)), 0.17, 0.6) is None
    # 10 cm leaves the governor more than half its cap: not thin
    assert thin_way_note(leg_room(_necked(0.2), (1, 1), (9, 1)), 0.17, 0.6) is None


def test_the_time_a_thin_way_costs_is_its_length_at_the_speed_its_room_allows():
    # The neck: 1 m with 5 cm of room, at 1 m/s x 0.05 / 0.17, 2.4 s lost; and
    # a little more on the way in and out, within 0.17 m of the neck's corners.
    lost = crawl_seconds(_necked(0.1), (1.0, 1.0), (9.0, 1.0), free_room=0.17, max_speed=1.0)
    assert 1.0 * (0.17 / 0.05 - 1.0) <= lost <= 1.25 * (0.17 / 0.05 - 1.0)
    assert crawl_seconds(box(0, 0, 10, 2), (1.0, 1.0), (9.0, 1.0), 0.17, 1.0) == 0.0


def test_a_short_leg_is_judged_for_a_split_only_where_the_governor_would_crawl_along_it():
    def cell(neck):
        return PlanCell(theta=(0.0, 0.2), joints=JOINTS, region=MultiPolygon([_necked(neck)]))
    leg = ((4.0, 1.0), (6.0 - 1e-3, 1.0))          # under 2 m: judged only by its cost
    assert _judged_room(cell(0.5), leg) is None     # 25 cm of room: no loss
    crawl = _judged_room(cell(0.012), leg)          # 6 mm: 1 m at 3.5 cm/s
    assert crawl is not None and math.isclose(crawl.least, 0.006, abs_tol=1e-6)
