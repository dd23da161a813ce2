"""Seeded generator of warehouse layouts of the kinds users have, for the
planner benchmark (bench/warehouses.py) and the planner's generalisation
tests (tests/test_generated_layouts.py).

    layout(seed) -> Layout          # the same seed always gives the same layout

Kinds (units m, rad; the scenario format of docs/scenario-format.md):

* ``serpentine``: 1-4 shelves across the hall, attached alternately to the
  left and the right wall, so the only route snakes through every aisle;
* ``grid``: a grid of 1-4 shelf blocks with aisles all round (several routes);
* ``l_hall``: an L-shaped hall whose legs are joined by a doorway in a wall.

Teams: the shipped scenarios' teams (``pair`` of warehouse.yaml, ``three`` of
three_robots.yaml, ``four`` of four_robots.yaml), placed with their object in
an aisle at the start and another at the goal.

About a third of the layouts are *infeasible by construction*, each with the
reason it cannot be solved: a serpentine whose last turn is walled off (the
goal's aisle is sealed: the free workspace is disconnected), or an L-hall
whose doorway is narrower than the smallest width of a robot's base (every
base must pass the doorway to get from the start's leg to the goal's).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parent.parent
TEAMS = {'pair': 'warehouse', 'three': 'three_robots', 'four': 'four_robots'}
KINDS = ('serpentine', 'grid', 'l_hall')


@dataclass(frozen=True)
class Layout:
    """A generated scenario (a dict in the scenario format) and what it is."""

    seed: int
    kind: str
    team: str
    infeasible_by_construction: str   # '' or why no path exists
    scenario: dict

    @property
    def name(self) -> str:
        return self.scenario['name']

    def write(self, directory: Path) -> Path:
        path = Path(directory) / f'{self.name}.yaml'
        path.write_text(yaml.safe_dump(self.scenario, sort_keys=False))
        return path


def _team(name: str) -> dict:
    data = yaml.safe_load((REPO / 'config' / 'scenarios' / f'{TEAMS[name]}.yaml').read_text())
    return {k: data[k] for k in ('object', 'robots')} | {
        'start_theta': data['start']['object'][2], 'joints': data['start']['joints']}


def _r(v) -> float:
    return round(float(v), 3)


def _rect(x0, y0, x1, y1) -> list:
    return [[_r(x0), _r(y0)], [_r(x1), _r(y0)], [_r(x1), _r(y1)], [_r(x0), _r(y1)]]


def _team_extent(team: dict, theta: float) -> tuple[float, float]:
    """Half extents (x, y) of the team's footprint about the object's origin at
    orientation theta, joints at the start: where the start and goal fit."""
    from transport_common.footprint import placed_polygons
    from transport_common.scenario import Configuration, scenario_from_dict
    probe = scenario_from_dict({
        'name': 'probe', 'workspace': {'boundary': _rect(-50, -50, 50, 50)},
        'object': team['object'], 'robots': team['robots'],
        'start': {'object': [0.0, 0.0, theta], 'joints': team['joints']},
        'goal': {'object': [0.0, 0.0, theta]}})
    config = Configuration(0.0, 0.0, theta, tuple(tuple(q) for q in team['joints']))
    xs, ys = [], []
    for poly in placed_polygons(probe, config).values():
        minx, miny, maxx, maxy = poly.bounds
        xs += [abs(minx), abs(maxx)]
        ys += [abs(miny), abs(maxy)]
    return max(xs), max(ys)


def _base_min_width(team: dict) -> float:
    widths = []
    for robot in team['robots']:
        pts = np.asarray(robot['base']['shape'], dtype=float)
        widths.append(min(np.ptp(pts[:, 0]), np.ptp(pts[:, 1])))
    return min(widths)


def _serpentine(rng, team, sealed: bool):
    n = int(rng.integers(1, 5))
    theta = 0.0
    ex, ey = _team_extent(team, theta)
    aisle_min = max(1.0, 2 * ey + 0.2)
    depth = float(rng.uniform(0.6, 1.0))
    while n > 1 and (n + 1) * aisle_min + n * depth > 12.0:
        n -= 1
    aisle = float(rng.uniform(aisle_min, max(aisle_min + 0.3, 2.5)))
    height = (n + 1) * aisle + n * depth
    if height > 12.0:
        aisle = max(aisle_min, (12.0 - n * depth) / (n + 1))
        height = (n + 1) * aisle + n * depth
    width = float(rng.uniform(max(6.0, 2 * ex + 3.0), 12.0))
    gap = float(rng.uniform(max(aisle, 2 * ex * 0.75), max(aisle, 2 * ex * 0.75) + 1.0))
    gap = min(gap, width - 2 * ex - 0.5)
    obstacles = []
    for i in range(n):
        y0 = (i + 1) * aisle + i * depth
        if i % 2 == 0:
            obstacles.append(_rect(0.0, y0, width - gap, y0 + depth))
        else:
            obstacles.append(_rect(gap, y0, width, y0 + depth))
    if sealed:  # wall off the last turn: the goal's aisle is unreachable
        y0 = n * aisle + (n - 1) * depth
        x0, x1 = (width - gap, width) if (n - 1) % 2 == 0 else (0.0, gap)
        obstacles.append(_rect(x0, y0, x1, y0 + depth))
    start = [ex + 0.3, aisle / 2, theta]
    top = height - aisle / 2
    goal_x = width - ex - 0.3 if n % 2 == 0 else ex + 0.3
    goal = [goal_x, top, theta + (math.pi if rng.random() < 0.5 else 0.0)]
    why = ('the last turn is walled off: the goal aisle is disconnected from the start'
           if sealed else '')
    return _rect(0, 0, width, height), obstacles, start, goal, why


def _grid(rng, team):
    rows, cols = [(1, 1), (1, 2), (2, 1), (2, 2), (1, 3), (3, 1), (1, 4)][int(rng.integers(0, 7))]
    theta = 0.0
    ex, ey = _team_extent(team, theta)
    low = max(1.0, 2 * ey + 0.2, 2 * ex * 0.6)
    aisle = float(rng.uniform(low, max(low + 0.3, 2.5)))
    while cols > 1 and (cols + 1) * aisle + cols * 0.8 > 12.0:
        cols -= 1
    while rows > 1 and (rows + 1) * aisle + rows * 0.8 > 12.0:
        rows -= 1
    width = float(rng.uniform(max(6.0, (cols + 1) * aisle + cols * 0.8), 12.0))
    height = float(rng.uniform(max(6.0, (rows + 1) * aisle + rows * 0.8), 12.0))
    bw = (width - (cols + 1) * aisle) / cols
    bh = (height - (rows + 1) * aisle) / rows
    obstacles = [_rect(aisle + c * (bw + aisle), aisle + r * (bh + aisle),
                       aisle + c * (bw + aisle) + bw, aisle + r * (bh + aisle) + bh)
                 for r in range(rows) for c in range(cols)]
    start = [ex + 0.3, aisle / 2, theta]
    goal = [width - ex - 0.3, height - aisle / 2, theta + float(rng.choice([0.0, math.pi]))]
    return _rect(0, 0, width, height), obstacles, start, goal, ''


def _l_hall(rng, team, narrow: bool):
    theta = 0.0
    ex, ey = _team_extent(team, theta)
    side = float(rng.uniform(max(7.0, 4 * ex + 2.5), 12.0))
    leg_low = max(3.0, 2 * ex + 1.0, 2 * ey + 1.6)
    leg = float(rng.uniform(leg_low, max(leg_low + 0.3, side / 2 + 1.0)))
    boundary = [[0, 0], [round(side, 3), 0], [round(side, 3), round(leg, 3)],
                [round(leg, 3), round(leg, 3)], [round(leg, 3), round(side, 3)],
                [0, round(side, 3)]]
    wall_x, thick = round(leg + float(rng.uniform(0.5, 1.5)), 3), 0.3
    if narrow:
        door = float(rng.uniform(0.5, 0.9)) * _base_min_width(team)
    else:
        low = max(1.2, 2 * ey + 0.4)
        door = float(rng.uniform(low, max(low + 0.3, min(leg - 0.4, 2.5))))
    y0 = float(rng.uniform(0.2, leg - door - 0.2))
    obstacles = [_rect(wall_x, 0.0, wall_x + thick, y0),
                 _rect(wall_x, y0 + door, wall_x + thick, leg)]
    start = [leg / 2, side - ex - 0.4, math.pi / 2]
    goal = [side - ex - 0.3, leg / 2, float(rng.choice([0.0, math.pi]))]
    why = (f'the doorway ({door:.2f} m) is narrower than the robots\' bases '
           f'({_base_min_width(team):.2f} m)' if narrow else '')
    return boundary, obstacles, start, goal, why


def layout(seed: int) -> Layout:
    """The layout of ``seed``: kind, team and geometry all drawn from it (drawn
    again, from the same generator, until the start and goal are free)."""
    from transport_common.scenario import ScenarioError, scenario_from_dict
    rng = np.random.default_rng(seed)
    kind = KINDS[seed % 3]
    team_name = ['pair', 'pair', 'pair', 'three', 'four'][int(rng.integers(0, 5))]
    team = _team(team_name)
    infeasible = kind != 'grid' and rng.random() < 0.5   # a third of all layouts
    for _ in range(100):
        if kind == 'serpentine':
            boundary, obstacles, start, goal, why = _serpentine(rng, team, infeasible)
        elif kind == 'grid':
            boundary, obstacles, start, goal, why = _grid(rng, team)
        else:
            boundary, obstacles, start, goal, why = _l_hall(rng, team, infeasible)
        scenario = {
            'name': f'gen_{seed:03d}_{kind}_{team_name}',
            'workspace': {'boundary': boundary, 'obstacles': obstacles},
            'object': team['object'], 'robots': team['robots'],
            'start': {'object': [round(float(v), 4) for v in start], 'joints': team['joints']},
            'goal': {'object': [round(float(v), 4) for v in goal]},
        }
        try:
            scenario_from_dict(scenario)
        except ScenarioError:
            continue
        return Layout(seed, kind, team_name, why, scenario)
    raise RuntimeError(f'seed {seed}: no layout with a free start and goal in 100 draws')
