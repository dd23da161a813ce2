"""A start or goal closer to an obstacle than the safety margin: its way
out (or in).

The planner's cells keep ``safety_margin`` from every wall and obstacle, so
a valid start that keeps less (a team parked 8 mm from a shelf, with a 3 cm
margin) lies in no cell, and the plan was ``limit``. Here the start gets a
cell of its own, certified as every cell is (the under-approximation of its
box, Eq. 8) but with the margin the start can keep: half its clearance.
The cell is a straight translation of the object, orientation and joints
held within a box so small that they sweep at most a quarter of the
clearance, from the start to the nearest *way out*, a position as far from
the start as needed for the whole system to keep 1.5 times the full margin;
its region reaches 0.25 m beyond that way, no further.
The rest of the plan goes from the way out with the full margin, and the
cells join there. So every configuration of the plan is free; only its
first cell keeps less than ``safety_margin``, and never less than half of
what the start has.

A goal that close is the same in reverse (:func:`way_in`): its own cell is
the plan's last, from the goal's way out, where the rest of the plan ends
at the goal's orientation and the joints chosen for it (the format gives
no goal joints: the start's, or the middle of their limits, whichever
keeps more), so that the two cells join.

Pure: shapely, numpy and the planner's geometry; no rclpy.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Point

from transport_common.footprint import is_free, placed_polygons
from transport_common.model import Configuration, Scenario
from transport_common.plan import PlanCell
from transport_planner.cell_geometry import CellGeometry, polygons_of

WAY_OUT = 1.5        # the way out keeps this many times the margin
KEPT = 0.5           # the start's cell keeps this share of the start's clearance
SWEEP = 0.25         # its box's orientation and joints sweep at most this share of it
STEP = 0.01          # m between the points of the translation checked
DIRECTIONS = 32      # directions tried, the one away from the nearest obstacle first
MAX_REACH = 1.0      # m: the furthest way out looked for
NEAR = 0.25          # m: the start's cell reaches this far beyond its way out, no further


@dataclass(frozen=True)
class WayOut:
    """A start's (or goal's) own cell and where the rest of the plan begins (or ends).

    ``end``: 'start' or 'goal'; ``clearance``: its (m); ``margin``: what its
    cell keeps (m); ``exit``: the object pose the rest is planned from (a
    start's) or to (a goal's) (x, y m, θ rad); ``joints``: the
    configuration's joints there (rad or m, one tuple per robot)."""

    cell: PlanCell
    exit: tuple[float, float, float]
    clearance: float
    margin: float
    end: str = 'start'
    joints: tuple[tuple[float, ...], ...] = ()

    def note(self, safety_margin: float) -> str:
        """What the plan's summary and the planner's log say of it."""
        which = 'first' if self.end == 'start' else 'last'
        others = 'every later cell' if self.end == 'start' else 'every earlier cell'
        return (f'the {self.end} keeps {self.clearance * 1000:.1f} mm from the walls, less '
                f'than safety_margin {safety_margin:g} m: its own {which} cell keeps at least '
                f'{self.margin * 1000:.1f} mm, {others} the margin (its way '
                f'{"out" if self.end == "start" else "in"}: '
                f'({self.exit[0]:.3f}, {self.exit[1]:.3f}))')


def clearance(scenario: Scenario, config: Configuration) -> float:
    """The least distance (m) from any component at ``config`` to the free
    workspace's boundary (0 if one is not inside it)."""
    free = scenario.workspace.free
    edge = free.boundary
    polys = list(placed_polygons(scenario, config).values())
    if not all(free.contains_properly(p) for p in polys):
        return 0.0
    return float(min(shapely.distance(edge, p) for p in polys))


