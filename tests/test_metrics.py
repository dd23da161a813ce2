"""The run's metrics on hand-made recordings: which cell is executed when,
what counts as leaving a cell, at the goal, and internal forces."""
import math

import numpy as np
from shapely.geometry import MultiPolygon, box

from scenario_fixtures import SCENARIOS
from transport_common.plan import CellPlan, PlanCell, PlanStats
from transport_common.scenario import load_scenario
from transport_system.metrics import (
    at_goal,
    cell_starts,
    compute_metrics,
    executing_cell,
    goal_errors,
    internal_forces,
    measured_span,
    object_wrench,
    outside_cell,
    way_entries,
)
from transport_system.recording import ReadyRecord, RunRecording

DELAY = 0.02


def _recording(t, pose, q, twist=None, wrench=None, ready=()):
    n = len(t)
    joints = [np.column_stack([np.zeros((n, 3)), np.asarray(qk, float)]) for qk in q]
    wrench = wrench if wrench is not None else [np.zeros((n, 3)), np.zeros((n, 3))]
    return RunRecording(t=np.asarray(t, float), pose=np.asarray(pose, float),
                        twist=np.zeros((n, 3)) if twist is None else np.asarray(twist, float),
                        joints=joints, wrench=[np.asarray(w, float) for w in wrench],
                        collisions=np.zeros(n, int), grasp_violation=np.zeros(n),
                        ready=list(ready))


def _plan():
    a = PlanCell(theta=(-0.5, 0.5), joints=(((-1.0, 0.0),), ((-1.0, 0.0),)),
                 region=MultiPolygon([box(0, 0, 4, 2)]))
    b = PlanCell(theta=(3.0, 3.5), joints=(((-0.5, 0.5),), ((-0.5, 0.5),)),
                 region=MultiPolygon([box(3, 0, 6, 2)]))
    return CellPlan(scenario='hand', status='found', stats=PlanStats(seconds=1.5),
                    cells=(a, b))


def test_cells_start_delay_after_the_last_robots_announcement():
    ready = [ReadyRecord(0, 1, 1.0), ReadyRecord(1, 1, 1.5), ReadyRecord(1, 2, 2.9),
             ReadyRecord(0, 2, 3.0)]
    starts = cell_starts(ready, 2, 3, DELAY)
    assert starts[0] == -math.inf and starts[1] == 1.52 and starts[2] == 3.02
    cells = executing_cell(np.array([0.0, 1.5199, 1.52, 3.0, 3.02, 9.0]), starts)
    assert cells.tolist() == [0, 0, 1, 1, 2, 2]
    # A robot that never announced: the cell is never entered.
    assert cell_starts(ready[:1], 2, 2, DELAY)[1] == math.inf


def test_leaving_the_executing_cell_is_counted_per_state():
    plan = _plan()
    t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]
    pose = [[1, 1, 0.0],          # inside cell 0
            [4.5, 1, 0.0],        # outside region 0
            [1, 1, 0.6],          # orientation outside [-0.5, 0.5]
            [1, 1, 0.0],          # joint of robot 1 outside
            [5, 1, 3.2 - 2 * math.pi],  # cell 1: orientation in [3.0, 3.5] modulo 2 pi
            [5, 1, 3.2]]          # cell 1, fine
    q = [[[-0.5], [-0.5], [-0.5], [-0.5], [0.0], [0.0]],
         [[-0.5], [-0.5], [-0.5], [0.2], [0.0], [0.0]]]
    rec = _recording(t, pose, q, ready=[ReadyRecord(0, 1, 0.38), ReadyRecord(1, 1, 0.37)])
    cell = executing_cell(rec.t, cell_starts(rec.ready, 2, 2, DELAY))
    assert cell.tolist() == [0, 0, 0, 0, 1, 1]
    assert outside_cell(plan, rec, cell).tolist() == [False, True, True, True, False, False]


