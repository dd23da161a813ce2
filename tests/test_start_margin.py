"""A valid start (or goal) closer to an obstacle than the safety margin is
planned from (or to) (transport_planner/start_margin.py): its own first (or
last) cell keeps at least half its clearance, every other cell the full
margin, and the plan is driven to the goal in closed loop. Before, the
answer was `limit`."""
from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml
from shapely.geometry import Point

from scenario_fixtures import SCENARIOS
from transport_common.footprint import placed_polygons
from transport_common.scenario import Configuration, scenario_from_dict
from transport_planner.decomposition import PlannerConfig, plan_scenario
from transport_planner.start_margin import clearance
from transport_planner.validation import cell_configurations, plan_violations

GAP = 0.0084   # m between the start's highest part and a box above it (the margin: 3 cm)


def _box_near(data: dict, name: str, config: Configuration) -> dict:
    """``data`` with a box GAP above the highest part of the team at ``config``."""
    scenario = scenario_from_dict(data)
    top = max(placed_polygons(scenario, config).values(), key=lambda p: p.bounds[3])
    x, y = (top.bounds[0] + top.bounds[2]) / 2, top.bounds[3] + GAP
    data = copy.deepcopy(data)
    data['name'] = name
    data['workspace']['obstacles'].append([[x - 0.3, y], [x + 0.3, y], [x + 0.3, y + 0.5],
                                           [x - 0.3, y + 0.5]])
    return data


@pytest.fixture(scope='module')
def close_start():
    """open_room with a box 8.4 mm above the team's highest part at the start."""
    data = yaml.safe_load((SCENARIOS / 'open_room.yaml').read_text())
    scenario = scenario_from_dict(data)
    start = Configuration(*scenario.start_object, joints=scenario.start_joints)
    scenario = scenario_from_dict(_box_near(data, 'close_start', start))
    assert clearance(scenario, start) == pytest.approx(GAP)
    return scenario, plan_scenario(scenario, PlannerConfig())


@pytest.fixture(scope='module')
def close_goal():
    """open_room with a box 8.4 mm above the team's highest part at the goal
    (with the start's joints, the joints a goal inside the margin is reached
    with)."""
    data = yaml.safe_load((SCENARIOS / 'open_room.yaml').read_text())
    scenario = scenario_from_dict(data)
    goal = Configuration(*scenario.goal_object, joints=scenario.start_joints)
    scenario = scenario_from_dict(_box_near(data, 'close_goal', goal))
    assert clearance(scenario, goal) == pytest.approx(GAP)
    return scenario, plan_scenario(scenario, PlannerConfig())


def test_a_start_inside_the_margin_gets_its_own_cell_and_the_rest_keeps_the_margin(close_start):
    scenario, result = close_start
    plan = result.plan
    assert plan.status == 'found' and len(plan.cells) >= 2, plan.reason
    assert plan_violations(scenario, plan) == []        # every sampled configuration free
    out = result.way_out
    assert out is not None and out.margin == pytest.approx(GAP / 2)
    assert '8.4 mm' in result.notes(0.03)[0]
    rng = np.random.default_rng(0)
    kept = [[clearance(scenario, c) for c in cell_configurations(cell, 30, rng)]
            for cell in plan.cells]
    assert min(kept[0]) >= out.margin - 1e-9             # the start's cell: half its clearance
    assert min(min(k) for k in kept[1:]) >= 0.03 - 1e-9  # the others: the whole margin
    # Only near the start: its cell's region ends 0.25 m beyond the way out.
    sx, sy, _ = scenario.start_object
    far = max(np.hypot(x - sx, y - sy) for g in plan.cells[0].region.geoms
              for x, y in g.exterior.coords)
    assert far <= np.hypot(out.exit[0] - sx, out.exit[1] - sy) + 0.25 + 1e-6


def test_the_plan_from_inside_the_margin_is_driven_to_the_goal(close_start):
    from transport_system.closed_loop import run
    scenario, result = close_start
    trace, _, _ = run(scenario, result.plan, duration=30.0, period=0.01, stop_at_goal=True)
    assert trace.goal_time is not None, 'not at the goal'
    assert trace.collisions == 0 and trace.violations == [] and trace.brakes == 0


def test_a_goal_inside_the_margin_gets_its_own_last_cell(close_goal):
    scenario, result = close_goal
    plan = result.plan
    assert plan.status == 'found' and len(plan.cells) >= 2, plan.reason
    assert plan_violations(scenario, plan) == []
    into = result.way_in
    assert result.way_out is None and into is not None
    assert into.margin == pytest.approx(GAP / 2)
    assert 'the goal keeps 8.4 mm' in result.notes(0.03)[0]
    last = plan.cells[-1]
    gx, gy, gt = scenario.goal_object
    assert last.theta[0] <= gt <= last.theta[1]
    assert last.region.covers(Point(gx, gy))
    rng = np.random.default_rng(0)
    kept = [[clearance(scenario, c) for c in cell_configurations(cell, 30, rng)]
            for cell in plan.cells]
    assert min(kept[-1]) >= into.margin - 1e-9
    assert min(min(k) for k in kept[:-1]) >= 0.03 - 1e-9


def test_the_plan_into_the_margin_is_driven_to_the_goal(close_goal):
    from transport_system.closed_loop import run
    scenario, result = close_goal
    trace, _, _ = run(scenario, result.plan, duration=30.0, period=0.01, stop_at_goal=True)
    assert trace.goal_time is not None, 'not at the goal'
    assert trace.collisions == 0 and trace.violations == [] and trace.brakes == 0
