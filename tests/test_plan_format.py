"""The plan's JSON format and its message form carry the same plan."""
import json

import pytest
from shapely.geometry import MultiPolygon, Polygon

from scenario_fixtures import SCENARIOS
from transport_common.plan import (
    CellPlan,
    PlanCell,
    PlanError,
    PlanStats,
    angle_in_interval,
    plan_from_json,
    plan_problems,
    read_plan,
)
from transport_common.ros.plan_msgs import plan_from_msg, plan_to_msg
from transport_common.scenario import load_scenario


def _plan():
    a = MultiPolygon([Polygon([(0, 0), (3, 0), (3, 3), (0, 3)],
                              [[(1, 1), (1, 2), (2, 2), (2, 1)]])])
    b = MultiPolygon([Polygon([(2.5, 0), (6, 0), (6, 3), (2.5, 3)])])
    cells = (PlanCell((1.47, 1.867), (((-0.1, 0.567),), ((-0.1, 0.567),)), a),
             PlanCell((1.667, 2.065), (((-0.1, 0.567),), ((-0.567, 0.1),)), b))
    return CellPlan('warehouse', 'found', PlanStats(1.5, 3, 9, 2, 0.25), cells)


def test_json_round_trip_follows_the_format(tmp_path):
    plan = _plan()
    path = tmp_path / 'plan.json'
    plan.write(path)
    data = json.loads(path.read_text())
    assert data['format'] == 'cell-plan/1' and data['status'] == 'found'
    assert set(data['stats']) >= {'seconds', 'iterations', 'slices', 'cells'}
    assert data['cells'][0]['theta'] == [1.47, 1.867]
    assert data['cells'][1]['joints'] == [[[-0.1, 0.567]], [[-0.567, 0.1]]]
    assert data['cells'][0]['region'].startswith('MULTIPOLYGON')
    back = read_plan(path)
    assert back.cells[0].region.equals(plan.cells[0].region)
    assert plan_problems(back, (1, 1)) == []


def test_message_round_trip():
    scenario = load_scenario(SCENARIOS / 'warehouse.yaml')
    plan = _plan()
    back = plan_from_msg(plan_to_msg(plan, scenario, 'map'))
    assert back.status == 'found' and len(back.cells) == 2
    assert back.cells[1].joints == plan.cells[1].joints
    assert back.cells[0].region.equals(plan.cells[0].region)
    assert back.stats == plan.stats


def test_malformed_message_is_rejected():
    scenario = load_scenario(SCENARIOS / 'warehouse.yaml')
    msg = plan_to_msg(_plan(), scenario, 'map')
    msg.cells[0].theta.lo = float('nan')
    with pytest.raises(PlanError, match='invalid interval'):
        plan_from_msg(msg)
    msg = plan_to_msg(_plan(), scenario, 'map')
    msg.joint_counts = [2, 1]
    with pytest.raises(PlanError, match='joint intervals'):
        plan_from_msg(msg)


def test_plan_problems_finds_cells_that_do_not_overlap():
    plan = _plan()
    far = PlanCell((3.0, 3.2), plan.cells[1].joints, plan.cells[1].region)
    broken = CellPlan('x', 'found', PlanStats(), (plan.cells[0], far))
    assert any('theta intervals do not overlap' in p for p in plan_problems(broken, (1, 1)))
    assert any('joint counts' in p for p in plan_problems(plan, (2, 1)))


def test_bad_json_is_refused(tmp_path):
    path = tmp_path / 'p.json'
    path.write_text('{"format": "cell-plan/1", "status": "maybe"}')
    with pytest.raises(PlanError, match='status'):
        read_plan(path)
    with pytest.raises(PlanError, match='region'):
        plan_from_json({'format': 'cell-plan/1', 'status': 'found',
                        'cells': [{'theta': [0, 1], 'joints': [], 'region': 'nonsense'}]})


def test_angles_compare_modulo_two_pi():
    assert angle_in_interval(4.663 - 6.283185307179586, (4.564, 4.762))
    assert angle_in_interval(0.1, (6.2, 6.5))
    assert not angle_in_interval(1.0, (6.2, 6.5))
