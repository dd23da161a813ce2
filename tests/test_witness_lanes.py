"""The witness turned into its lanes (transport_planner.witness_lanes): the
clearance is the scenario model's distance, a path that crosses an aisle off
its direction is turned along it without moving, and plans built from it
stay free."""
import math

import numpy as np
import shapely

from scenario_fixtures import variant
from transport_common.footprint import placed_polygons
from transport_common.scenario import Configuration, scenario_from_dict
from transport_planner.cell_geometry import CellGeometry
from transport_planner.decomposition import PlannerConfig
from transport_planner.witness_cells import WitnessSearch
from transport_planner.witness_lanes import Clearance, LaneConfig, into_lanes

MARGIN = PlannerConfig().safety_margin


def _aisle(width: float = 2.0, length: float = 14.0):
    """The warehouse team in a straight aisle along x (walls at y = 0, width)."""
    def mutate(data):
        data['workspace'] = {'boundary': [[0, 0], [length, 0], [length, width], [0, width]]}
        data['start']['object'] = [2.0, width / 2, 0.0]
        data['goal'] = {'object': [length - 2.0, width / 2, 0.0]}
    scenario = scenario_from_dict(variant(mutate))
    geo = CellGeometry(scenario, MARGIN)
    return scenario, geo, WitnessSearch(geo)


def _configuration(scenario, x):
    joints, k = [], 3
    for r in scenario.robots:
        joints.append(tuple(x[k:k + r.n_joints]))
        k += r.n_joints
    return Configuration(x[0], x[1], x[2], tuple(joints))


def test_the_clearance_is_the_footprints_distance_beyond_the_margin():
    scenario, geo, search = _aisle()
    clearance = Clearance(search.checker, cap=10.0)
    walls = scenario.workspace.free.boundary
    for theta in (0.0, 0.2, 0.4):
        x = search.start.copy()
        x[2] = theta
        parts = placed_polygons(scenario, _configuration(scenario, x)).values()
        exact = min(walls.distance(p) for p in parts) - MARGIN
        # the eroded free space's corners are rounded by 4 segments a quarter
        assert math.isclose(float(clearance(x)[0]), exact, abs_tol=2e-3)
    assert clearance(np.array([[1.0, 0.1, 0.0, 0.0, 0.0]]))[0] == -1.0   # not free


def test_a_path_across_the_aisle_off_its_direction_turns_along_it():
    scenario, geo, search = _aisle()
    clearance = Clearance(search.checker, cap=1.0)
    n = 200
    w = np.repeat(search.start[None, :], n, axis=0)
    w[:, 0] = np.linspace(2.0, 12.0, n)
    w[1:-1, 2] = 0.3            # 0.3 rad off the aisle between the ends
    assert search.checker.valid(w, 0.0).all()
    before = clearance(w)
    out = into_lanes(w, search.checker, search.weights)
    after = clearance(out)
    np.testing.assert_array_equal(out[:, :2], w[:, :2])       # positions kept
    np.testing.assert_array_equal(out[[0, -1]], w[[0, -1]])   # ends kept
    assert search.checker.valid(out, 0.0).all()
    middle = slice(n // 4, 3 * n // 4)
    # along the aisle, until the footprint keeps the target clearance
    assert np.all(np.abs(out[middle, 2]) < 0.1), out[middle, 2]
    assert after[middle].min() >= LaneConfig().target > before[middle].max() + 0.2


def test_a_path_with_every_waypoint_clear_is_left_as_it_is():
    scenario, geo, search = _aisle(width=6.0)
    w = np.repeat(search.start[None, :], 50, axis=0)
    w[:, 0] = np.linspace(2.0, 12.0, 50)
    out = into_lanes(w, search.checker, search.weights)
    np.testing.assert_array_equal(out, w)


def test_cells_grown_round_the_turned_witness_hold_the_aisles_heading():
    scenario, geo, search = _aisle()
    cells = search.attempt()
    assert cells is not None
    assert shapely.intersects_xy(cells[0].region.geoms[0], *scenario.start_object[:2])
    assert shapely.intersects_xy(cells[-1].region.geoms[0], *scenario.goal_object[:2])
    for cell in cells:
        assert cell.theta[0] > -0.3 and cell.theta[1] < 0.3, cell.theta
