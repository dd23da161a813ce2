"""The traffic rule between teams (transport_fleet/traffic.py) and the lanes
that keep reservations local (transport_fleet/lanes.py).

The rule is played out on routes of boxes, each team moving one cell a
tick whenever it holds the next: held areas of different teams never meet
at any tick, teams whose routes cross all arrive (one waits), and a team
whose way a parked team blocks is never granted it."""
from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Point, box

from transport_common.plan import CellPlan, PlanCell, PlanStats, PlanStatus, transition_way
from transport_fleet.lanes import (
    LANE_HALF_WIDTH,
    LANE_LENGTH,
    LANE_OVERLAP,
    lane_plan,
    lanes_of,
    way_round,
)
from transport_fleet.traffic import TeamRoute, Traffic


def _row(name: str, boxes: list) -> TeamRoute:
    """A route along ``boxes`` (each a cell's swept area), starting in the first."""
    areas = [box(*b) for b in boxes]
    return TeamRoute(name, areas, areas[0].buffer(-0.1))


def _east(y: float = 5.0) -> TeamRoute:
    return _row('east', [(x, y, x + 1.5, y + 1.0) for x in range(0, 12)])


def _north(x: float = 5.0) -> TeamRoute:
    return _row('north', [(x, y, x + 1.0, y + 1.5) for y in range(0, 12)])


def _play(traffic: Traffic, ticks: int = 200) -> dict[str, int]:
    """Move every team one cell a tick where it holds the next; checks the
    held areas of different teams never meet. Returns each team's last cell."""
    last = {r.name: len(r.areas) - 1 for r in traffic.routes}
    for _ in range(ticks):
        for r in traffic.routes:
            team, cell = r.name, traffic.executing[r.name]
            if traffic.reserved[team] < 0 or (cell < last[team]
                                              and not traffic.holds(team, cell + 1)):
                traffic.request(team)
            if traffic.reserved[team] >= 0 and cell < last[team] \
                    and traffic.holds(team, cell + 1):
                traffic.entered(team, cell + 1)
        held = {t: shapely.union_all(list(a.values())) for t, a in traffic.book.held.items()
                if a}
        names = sorted(held)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                assert not held[a].intersects(held[b]), (a, b, traffic.executing)
    return dict(traffic.executing)


def test_teams_whose_routes_cross_keep_apart_and_both_arrive():
    traffic = Traffic([_east(), _north()])
    # cells near the crossing conflict; those before and after it do not
    assert not traffic.conflicts('east', 0) and traffic.conflicts('east', 4)
    assert not traffic.conflicts('east', 11)
    assert _play(traffic) == {'east': 11, 'north': 11}
    assert traffic.messages > 0


def test_a_segment_runs_through_the_conflict_to_the_first_cell_clear_of_it():
    traffic = Traffic([_east(), _north()])
    assert traffic.segment('east') == [0]
    traffic.request('east')
    traffic.entered('east', 0)
    traffic.reserved['east'] = 2                  # as if granted up to the crossing
    seg = traffic.segment('east')
    assert seg[0] == 3 and not traffic.conflicts('east', seg[-1])
    assert all(traffic.conflicts('east', c) for c in seg[:-1])


def test_teams_on_separate_ways_never_wait():
    traffic = Traffic([_east(0.0), _row('west', [(x, 8.0, x + 1.5, 9.0) for x in range(12)])])
    assert not any(traffic.conflicts('east', c) for c in range(12))
    assert _play(traffic, ticks=13) == {'east': 11, 'west': 11}


def test_a_team_parked_on_anothers_way_blocks_it_and_is_named():
    parked = _row('parked', [(5.0, 4.5, 6.0, 6.5)])           # one cell, across east's way
    traffic = Traffic([_east(), parked])
    assert traffic.request('parked') is None
    ends = _play(traffic)
    assert ends['east'] < 4                                    # never past the parked team
    assert traffic.request('east') == 'parked'


def test_lanes_cut_a_long_cell_along_its_way_and_keep_the_chain():
    region = MultiPolygon([box(0.0, 0.0, 12.0, 4.0)])
    cell = PlanCell(theta=(-0.1, 0.1), joints=(((-0.3, 0.3),), ((-0.3, 0.3),)), region=region)
    plan = CellPlan(scenario='hall', status=PlanStatus.FOUND, stats=PlanStats(), cells=(cell,))
    start, goal = (1.0, 2.0, 0.0), (11.0, 2.0, 0.0)
    lanes = lane_plan(plan, start, goal)
    assert len(lanes.cells) == 5 and lanes.stats.cells == 5
    assert lanes.cells[0].region.covers(Point(start[:2]))
    assert lanes.cells[-1].region.covers(Point(goal[:2]))
    for lane in lanes.cells:
        assert lane.theta == cell.theta and lane.joints == cell.joints
        assert region.buffer(1e-9).covers(lane.region)      # any part of a safe cell is safe
        assert lane.region.area < 0.5 * region.area
        minx, _, maxx, _ = lane.region.bounds
        assert maxx - minx <= LANE_LENGTH + 2 * LANE_OVERLAP + 2 * LANE_HALF_WIDTH + 1e-9
    for a, b in zip(lanes.cells, lanes.cells[1:]):
        assert a.region.intersection(b.region).area > 0.1
    points, kept = transition_way(lanes.cells, start, goal)
    assert kept and len(points) == 4


def test_lanes_follow_the_way_round_where_the_straight_leg_leaves_the_region():
    # An L of two 3 m wide aisles: from the west end of the lower one to the
    # north end of the right one the straight leg cuts the inner corner.
    region = shapely.union_all([box(0.0, 0.0, 12.0, 3.0), box(9.0, 0.0, 12.0, 12.0)])
    a, b = np.array([1.0, 1.5]), np.array([10.5, 11.0])
    way = way_round(region, a, b)
    assert way is not None and region.buffer(1e-9).covers(way)
    assert way.length < np.hypot(*(b - a)) + 4.0 and len(way.coords) == 3   # bends at the corner
    cell = PlanCell(theta=(-0.1, 0.1), joints=(((-0.3, 0.3),), ((-0.3, 0.3),)),
                    region=MultiPolygon([region]))
    lanes = lanes_of(cell, a, b)
    assert len(lanes) == int(np.ceil(way.length / LANE_LENGTH))
    assert lanes[0].region.covers(Point(a)) and lanes[-1].region.covers(Point(b))
    for x, y in zip(lanes, lanes[1:]):
        assert x.region.intersection(y.region).area > 0.1
    assert max(lane.region.area for lane in lanes) < 0.2 * region.area
