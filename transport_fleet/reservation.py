"""Reservations between teams: the floor area a team may cover in a cell.

A team executing cell c keeps its configuration in the cell (the paper's
invariance, certified by the planner and kept by the controllers): its
object at a position p of the cell's region R_c, its orientation and
joints in the cell's box B_c. Each convex part of the team then lies in
p + O(part, B_c), where O is the part's over-approximation on the box
(transport_planner.approximation.over_part: a convex polygon, object frame,
containing the part at every configuration of the box). So the team covers
no point outside

    A_c = ∪_parts R_c ⊕ O(part, B_c)        (the cell's swept area)

however it moves inside the cell, and, at a transition, while its state is
in both cells, nothing outside A_c ∪ A_{c+1}.

The rule every team applies (through whatever carries reservations: a
traffic node or a shared book): a team enters cell c + 1 only once it holds
A_{c+1}, and it may hold an area only when that meets no area another team
holds; it releases A_c once its state has left cell c. If every team obeys,
two teams' footprints lie in areas held at the same time by different
teams, which do not meet, so no two teams touch, whatever their timing.

Pure: shapely, numpy and the planner's geometry; no rclpy.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely

from transport_common.plan import CellPlan, PlanCell
from transport_planner.approximation import VirtualRobot, over_part
from transport_planner.freespace import dilate_by_convex


def cell_box(cell: PlanCell) -> tuple[np.ndarray, np.ndarray]:
    """The cell's box as the planner's parameter vectors (theta, then every
    robot's joints robot-major; rad or m)."""
    lo = [cell.theta[0]] + [iv[0] for robot in cell.joints for iv in robot]
    hi = [cell.theta[1]] + [iv[1] for robot in cell.joints for iv in robot]
    return np.array(lo, float), np.array(hi, float)


def swept_area(vr: VirtualRobot, cell: PlanCell):
    """A_c: the floor area (world frame, m) that holds every part of the team
    at every configuration of ``cell``."""
    lo, hi = cell_box(cell)
    pieces = [dilate_by_convex(cell.region, over_part(vr, part, lo, hi, 0.0))
              for part in vr.parts]
    return shapely.union_all(pieces)


def plan_areas(vr: VirtualRobot, plan: CellPlan) -> list:
    """The swept area of every cell of ``plan``, in order."""
    return [swept_area(vr, cell) for cell in plan.cells]


@dataclass
class ReservationBook:
    """The areas each team holds, keyed by the team's cell index: the shared
    record the rule above is applied on."""

    held: dict[str, dict[int, shapely.Geometry]] = field(default_factory=dict)

    def blocker(self, team: str, area) -> str | None:
        """The first other team holding an area that meets ``area``, or None."""
        for other, areas in self.held.items():
            if other != team and any(a.intersects(area) for a in areas.values()):
                return other
        return None

    def reserve(self, team: str, cell: int, area) -> str | None:
        """Hold ``area`` for ``team``'s ``cell`` unless another team's area
        meets it: None when held, else the team in the way."""
        other = self.blocker(team, area)
        if other is None:
            self.held.setdefault(team, {})[cell] = area
        return other

    def reserve_all(self, team: str, areas: dict) -> str | None:
        """Hold every area of ``areas`` (cell -> area) for ``team``, or none
        of them: None when held, else the first team in the way."""
        for area in areas.values():
            other = self.blocker(team, area)
            if other is not None:
                return other
        self.held.setdefault(team, {}).update(areas)
        return None

    def release(self, team: str, cell: int) -> None:
        """``team`` has left ``cell``: its area is free for the others."""
        self.held.get(team, {}).pop(cell, None)