def _directions(scenario: Scenario, config: Configuration) -> np.ndarray:
    """(DIRECTIONS, 2) unit vectors, the one away from the obstacle nearest
    the system first, then round the circle from it."""
    edge = scenario.workspace.free.boundary
    nearest = min(placed_polygons(scenario, config).values(),
                  key=lambda p: shapely.distance(edge, p))
    a, b = shapely.shortest_line(nearest, edge).coords
    away = np.arctan2(a[1] - b[1], a[0] - b[0])
    angles = away + np.pi * np.concatenate(
        [[0.0], *[[k / (DIRECTIONS // 2), -k / (DIRECTIONS // 2)]
                  for k in range(1, DIRECTIONS // 2)], [1.0]])
    return np.stack([np.cos(angles), np.sin(angles)], axis=1)


def _box(geometry: CellGeometry, config: Configuration, room: float):
    """The box about ``config`` whose orientation and joints sweep at most
    ``room`` m: each of the n parameters moves any point by at most room / n."""
    centre = np.array([config.theta, *[v for qk in config.joints for v in qk]], float)
    radii = np.maximum(geometry.sweep_radii, 1e-9)
    half = room / (len(centre) * radii)
    return centre - half, centre + half


def way_out(scenario: Scenario, config: Configuration, safety_margin: float,
            geometry: CellGeometry | None = None) -> WayOut | None:
    """The start cell and way out of a start ``config`` that keeps less than
    ``safety_margin``, or None when there is none within MAX_REACH along a
    straight translation (the planner then answers as before)."""
    d0 = clearance(scenario, config)
    if d0 <= 0.0 or d0 >= safety_margin:
        return None
    margin = KEPT * d0
    geometry = geometry or CellGeometry(scenario, margin)
    lo, hi = _box(geometry, config, SWEEP * d0)
    start = np.array([config.x, config.y])
    for u in _directions(scenario, config):
        for reach in np.arange(STEP, MAX_REACH + 1e-9, STEP):
            exit_config = Configuration(config.x + reach * u[0], config.y + reach * u[1],
                                        config.theta, config.joints)
            if clearance(scenario, exit_config) >= WAY_OUT * safety_margin:
                break
        else:
            continue
        points = start + np.outer(np.linspace(0.0, reach, int(np.ceil(reach / STEP)) + 1), u)
        if not geometry.box_may_hold(lo, hi, points):
            continue   # the way out leaves the cell's margin somewhere: another direction
        region = _component_holding(geometry, lo, hi, points)
        if region is None:
            continue
        # Only near the start does the plan keep less than the margin.
        region = region.intersection(shapely.LineString(points).buffer(NEAR))
        region = MultiPolygon([q for q in polygons_of(region)
                               if all(q.covers(Point(pt)) for pt in points)])
        if region.is_empty:
            continue
        joints = []
        k = 1
        for qk in config.joints:
            joints.append(tuple((float(lo[k + j]), float(hi[k + j])) for j in range(len(qk))))
            k += len(qk)
        cell = PlanCell(theta=(float(lo[0]), float(hi[0])), joints=tuple(joints),
                        region=region)
        return WayOut(cell, (float(points[-1][0]), float(points[-1][1]), config.theta),
                      d0, margin, joints=config.joints)
    return None


def goal_joint_choices(scenario: Scenario) -> list[tuple[tuple[float, ...], ...]]:
    """The joints a goal inside the margin is reached with, in order of
    preference: the start's, then the middle of every joint's limits."""
    middle = tuple(tuple(0.5 * (j.limits[0] + j.limits[1]) for j in r.arm.joints)
                   for r in scenario.robots)
    return [scenario.start_joints, middle]


def way_in(scenario: Scenario, safety_margin: float) -> WayOut | None:
    """The last cell and its way out of a goal pose that keeps less than
    ``safety_margin`` with every joint choice of :func:`goal_joint_choices`
    (with the one that keeps most), or None when one keeps the margin (the
    planner then plans to the goal as usual) or none is free."""
    choices = [Configuration(*scenario.goal_object, joints=q)
               for q in goal_joint_choices(scenario)]
    kept = [clearance(scenario, c) if is_free(scenario, c) else 0.0 for c in choices]
    if max(kept) >= safety_margin:
        return None
    out = way_out(scenario, choices[int(np.argmax(kept))], safety_margin)
    return None if out is None else replace(out, end='goal')


def _component_holding(geometry: CellGeometry, lo, hi, points: np.ndarray):
    """The component of the box's under region that holds every point, as a
    MultiPolygon, or None. Computed in a window round the points: a subset
    of the region (the window's edge counts as a wall), exact near them."""
    reach = geometry.system_radius + 1.0
    window = (float(points[:, 0].min() - reach), float(points[:, 1].min() - reach),
              float(points[:, 0].max() + reach), float(points[:, 1].max() + reach))
    region = geometry.under_region_holding(lo, hi, points, window)
    if region is None:
        return None
    for piece in polygons_of(region):
        if all(piece.covers(Point(p)) for p in points):
            return MultiPolygon([piece])
    return None
