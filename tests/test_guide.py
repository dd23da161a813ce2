"""The sampling guide (transport_planner.guide): its collision rule is the
scenario model's, its paths are free, it is the same on every run, and a
cover refined along it gives a plan whose every cell is free."""
import numpy as np

from scenario_fixtures import SCENARIOS
from transport_common.footprint import is_free
from transport_common.plan import CellPlan, PlanStats
from transport_common.scenario import Configuration, load_scenario
from transport_planner.decomposition import (
    Decomposition,
    PlannerConfig,
    connect_configs,
    refine_along_guide,
)
from transport_planner.guide import CollisionChecker, Guide, GuideConfig
from transport_planner.validation import plan_violations


def _setup(name, margin=0.0):
    scenario = load_scenario(SCENARIOS / f'{name}.yaml')
    dec = Decomposition(scenario, PlannerConfig())
    checker = CollisionChecker(dec.vr, dec.free, margin, dec.part_pairs)
    return scenario, dec, checker


def _config(scenario, x):
    joints, k = [], 3
    for r in scenario.robots:
        joints.append(tuple(x[k:k + r.n_joints]))
        k += r.n_joints
    return Configuration(x[0], x[1], x[2], tuple(joints))


def test_checker_agrees_with_the_scenario_model():
    scenario, dec, checker = _setup('warehouse')
    rng = np.random.default_rng(4)
    minx, miny, maxx, maxy = dec.free.bounds
    xs = np.column_stack([rng.uniform(minx, maxx, 400), rng.uniform(miny, maxy, 400),
                          rng.uniform(0, 2 * np.pi, 400),
                          rng.uniform(dec.vr.lower[1:], dec.vr.upper[1:], (400, 2))])
    ours = checker.valid(xs)
    theirs = np.array([is_free(scenario, _config(scenario, x)) for x in xs])
    assert ours.any() and (~ours).any()
    assert np.array_equal(ours, theirs)


def test_guide_paths_are_free_and_repeat():
    scenario, dec, checker = _setup('open_room', margin=0.08)
    start = np.concatenate([scenario.start_object, [0.0, 0.0]])
    goal = np.concatenate([scenario.goal_object, [0.0, 0.0]])

    def path():
        guide = Guide(dec.vr, checker, np.concatenate([[1, 1], dec.sweep_radii]),
                      GuideConfig())
        return guide, guide.plan(start, goal)
    guide, first = path()
    assert first is not None
    assert np.allclose(first[0], start) and np.allclose(first[-1], goal)
    waypoints = guide.waypoints(first, 0.02)
    assert checker.valid(waypoints).all()
    assert all(is_free(scenario, _config(scenario, x)) for x in waypoints[::10])
    _, second = path()
    assert all(np.array_equal(a, b) for a, b in zip(first, second))


def test_a_cover_refined_along_the_guide_plans_free_cells():
    scenario = load_scenario(SCENARIOS / 'three_robots.yaml')
    dec = Decomposition(scenario, PlannerConfig())
    assert refine_along_guide(dec) > 0
    res = connect_configs(dec)
    assert res.status == 'found'
    plan = CellPlan(scenario=scenario.name, status='found', stats=PlanStats(),
                    cells=res.cells, reason='')
    assert plan_violations(scenario, plan) == []
