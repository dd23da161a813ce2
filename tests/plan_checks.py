"""Independent checks of a plan against the scenario model (no planner code)."""
from __future__ import annotations

import itertools

import numpy as np
import shapely

from transport_common.footprint import configuration_problems
from transport_common.plan import CellPlan, PlanCell, angle_in_interval, plan_problems
from transport_common.scenario import Configuration, Scenario


def points_in(region, n: int, rng) -> list[tuple[float, float]]:
    """``n`` random points of ``region`` plus its boundary vertices."""
    minx, miny, maxx, maxy = region.bounds
    pts = []
    while len(pts) < n:
        x, y = rng.uniform(minx, maxx), rng.uniform(miny, maxy)
        if region.covers(shapely.Point(x, y)):
            pts.append((x, y))
    for poly in region.geoms:
        pts.extend(list(poly.exterior.coords)[:-1])
    return pts


def cell_configurations(cell: PlanCell, n_random: int, rng):
    """Random configurations of the cell, and the corners of its intervals at
    points of its region (boundary vertices included)."""
    boxes = [cell.theta] + [iv for box in cell.joints for iv in box]
    counts = [len(box) for box in cell.joints]

    def split(values):
        out, k = [], 0
        for n in counts:
            out.append(tuple(values[k:k + n]))
            k += n
        return tuple(out)

    pts = points_in(cell.region, n_random, rng)
    for (x, y) in pts[:n_random]:
        vals = [rng.uniform(lo, hi) for lo, hi in boxes]
        yield Configuration(x, y, vals[0], split(vals[1:]))
    corners = list(itertools.product(*boxes))
    for (x, y) in pts:
        c = corners[rng.integers(len(corners))]
        yield Configuration(x, y, c[0], split(c[1:]))
    for c in corners:
        x, y = pts[rng.integers(len(pts))]
        yield Configuration(x, y, c[0], split(c[1:]))


def check_plan(scenario: Scenario, plan: CellPlan, n_random: int = 60, seed: int = 0) -> None:
    """Assert every sampled configuration of every cell is free, consecutive
    cells overlap, the start lies in the first cell and the goal pose in the last."""
    rng = np.random.default_rng(seed)
    assert plan.status == 'found' and plan.cells
    assert plan_problems(plan, scenario.joint_counts, min_overlap=1e-6) == []
    for i, cell in enumerate(plan.cells):
        for config in cell_configurations(cell, n_random, rng):
            problems = configuration_problems(scenario, config)
            assert not problems, f'cell {i}: {config}: {problems}'
    sx, sy, st = scenario.start_object
    assert plan.cells[0].contains(sx, sy, st, scenario.start_joints)
    gx, gy, gt = scenario.goal_object
    last = plan.cells[-1]
    assert angle_in_interval(gt, last.theta)
    assert last.region.covers(shapely.Point(gx, gy))