def test_goal_means_within_tolerance_and_at_rest():
    goal = (5.0, 1.0, math.pi)
    pos, ori = goal_errors(np.array([[5.003, 1.004, -math.pi + 0.005]]), goal)
    assert math.isclose(pos[0], 0.005) and math.isclose(ori[0], 0.005, abs_tol=1e-12)
    assert at_goal(np.array([5.003, 1.004, -math.pi + 0.005]), np.zeros(3), goal)[0]
    assert not at_goal(np.array([5.003, 1.004, math.pi]), np.array([0.05, 0, 0]), goal)[0]
    assert not at_goal(np.array([5.02, 1.0, math.pi]), np.zeros(3), goal)[0]


def test_internal_force_is_what_exceeds_an_equal_share():
    squeeze = [np.array([[5.0, 0.0, 0.0]]), np.array([[-5.0, 0.0, 0.0]])]
    rec = _recording([0.0], [[1, 1, 0]], [[[0.0]], [[0.0]]], wrench=squeeze)
    assert np.allclose(internal_forces(rec), [[5.0, 5.0]])
    assert np.allclose(object_wrench(rec), [[0.0, 0.0, 0.0]])
    push = [np.array([[3.0, 1.0, 0.2]]), np.array([[3.0, 1.0, -0.1]])]
    rec = _recording([0.0], [[1, 1, 0]], [[[0.0]], [[0.0]]], wrench=push)
    assert np.allclose(internal_forces(rec), 0.0)
    assert np.allclose(object_wrench(rec), [[6.0, 2.0, 0.1]])


def test_the_run_is_measured_up_to_the_first_state_at_the_goal():
    scenario = load_scenario(SCENARIOS / 'open_room.yaml')
    gx, gy, gt = scenario.goal_object
    plan = _plan()
    t = [0.0, 1.0, 2.0, 3.0, 4.0]
    pose = [[1, 1, 0.0], [3.5, 1, 0.0], [gx + 0.5, gy, gt], [gx, gy, gt], [gx + 1, gy, gt]]
    q = [[[-0.5]] * 5, [[-0.5]] * 5]
    rec = _recording(t, pose, q, ready=[ReadyRecord(0, 1, 1.0), ReadyRecord(1, 1, 1.0)])
    span = measured_span(rec, plan, scenario, DELAY)
    assert span.reached_goal and span.stop == 4
    m = compute_metrics(rec, plan, scenario, span, ready_messages=2, wall_time=7.0)
    assert m.reached_goal and m.sim_time == 3.0 and m.position_error == 0.0
    # The goal (7, 4.5) is outside the hand-made cell 1, and the pose at t = 2 too.
    assert m.invariance_violations == 2 and [v['t'] for v in m.first_violations] == [2.0, 3.0]
    assert m.planner_seconds == 1.5 and m.cells == 2 and m.robots == 2
    assert 'wall_time' not in m.deterministic()
    # open_room's start lies outside the hand-made first region: no way, no room.
    assert m.narrowest_way['cell'] == 0 and m.narrowest_way['room'] == 0.0
    assert m.narrowest_way['at'] is None and not m.narrowest_way['straight']
    # From (1, 1) the first leg runs straight along the 2 m strip to the
    # transition point in the overlap (x in [3, 4]), pulled towards the goal
    # (7, 4.5) and so nearer the strip's edge; the second ends outside its
    # region, at the goal (no room: thin whatever the governor).
    task = scenario.with_task((1.0, 1.0, 0.0), scenario.start_joints, scenario.goal_object)
    m = compute_metrics(rec, plan, task, span, ready_messages=2, wall_time=7.0)
    first = way_entries(plan, task)[0]
    assert 0.05 < first['room'] < 1.0 and first['at'][0] >= 3.0 and first['straight']
    assert [e['cell'] for e in m.thin_ways] == []      # free_room 0: nothing is thin
    thin = compute_metrics(rec, plan, task, span, ready_messages=2, wall_time=7.0,
                           free_room=4.0)
    assert [e['cell'] for e in thin.thin_ways] == [0, 1]
    assert thin.narrowest_way['cell'] == 1 and thin.narrowest_way['room'] == 0.0
