"""Independent checks of a plan against the scenario model.

Uses only the scenario model's collision rule (transport_common.footprint),
none of the planner's approximations: the tests and the benchmarks use it to
check that every configuration of every cell is really free."""
from __future__ import annotations

import itertools

import numpy as np
import shapely

from transport_common.footprint import configuration_problems
from transport_common.plan import CellPlan, PlanCell, PlanStatus, plan_problems
from transport_common.scenario import Configuration, Scenario


def points_in(region, n: int, rng) -> list[tuple[float, float]]:
    """``n`` random points of ``region`` plus its boundary vertices."""
    minx, miny, maxx, maxy = region.bounds
    pts: list[tuple[float, float]] = []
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


def plan_violations(scenario: Scenario, plan: CellPlan, n_random: int = 60,
                    seed: int = 0) -> list[str]:
    """Every problem found (empty: the plan is valid): a sampled configuration
    of a cell that is not free, consecutive cells that do not overlap, the
    start outside the first cell or the goal pose outside the last."""
    rng = np.random.default_rng(seed)
    if plan.status != PlanStatus.FOUND or not plan.cells:
        return [f'no cells (status {plan.status})']
    out = list(plan_problems(plan, scenario.joint_counts, min_overlap=1e-6))
    for i, cell in enumerate(plan.cells):
        for config in cell_configurations(cell, n_random, rng):
            problems = configuration_problems(scenario, config)
            if problems:
                out.append(f'cell {i}: {config}: {problems[0]}')
    sx, sy, st = scenario.start_object
    if not plan.cells[0].contains(sx, sy, st, scenario.start_joints):
        out.append('the start configuration is not in the first cell')
    gx, gy, gt = scenario.goal_object
    last = plan.cells[-1]
    if not last.contains_states([[gx, gy, gt]], {})[0]:
        out.append('the goal pose is not in the last cell')
    return out
