"""The witness path and its certification (transport_planner.witness,
transport_planner.witness_cells): the collision rule is the scenario
model's, witness paths are free and repeat exactly (OMPL seeded, bounded by
iterations), a start close to an obstacle is joined, and certified cells are
free, overlap, and hold the start and the goal."""
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
import yaml

from scenario_fixtures import SCENARIOS
from transport_common.footprint import is_free, placed_polygons
from transport_common.plan import CellPlan, PlanStats, PlanStatus
from transport_common.scenario import Configuration, load_scenario, scenario_from_dict
from transport_planner.cell_geometry import CellGeometry
from transport_planner.decomposition import PlannerConfig, plan_scenario
from transport_planner.validation import plan_violations
from transport_planner.witness import CollisionChecker, Witness, WitnessConfig
from transport_planner.witness_cells import WitnessSearch

BENCH = Path(__file__).resolve().parent.parent / 'bench'


def _config(scenario, x):
    joints, k = [], 3
    for r in scenario.robots:
        joints.append(tuple(x[k:k + r.n_joints]))
        k += r.n_joints
    return Configuration(x[0], x[1], x[2], tuple(joints))


def _geometry(name):
    scenario = load_scenario(SCENARIOS / f'{name}.yaml')
    return scenario, CellGeometry(scenario, PlannerConfig().safety_margin)


@pytest.mark.parametrize('name', ['warehouse', 'three_robots'])
def test_checker_agrees_with_the_scenario_model(name):
    scenario, geo = _geometry(name)
    checker = CollisionChecker(geo.vr, geo.free, 0.0, geo.part_pairs)
    rng = np.random.default_rng(4)
    minx, miny, maxx, maxy = geo.free.bounds
    n = sum(scenario.joint_counts)
    xs = np.column_stack([rng.uniform(minx, maxx, 400), rng.uniform(miny, maxy, 400),
                          rng.uniform(0, 2 * np.pi, 400),
                          rng.uniform(geo.vr.lower[1:], geo.vr.upper[1:], (400, n))])
    ours = checker.valid(xs)
    theirs = np.array([is_free(scenario, _config(scenario, x)) for x in xs])
    assert ours.any() and (~ours).any()
    assert np.array_equal(ours, theirs)


def _witness(geo, seed=0):
    search = WitnessSearch(geo)
    config = WitnessConfig(seed=seed)
    witness = Witness(search.checker, search.weights, geo.free.bounds, config)
    return search, witness, witness.search(search.start, search.goals)


def test_witness_paths_are_free_and_repeat_exactly():
    scenario, geo = _geometry('warehouse')
    search, witness, first = _witness(geo)
    assert first is not None
    assert np.allclose(first[0], search.start)
    assert np.allclose(first[-1][:3] % (2 * np.pi), np.asarray(scenario.goal_object) % (2 * np.pi))
    waypoints = witness.waypoints(first)
    assert witness.states_free(waypoints).all()
    assert all(is_free(scenario, _config(scenario, x)) for x in waypoints[::10])
    # Another search in between (OMPL's generator is process-wide) changes nothing.
    _witness(geo, seed=3)
    _, _, again = _witness(geo)
    assert len(again) == len(first)
    assert all(np.array_equal(a, b) for a, b in zip(first, again))


def test_certified_cells_are_free_overlap_and_hold_start_and_goal():
    scenario, geo = _geometry('three_robots')
    cells = WitnessSearch(geo).attempt()
    assert cells
    plan = CellPlan(scenario=scenario.name, status=PlanStatus.FOUND, stats=PlanStats(),
                    cells=cells)
    assert plan_violations(scenario, plan) == []


def _near_obstacle(tmp_path, gap):
    """open_room with a box whose face is ``gap`` m from the start's footprint."""
    data = yaml.safe_load((SCENARIOS / 'open_room.yaml').read_text())
    scenario = load_scenario(SCENARIOS / 'open_room.yaml')
    polys = placed_polygons(scenario, Configuration(*scenario.start_object,
                                                    tuple(scenario.start_joints)))
    minx, miny, maxx, maxy = shapely.union_all(list(polys.values())).bounds
    top = maxy + gap
    data['workspace']['obstacles'] = data['workspace'].get('obstacles', []) + [
        [[minx, top], [maxx, top], [maxx, top + 0.5], [minx, top + 0.5]]]
    path = tmp_path / 'near.yaml'
    path.write_text(yaml.safe_dump(data))
    return load_scenario(path)


def test_a_start_close_to_an_obstacle_is_planned_not_refused(tmp_path):
    # 4 cm from a box: 1 cm beyond the safety margin, inside the witness's clearance.
    scenario = _near_obstacle(tmp_path, 0.04)
    result = plan_scenario(scenario, PlannerConfig())
    assert result.plan.status == PlanStatus.FOUND, result.plan.reason
    assert plan_violations(scenario, result.plan) == []


