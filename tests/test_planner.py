"""The planner: plans checked independently, infeasibility proved, limits honoured."""
import json

import pytest

from transport_planner.decomposition import PlannerConfig, plan_scenario
from transport_planner.validation import plan_violations

FEASIBLE = ['open_room', 'three_robots', 'four_robots', 'warehouse']
INFEASIBLE = ['doorway_infeasible', 'corridor_infeasible']


@pytest.fixture
def plans(planned):
    return planned


@pytest.mark.parametrize('name', FEASIBLE)
def test_feasible_scenario_gives_a_plan_whose_every_cell_is_free(plans, name):
    scenario, plan = plans(name)
    assert plan.status == 'found', plan.reason
    assert plan_violations(scenario, plan) == []


@pytest.mark.parametrize('name', INFEASIBLE)
def test_infeasible_scenario_is_proved(plans, name):
    _, plan = plans(name)
    assert plan.status == 'infeasible'
    assert plan.cells == ()
    assert 'no chain of over-approximation cells' in plan.reason


def test_warehouse_reconfigures_through_its_corners(plans):
    scenario, plan = plans('warehouse')
    thetas = [0.5 * (c.theta[0] + c.theta[1]) for c in plan.cells]
    # The object turns by about pi (from 1.57 to 4.663 modulo 2 pi) ...
    assert abs(abs(thetas[-1] - thetas[0]) - 3.1) < 0.8
    # ... and the joints swing: the cells' joint intervals are not all the same.
    assert len({c.joints for c in plan.cells}) > 1


def test_tight_time_limit_gives_limit(plans):
    _, plan = plans('warehouse', time_limit=0.3)
    assert plan.status == 'limit'
    assert 'time limit' in plan.reason


def test_iteration_limit_gives_limit(plans):
    _, plan = plans('warehouse', max_iterations=3, witness_attempts=0)
    assert plan.status == 'limit' and 'iteration limit' in plan.reason


def test_minimum_slice_size_gives_limit_not_infeasible(plans):
    # Slices may not be split below half the domain: the search runs out of
    # refinements and must say limit; it cannot prove anything it has not.
    _, plan = plans('warehouse', min_slice_fraction=0.3, witness_attempts=0)
    assert plan.status == 'limit' and 'minimum slice size' in plan.reason


def test_same_input_same_plan(plans):
    scenario, first = plans('open_room')
    second = plan_scenario(scenario, PlannerConfig(time_limit=300.0)).plan
    a, b = first.to_json(), second.to_json()
    a['stats'].pop('seconds')
    b['stats'].pop('seconds')
    assert json.dumps(a) == json.dumps(b)


def test_safety_margin_keeps_clearance(plans):
    scenario, plan = plans('open_room', safety_margin=0.1)
    assert plan.status == 'found'
    from shapely.geometry import Polygon

    from transport_common.footprint import placed_polygons
    from transport_common.scenario import Configuration
    walls = Polygon(scenario.workspace.boundary).exterior
    cell = plan.cells[0]
    for x, y in list(cell.region.geoms[0].exterior.coords)[:20]:
        config = Configuration(x, y, cell.theta[0], tuple(
            tuple(lo for lo, _ in box) for box in cell.joints))
        clearance = min(p.distance(walls) for p in placed_polygons(scenario, config).values())
        assert clearance >= 0.1 - 1e-6


def test_planner_config_defaults_are_the_node_parameters_defaults():
    from dataclasses import fields

    from transport_common.parameters import node_defaults
    defaults = node_defaults('planner')
    ours = {f.name: f.default for f in fields(PlannerConfig) if f.name in defaults}
    assert len(ours) == 10
    assert ours == {k: defaults[k] for k in ours}


def test_the_planner_modules_need_no_installed_environment():
    # Pure modules: importable (and a plan made) without the ament index.
    import os
    import subprocess
    import sys
    from pathlib import Path
    env = {k: v for k, v in os.environ.items()
           if k not in ('AMENT_PREFIX_PATH', 'COLCON_PREFIX_PATH')}
    repo = Path(__file__).resolve().parent.parent
    env['PYTHONPATH'] = str(repo)
    code = ('from transport_common.scenario import load_scenario\n'
            'from transport_planner.decomposition import plan_scenario\n'
            f'print(plan_scenario(load_scenario("{repo}/config/scenarios/open_room.yaml"))'
            '.plan.status)\n')
    out = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True, text=True,
                         cwd=repo, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().endswith('found')
