"""Whether a transport still makes progress (``./transport run``'s stalled
outcome and a served goal's, docs/usage.md "Goals as actions"): a transition, or
the object coming ``PROGRESS_STEP`` closer to its current target."""
from __future__ import annotations

import math

from transport_common.plan import CellPlan, transition_points

PROGRESS_STEP = 0.01    # m closer to the current target that counts as progress


class ProgressWatch:
    """Progress along ``plan`` from ``start`` to ``goal`` (x, y[, theta],
    world frame, m; the robots' transition points are computed from both):
    a transition, or the object coming at least ``PROGRESS_STEP`` m closer
    to its current target (the next transition point, or the goal in the
    last cell). ``update`` returns the words for a run with neither for
    ``window`` s of simulated time, else None."""

    def __init__(self, plan: CellPlan, start, goal, window: float):
        self.targets = transition_points(plan.cells, start, goal) + \
            [(float(goal[0]), float(goal[1]))]
        self.window = window
        self.cell, self.best, self.since = -1, math.inf, 0.0

    def update(self, t: float, cell: int, position) -> str | None:
        tx, ty = self.targets[cell]
        d = math.hypot(position[0] - tx, position[1] - ty)
        if cell != self.cell or d < self.best - PROGRESS_STEP:
            self.cell, self.best, self.since = cell, d, t
            return None
        if t - self.since < self.window:
            return None
        what = 'the goal' if cell == len(self.targets) - 1 else \
            f'the transition point to cell {cell + 2}'
        return (f'no progress for {t - self.since:.1f} s of simulated time in cell {cell + 1} '
                f'of {len(self.targets)}: the object at ({position[0]:.3f}, '
                f'{position[1]:.3f}) m, {d:.3f} m from {what} ({tx:.3f}, {ty:.3f}), no '
                f'closer since t = {self.since:.2f} s')
