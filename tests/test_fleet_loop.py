"""Two teams on one floor in closed loop (transport_system/fleet_loop.py):
each team's robot agents on the MuJoCo model, the traffic rule between them
(transport_fleet/traffic.py) on their plans cut into lanes.

config/fleets/crossing.yaml: two teams whose ways cross at a junction.
Both must arrive, never touch each other, walls or obstacles, keep every
state in its cell, and the one that comes second must have waited for the
other (the rule is what kept them apart, not luck)."""
from __future__ import annotations

import pytest

from scenario_fixtures import REPO
from transport_common.fleet import load_fleet
from transport_fleet.lanes import lane_plan
from transport_planner.decomposition import PlannerConfig, plan_scenario
from transport_system.fleet_loop import run_fleet


@pytest.fixture(scope='module')
def crossing():
    fleet = load_fleet(REPO / 'config' / 'fleets' / 'crossing.yaml')
    plans = []
    for team in fleet.teams:
        plan = plan_scenario(team, PlannerConfig()).plan
        assert plan.status == 'found', plan.reason
        plans.append(lane_plan(plan, team.start_object, team.goal_object))
    return fleet, plans, run_fleet(fleet, plans, duration=60.0)


def test_teams_whose_ways_cross_both_arrive_and_never_touch(crossing):
    fleet, plans, trace = crossing
    assert trace.reached_goal, [(t.name, t.goal_time) for t in trace.teams]
    assert trace.between == [] and trace.collisions == 0
    assert trace.closest > 0.1
    for team in trace.teams:
        assert team.violations == [], team.name
    assert all(len(p.cells) > 3 for p in plans)         # the lanes: reservations are local


def test_the_second_team_waited_for_the_first_at_rest_before_the_junction(crossing):
    _, _, trace = crossing
    east, north = trace.teams
    assert east.waiting == 0.0 and north.waiting > 1.0
    assert set(north.waited_for) == {'east'}
    assert east.goal_time < north.goal_time
    assert trace.reservation_messages > 0
    # ready announcements: one per robot and cell switched
    for team in trace.teams:
        assert team.ready_messages == 2 * (team.cells - 1)


def test_the_wait_is_recorded_where_it_began_and_the_run_is_drawn(crossing, tmp_path):
    from transport_system.fleet_figure import draw_fleet
    from transport_system.fleet_loop import fleet_traffic
    fleet, plans, trace = crossing
    north = trace.teams[1]
    assert [w[3] for w in north.wait_starts] == ['east']
    t, x, y, _ = north.wait_starts[0]
    assert abs(x - 10.0) < 1.0 and y < 10.0 - 2.0      # before the junction's centre
    path = tmp_path / 'crossing.png'
    draw_fleet(fleet, fleet_traffic(fleet, plans), trace, path)
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n' and path.stat().st_size > 20_000