def test_progress_goes_on_during_a_witness_attempt():
    """The progress callback is polled inside an attempt (every RRT-Connect
    iteration and certified cell), not only between attempts: a long one
    (a ten-robot team) used to show no progress line for many minutes."""
    calls = []
    result = plan_scenario(load_scenario(SCENARIOS / 'warehouse.yaml'), PlannerConfig(),
                           lambda it, dec, elapsed: calls.append(dec.witness_attempts))
    assert result.plan.status == PlanStatus.FOUND
    first = [a for a in calls if a == 1]
    assert len(first) > 100, len(first)


def test_the_witness_space_measures_footprint_motion():
    """OMPL's distance in the witness's space is the weighted motion bound
    (m): a radian of turn counts its sweep radius, not SE2StateSpace's 0.5,
    so that the range is one of footprint motion."""
    _, geo = _geometry('warehouse')
    search, witness, _ = _witness(geo)
    n = len(search.start) - 3
    space = witness._space(n)
    a, b = space.allocState(), space.allocState()
    xa = search.start
    xb = xa + np.concatenate([[0.3, -0.4, 0.5], np.full(n, 0.1)])
    for state, x in ((a, xa), (b, xb)):
        state[0][0], state[0][1] = float(x[0]), float(x[1])
        state[1].value = float(np.remainder(x[2] + np.pi, 2 * np.pi) - np.pi)
        for i in range(n):
            state[2][i] = float(x[3 + i])
    w = search.weights
    expected = 0.5 + w[2] * 0.5 + w[3:].max() * 0.1 * np.sqrt(n)
    assert space.distance(a, b) == pytest.approx(expected)
    assert w[2] > 1.0   # the turn weighs more than SE2StateSpace's 0.5


def test_a_witness_along_a_shelf_end_is_certified_with_junctions_inside():
    """A witness that hugs a shelf end while it turns (bench/families.py's
    held-out hairpin_15, attempt 4 at 0.8 cm clearance): the longest cell
    from a junction held waypoints that all ran along its region's edge, so
    no next cell could begin in it and the attempt was lost at waypoint
    1177; the certifier now grows such a cell again to a last waypoint that
    keeps the junction's clearance, and the whole path is certified."""
    sys.path.insert(0, str(BENCH))
    from families import hairpin
    scenario = scenario_from_dict(hairpin(15).scenario)
    geo = CellGeometry(scenario, PlannerConfig().safety_margin)
    search = WitnessSearch(geo)
    search.attempts = 4   # the fifth attempt's seed, budget and clearance
    cells = search.attempt()
    assert cells is not None, search.last
    plan = CellPlan(scenario=scenario.name, status=PlanStatus.FOUND, stats=PlanStats(),
                    cells=cells)
    assert plan_violations(scenario, plan) == []


def _room_kept(cells, scenario, waypoints):
    """For each waypoint, the most room (m) a cell holding it leaves it
    inside its region: the distance from its position to the region's edge."""
    kept = np.zeros(len(waypoints))
    for n, x in enumerate(waypoints):
        c = _config(scenario, x)
        for cell in cells:
            if cell.contains(c.x, c.y, c.theta, c.joints):
                kept[n] = max(kept[n], cell.region.boundary.distance(shapely.Point(c.x, c.y)))
    return kept


def test_cells_keep_the_room_their_waypoints_ask():
    """With witness_room a cell holds a waypoint only with that share of
    the waypoint's own clearance (up to 5 cm) inside its region: where the
    longest cells leave a waypoint less (1.6 cm of the 2.5 asked here),
    shorter ones leave it the room asked (the governor's speed grows with
    it), and the cells are still free."""
    scenario, geo = _geometry('warehouse')
    search, witness, path = _witness(geo)
    waypoints = witness.waypoints(path)
    asked = 0.5 * np.minimum(search.checker.clearances_of(waypoints), 0.05)
    longest = search.certifier.certify(waypoints)
    roomy = search.certifier.certify(waypoints, room=asked)
    assert longest.failed_at is None and roomy.failed_at is None
    assert len(roomy.cells) > len(longest.cells)
    before = _room_kept(longest.cells, scenario, waypoints[::5])
    after = _room_kept(roomy.cells, scenario, waypoints[::5])
    assert np.all(after >= asked[::5] - 1e-6)
    assert np.any(before < asked[::5] - 1e-6)   # not kept unasked
    plan = CellPlan(scenario=scenario.name, status=PlanStatus.FOUND, stats=PlanStats(),
                    cells=roomy.cells)
    assert plan_violations(scenario, plan) == []
