"""Benchmark: the planner against OMPL's RRTConnect on layout families that
neither the shipped scenarios nor bench/layouts.py cover.

    ./transport env -- python bench/families.py [--families all] [--limit 60] [--out DIR]
    ./transport env -- python bench/families.py --held-out [--families all]
    ./transport env -- python bench/families.py --merge bench/results/families_*.jsonl

Families (seeded: the same index always gives the same layout; units m, rad):

* ``rooms``: open rooms 7-11 m with 5-9 boxes turned by random angles and
  round pillars; the warehouse's pair of robots, every third layout the
  three-robot team;
* ``hairpin``: serpentine floors of 1-3 shelves with U-turns at the shelf
  ends, aisles 1.5-2.3 m, the whole floor turned by a random angle (walls at
  any angle);
* ``movingai``: the MovingAI MAPF benchmark's warehouse floor
  warehouse-10-20-10-2-1 (bench/maps/, 200 shelves; Sturtevant, "Benchmarks
  for Grid-Based Pathfinding", 2012), cells scaled to 1.8-2.5 m: crops of
  12-40 shelves with the open band beside them, and the whole floor at 2 m
  (318 x 122 m);
* ``close``: rooms whose start and goal footprints are 3.5-5 cm from a box
  (the safety margin is 3 cm);
* ``teams``: three- and four-robot teams in cluttered rooms;
* ``gaps``: infeasible by construction: a wall at a random angle across a
  room with one gap 50-90 % of the bases' smallest width;
* ``angled_gaps``: the same with the wall at exactly 0, 19 or 45 degrees
  (axis-aligned walls are a proof's hard case) and the gap 87.5 % of a base
  in three places along it;
* ``movingai_floor``: the whole MovingAI floor at 2 m, start and goal
  anywhere in its open areas and aisles (heading along a one-cell aisle).

Each layout is planned by both planners in fresh processes, one after the
other (bench/planner_vs_ompl.py --one), and each JSON line is printed as it
comes; the tables are bench/warehouses.py's. Every layout is reported,
including those that fail.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon, box

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from layouts import Layout, _base_min_width, _team, _team_extent  # noqa: E402
from warehouses import merged_rows, report, run  # noqa: E402

MOVINGAI_MAP = HERE / 'maps' / 'warehouse-10-20-10-2-1.map'
COUNTS = {'rooms': 12, 'hairpin': 12, 'movingai': 11, 'close': 10, 'teams': 10, 'gaps': 10,
          'angled_gaps': 9, 'movingai_floor': 6}
# --held-out: the next HELD_OUT indices of every family, layouts nobody tuned
# on (the planner's choices were measured on the first COUNTS)
HELD_OUT = 6


def _ring(poly) -> list:
    return [[round(float(x), 4), round(float(y), 4)] for x, y in poly.exterior.coords[:-1]]


def _pillar(x, y, r, n=16) -> Polygon:
    a = 2 * math.pi * np.arange(n) / n
    return Polygon(np.column_stack([x + r * np.cos(a), y + r * np.sin(a)]))


def _turned_box(x, y, w, h, angle) -> Polygon:
    return shapely.affinity.rotate(box(x - w / 2, y - h / 2, x + w / 2, y + h / 2), angle,
                                   use_radians=True)


def _scenario(name, boundary, obstacles, team, start, goal) -> dict:
    return {'name': name,
            'workspace': {'boundary': boundary, 'obstacles': obstacles},
            'object': team['object'], 'robots': team['robots'],
            'start': {'object': [round(float(v), 4) for v in start], 'joints': team['joints']},
            'goal': {'object': [round(float(v), 4) for v in goal]}}


def _valid(scenario: dict, clearance: float) -> bool:
    """A valid scenario whose start and goal footprints keep ``clearance`` m
    from every wall and obstacle."""
    from transport_common.scenario import ScenarioError, scenario_from_dict
    try:
        model = scenario_from_dict(scenario)
    except ScenarioError:
        return False
    free = model.workspace.free.buffer(-clearance)
    team = {'object': scenario['object'], 'robots': scenario['robots'],
            'joints': scenario['start']['joints']}
    return all(free.contains(_footprint(team, scenario[end]['object']))
               for end in ('start', 'goal'))


def _clear_of(obstacles: list, team: dict, poses, distance: float) -> list:
    """The obstacles farther than ``distance`` from the team's footprint at
    every one of ``poses`` (so that starts and goals keep room to move)."""
    fps = [_footprint(team, p) for p in poses]
    return [o for o in obstacles if all(o.distance(fp) > distance for fp in fps)]


def _draw(make, tries=200, clearance=0.1):
    for _ in range(tries):
        out = make()
        if out is not None and _valid(out[0], clearance):
            return out
    raise RuntimeError('no valid layout in 200 draws')


def _cluttered(rng, team, name, size, count, margin, radius, box_w, box_h, end_x, end_y):
    """A room of ``size`` ((lo, hi) of w and of h, m) with ``count`` ((lo, hi))
    obstacles, 30 % of them round pillars of ``radius``, the rest boxes of
    ``box_w`` x ``box_h`` turned by any angle, at least ``margin`` (x, y) m
    from the walls; the start ``end_x`` ((lo, hi)) from the left wall, the goal as
    far from the right one, both ``end_y`` from the top and bottom walls and
    turned by any angle; no obstacle within 0.4 m of their footprints."""
    w, h = rng.uniform(*size[0]), rng.uniform(*size[1])
    obstacles = []
    for _ in range(int(rng.integers(*count))):
        x, y = rng.uniform(margin[0], w - margin[0]), rng.uniform(margin[1], h - margin[1])
        if rng.random() < 0.3:
            obstacles.append(_pillar(x, y, rng.uniform(*radius)))
        else:
            obstacles.append(_turned_box(x, y, rng.uniform(*box_w), rng.uniform(*box_h),
                                         rng.uniform(0, math.pi)))
    start = [rng.uniform(*end_x), rng.uniform(end_y, h - end_y), rng.uniform(-math.pi, math.pi)]
    goal = [rng.uniform(w - end_x[1], w - end_x[0]), rng.uniform(end_y, h - end_y),
            rng.uniform(-math.pi, math.pi)]
    obstacles = _clear_of(obstacles, team, (start, goal), 0.4)
    return _scenario(name, _ring(box(0, 0, w, h)), [_ring(o) for o in obstacles], team,
                     start, goal), ''


def rooms(i: int) -> Layout:
    rng = np.random.default_rng(1000 + i)
    team_name = 'three' if i % 3 == 2 else 'pair'
    team = _team(team_name)
    s, why = _draw(lambda: _cluttered(rng, team, f'rooms_{i:02d}_{team_name}',
                                      ((7, 11), (7, 11)), (5, 10), (2.0, 1.0), (0.15, 0.4),
                                      (0.5, 1.6), (0.4, 1.2), (1.2, 1.8), 1.5))
    return Layout(i, 'rooms', team_name, why, s)


def hairpin(i: int) -> Layout:
    rng = np.random.default_rng(2000 + i)
    team = _team('pair')
    ex, ey = _team_extent(team, 0.0)

    def make():
        n = int(rng.integers(1, 4))
        aisle, depth = rng.uniform(1.5, 2.3), rng.uniform(0.4, 0.9)
        width = rng.uniform(2 * ex + 4.0, 13.0)
        turn = rng.uniform(max(aisle, 2 * ex * 0.8), max(aisle, 2 * ex * 0.8) + 1.0)
        height = (n + 1) * aisle + n * depth
        shelves = []
        for k in range(n):
            y0 = (k + 1) * aisle + k * depth
            shelves.append(box(0, y0, width - turn, y0 + depth) if k % 2 == 0
                           else box(turn, y0, width, y0 + depth))
        angle = rng.uniform(-math.pi, math.pi)
        rot = lambda g: shapely.affinity.rotate(g, angle, origin=(0, 0), use_radians=True)  # noqa: E731
        start_local = np.array([ex + 0.3, aisle / 2])
        goal_local = np.array([width - ex - 0.3 if n % 2 == 0 else ex + 0.3, height - aisle / 2])
        c, s_ = math.cos(angle), math.sin(angle)
        R = np.array([[c, -s_], [s_, c]])
        start = [*(R @ start_local), angle]
        goal = [*(R @ goal_local), angle + (math.pi if rng.random() < 0.5 else 0.0)]
        sc = _scenario(f'hairpin_{i:02d}_{n}shelves', _ring(rot(box(0, 0, width, height))),
                       [_ring(rot(o)) for o in shelves], team, start, goal)
        return sc, ''
    s, why = _draw(make)
    return Layout(i, 'hairpin', 'pair', why, s)


def read_movingai(path: Path) -> np.ndarray:
    """A MovingAI ``.map`` grid: (height, width) bool, True where blocked
    ('@', 'O', 'T', 'W'; '.', 'G', 'S' are free). Row 0 is the map's top."""
    lines = path.read_text().splitlines()
    head = {ln.split()[0]: ln.split()[-1] for ln in lines[:4]}
    h, w = int(head['height']), int(head['width'])
    rows = lines[4:4 + h]
    return np.array([[ch not in '.GS' for ch in row[:w]] for row in rows])


def grid_obstacles(blocked: np.ndarray, scale: float) -> list[Polygon]:
    """Blocked cells as rectangles (runs of a row merged, then rows with the
    same runs merged), y up: row r of H spans y in [(H - 1 - r), (H - r)] * scale."""
    h = blocked.shape[0]
    runs: dict[tuple[int, int], list[int]] = {}
    for r in range(h):
        row = np.concatenate([[False], blocked[r], [False]])
        d = np.diff(row.astype(int))
        for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)):
            runs.setdefault((int(a), int(b)), []).append(r)
    out = []
    for (a, b), rs in runs.items():
        rs = sorted(rs)
        start = rs[0]
        for k in range(1, len(rs) + 1):
            if k == len(rs) or rs[k] != rs[k - 1] + 1:
                top, bottom = start, rs[k - 1]
                out.append(box(a * scale, (h - 1 - bottom) * scale, b * scale, (h - top) * scale))
                if k < len(rs):
                    start = rs[k]
    return out


def movingai(i: int) -> Layout:
    """Crops (i != 10) of the floor, or the whole floor (i == 10)."""
    rng = np.random.default_rng(3000 + i)
    team = _team('pair')
    grid = read_movingai(MOVINGAI_MAP)
    whole = i == 10
    scale = 2.0 if whole else float(rng.uniform(1.8, 2.5))

    def make():
        if whole:
            x0, x1, y0, y1 = 1, grid.shape[1] - 1, 1, grid.shape[0] - 1
        else:
            cols, rows = [(2, 6), (3, 4), (4, 5), (2, 10), (4, 10), (3, 8)][int(rng.integers(0, 6))]
            c0 = int(rng.integers(0, 10 - cols + 1))
            r0 = int(rng.integers(0, 20 - rows + 1))
            # the open band beside the shelves (8 cells of it), the shelves, an aisle round
            x0 = 26 + 11 * c0 - 9 if c0 > 0 else 17
            x1, y0, y1 = 26 + 11 * (c0 + cols) , 1 + 3 * r0, 2 + 3 * (r0 + rows)
        sub = grid[y0:y1, x0:x1]
        h, w = sub.shape
        obstacles = grid_obstacles(sub, scale)
        free_rows = [r for r in range(h) if not sub[r, 9:].any()]   # whole horizontal aisles
        r_goal = int(rng.choice(free_rows))
        goal = [rng.uniform(0.6, 0.9) * w * scale, (h - 0.5 - r_goal) * scale,
                float(rng.choice([0.0, math.pi]))]
        start = [rng.uniform(2.0, 6.0) * scale / 2.0 + 1.5, rng.uniform(0.3, 0.7) * h * scale,
                 rng.uniform(-math.pi, math.pi)]
        name = 'movingai_whole' if whole else f'movingai_{i:02d}_{cols * rows}shelves'
        sc = _scenario(name, _ring(box(0, 0, w * scale, h * scale)),
                       [_ring(o) for o in obstacles], team, start, goal)
        return sc, ''
    s, why = _draw(make)
    return Layout(i, 'movingai', 'pair', why, s)


def movingai_floor(i: int) -> Layout:
    """The whole floor at 2 m a cell, start and goal anywhere in its open
    areas and aisles (a free cell drawn at random; in an aisle one cell
    wide the team heads along it, elsewhere at any heading)."""
    rng = np.random.default_rng(3500 + i)
    team = _team('pair')
    grid = read_movingai(MOVINGAI_MAP)[1:-1, 1:-1]
    scale = 2.0
    h, w = grid.shape
    free_cells = np.argwhere(~grid)
    obstacles = [_ring(o) for o in grid_obstacles(grid, scale)]

    def pose():
        r, c = free_cells[int(rng.integers(0, len(free_cells)))]
        across = (c > 0 and grid[r, c - 1]) or (c < w - 1 and grid[r, c + 1])
        along = (r > 0 and grid[r - 1, c]) or (r < h - 1 and grid[r + 1, c])
        if along and not across:
            heading = float(rng.choice([0.0, math.pi]))             # a row aisle
        elif across and not along:
            heading = float(rng.choice([math.pi / 2, -math.pi / 2]))  # a column aisle
        else:
            heading = float(rng.uniform(-math.pi, math.pi))
        return [(c + 0.5) * scale, (h - 0.5 - r) * scale, heading]

    def make():
        start, goal = pose(), pose()
        if math.dist(start[:2], goal[:2]) < 20.0:
            return None
        return _scenario(f'movingai_floor_{i:02d}', _ring(box(0, 0, w * scale, h * scale)),
                         obstacles, team, start, goal), ''
    s, why = _draw(make, clearance=0.05)
    return Layout(i, 'movingai_floor', 'pair', why, s)


def _footprint(team, pose) -> Polygon:
    from transport_common.footprint import placed_polygons
    from transport_common.scenario import Configuration, scenario_from_dict
    probe = scenario_from_dict({
        'name': 'probe', 'workspace': {'boundary': _ring(box(pose[0] - 50, pose[1] - 50,
                                                             pose[0] + 50, pose[1] + 50))},
        'object': team['object'], 'robots': team['robots'],
        'start': {'object': list(pose), 'joints': team['joints']},
        'goal': {'object': list(pose)}})
    config = Configuration.at(pose, team['joints'])
    return shapely.union_all(list(placed_polygons(probe, config).values()))


def close(i: int) -> Layout:
    rng = np.random.default_rng(4000 + i)
    team_name = 'three' if i % 4 == 3 else 'pair'
    team = _team(team_name)

    def make():
        w, h = rng.uniform(8, 11), rng.uniform(6, 9)
        start = [rng.uniform(1.8, 2.6), rng.uniform(2.5, h - 2.5), rng.uniform(-math.pi, math.pi)]
        goal = [rng.uniform(w - 2.6, w - 1.8), rng.uniform(2.5, h - 2.5),
                rng.uniform(-math.pi, math.pi)]
        obstacles = []
        for pose in (start, goal):
            fp = _footprint(team, pose)
            minx, miny, maxx, maxy = fp.bounds
            gap = rng.uniform(0.035, 0.05)
            if rng.random() < 0.5:   # a box just above the footprint, or just below
                obstacles.append(box(minx - 0.2, maxy + gap, maxx + 0.2, maxy + gap + 0.6))
            else:
                obstacles.append(box(minx - 0.2, miny - gap - 0.6, maxx + 0.2, miny - gap))
        for _ in range(int(rng.integers(1, 4))):
            x, y = rng.uniform(w * 0.35, w * 0.65), rng.uniform(1.0, h - 1.0)
            obstacles.append(_turned_box(x, y, rng.uniform(0.5, 1.2), rng.uniform(0.4, 1.0),
                                         rng.uniform(0, math.pi)))
        obstacles = obstacles[:2] + _clear_of(obstacles[2:], team, (start, goal), 0.4)
        if not all(o.within(box(0, 0, w, h)) for o in obstacles):
            return None
        sc = _scenario(f'close_{i:02d}_{team_name}', _ring(box(0, 0, w, h)),
                       [_ring(o) for o in obstacles], team, start, goal)
        return sc, ''
    s, why = _draw(make, clearance=0.032)   # the safety margin is 0.03 m
    return Layout(i, 'close', team_name, why, s)


def teams(i: int) -> Layout:
    rng = np.random.default_rng(5000 + i)
    team_name = 'three' if i % 2 == 0 else 'four'
    team = _team(team_name)
    s, why = _draw(lambda: _cluttered(rng, team, f'teams_{i:02d}_{team_name}',
                                      ((9, 12), (8, 11)), (4, 8), (2.8, 1.0), (0.15, 0.35),
                                      (0.4, 1.2), (0.4, 1.0), (1.6, 2.2), 2.0))
    return Layout(i, 'teams', team_name, why, s)


def gaps(i: int) -> Layout:
    return _gap_layout(i, 'gaps', f'gaps_{i:02d}', np.random.default_rng(6000 + i),
                       'three' if i % 4 == 3 else 'pair')


# ``angled_gaps``: the wall at exactly these angles from the vertical, the gap
# at these shares of the wall's height from the middle: axis-aligned walls
# (0) are a proof's hard case, turned ones (19, 45 degrees) its easy one.
GAP_ANGLES = (0.0, 19.0, 45.0)
GAP_PLACES = (-0.25, 0.0, 0.2)


def angled_gaps(i: int) -> Layout:
    angle = GAP_ANGLES[i % len(GAP_ANGLES)]
    place = GAP_PLACES[(i // len(GAP_ANGLES)) % len(GAP_PLACES)]
    return _gap_layout(i, 'angled_gaps', f'angled_gaps_{i:02d}_{angle:g}deg',
                       np.random.default_rng(6500 + i), 'pair', angle=math.radians(angle),
                       place=place, share=0.875)


def _gap_layout(i: int, kind: str, name: str, rng, team_name: str, angle: float | None = None,
                place: float | None = None, share: float | None = None) -> Layout:
    """A room split by a straight wall whose one gap (``share`` of the bases'
    smallest width, else 50-90 %) is too narrow for a base; the wall at
    ``angle`` rad from the vertical (else random), the gap at ``place`` of
    the room's height from its middle (else random)."""
    team = _team(team_name)
    base = _base_min_width(team)

    def make():
        w, h = rng.uniform(9, 12), rng.uniform(6, 9)
        a = rng.uniform(-0.7, 0.7) if angle is None else angle
        gap = (rng.uniform(0.5, 0.9) if share is None else share) * base
        centre = np.array([w / 2, h / 2])
        along = np.array([math.sin(a), math.cos(a)])
        wall = box(-0.15, -20, 0.15, 20)
        wall = shapely.affinity.rotate(wall, -a, origin=(0, 0), use_radians=True)
        wall = shapely.affinity.translate(wall, *centre)
        at = centre + along * (rng.uniform(-0.25, 0.25) if place is None else place) * h
        cut = shapely.affinity.translate(shapely.affinity.rotate(
            box(-1, -gap / 2, 1, gap / 2), -a, origin=(0, 0), use_radians=True), *at)
        room = box(0, 0, w, h)
        pieces = [p for p in getattr(wall.difference(cut).intersection(room), 'geoms', [])
                  if p.area > 1e-6]
        if len(pieces) != 2:
            return None
        start = [rng.uniform(1.8, 2.6), rng.uniform(2.0, h - 2.0), rng.uniform(-math.pi, math.pi)]
        goal = [rng.uniform(w - 2.6, w - 1.8), rng.uniform(2.0, h - 2.0),
                rng.uniform(-math.pi, math.pi)]
        if len(_clear_of(pieces, team, (start, goal), 0.1)) != 2:
            return None
        why = f'the only gap in the wall ({gap:.2f} m) is narrower than a base ({base:.2f} m)'
        sc = _scenario(f'{name}_{team_name}', _ring(room), [_ring(p) for p in pieces],
                       team, start, goal)
        return sc, why
    s, why = _draw(make)
    return Layout(i, kind, team_name, why, s)


FAMILIES = {'rooms': rooms, 'hairpin': hairpin, 'movingai': movingai, 'close': close,
            'teams': teams, 'gaps': gaps, 'angled_gaps': angled_gaps,
            'movingai_floor': movingai_floor}


def layouts(families: list[str], held_out: bool = False) -> list[Layout]:
    """The benchmark's layouts, or with ``held_out`` the next HELD_OUT of
    every family instead."""
    def indices(f):
        return range(COUNTS[f], COUNTS[f] + HELD_OUT) if held_out else range(COUNTS[f])
    return [FAMILIES[f](i) for f in families for i in indices(f)]


def _median(values) -> float:
    values = sorted(values)
    return float(np.median(values)) if values else float('nan')


def family_report(rows: list[dict], limit: float) -> None:
    """Per family, and against the targets of docs/benchmarks.md."""
    print()
    print('| family | layouts | this planner: found / infeasible / other | median [s] | worst [s] '
          '| OMPL found | median [s] | OMPL-solved found by this planner within the limit |')
    print('|---|---|---|---|---|---|---|---|')
    for fam in FAMILIES:
        rs = [r for r in rows if r.get('family') == fam and 'ours' in r and 'ompl' in r]
        if not rs:
            continue
        o = [r['ours'] for r in rs]
        solved = [r for r in rs if r['ompl']['status'] == 'found' and r['ompl']['valid']]
        ok = [r for r in solved if r['ours']['status'] == 'found' and r['ours']['valid']
              and r['ours']['seconds'] <= limit]
        found = sum(x['status'] == 'found' for x in o)
        infeasible = sum(x['status'] == 'infeasible' for x in o)
        print(f'| {fam} | {len(rs)} | {found} / {infeasible} / {len(rs) - found - infeasible} | '
              f'{_median(x["seconds"] for x in o):.2f} | {max(x["seconds"] for x in o):.2f} | '
              f'{len(solved)} | {_median(r["ompl"]["seconds"] for r in solved):.2f} | '
              f'{len(ok)}/{len(solved)} |')
    both = [r for r in rows if 'ours' in r and 'ompl' in r]
    solved = [r for r in both if r['ompl']['status'] == 'found' and r['ompl']['valid']
              and r['ompl']['seconds'] <= 60.0]
    ok = [r for r in solved if r['ours']['status'] == 'found' and r['ours']['valid']
          and r['ours']['seconds'] <= 60.0]
    infeasible = [r['ours']['seconds'] for r in both if r['infeasible_by_construction']]
    print()
    print(f'OMPL-solved within 60 s: {len(solved)}; this planner found {len(ok)} of them within '
          f'60 s; median time on them: this planner '
          f'{_median(r["ours"]["seconds"] for r in solved):.2f} s, OMPL '
          f'{_median(r["ompl"]["seconds"] for r in solved):.2f} s')
    if infeasible:
        proved = sum(r['ours']['status'] == 'infeasible' for r in both
                     if r['infeasible_by_construction'])
        print(f'infeasible by construction: {len(infeasible)}, proved {proved}; median '
              f'{_median(infeasible):.2f} s, worst {max(infeasible):.2f} s')
    misses = [r['layout'] for r in solved if r not in ok]
    if misses:
        print(f'OMPL-solved layouts this planner did not find within 60 s: {misses}')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--families', default='all',
                        help=f'comma-separated, of {",".join(FAMILIES)}, or all')
    parser.add_argument('--limit', type=float, default=60.0, help='time limit per run, s')
    parser.add_argument('--planners', default='ours,ompl')
    parser.add_argument('--only', help='run only layouts whose name contains this')
    parser.add_argument('--out', help='directory to keep the layouts in')
    parser.add_argument('--held-out', action='store_true',
                        help=f'the next {HELD_OUT} layouts of every family instead, which '
                        'no choice of the planner was measured on')
    parser.add_argument('--merge', nargs='+', metavar='LOG',
                        help="no runs: the tables of earlier runs' JSON lines")
    args = parser.parse_args()
    planners = args.planners.split(',')
    if args.merge:
        rows = merged_rows(args.merge)
        status = report(rows, planners, args.limit)
        family_report(rows, args.limit)
        return status
    names = list(FAMILIES) if args.families == 'all' else args.families.split(',')
    directory = Path(args.out or tempfile.mkdtemp(prefix='families-'))
    directory.mkdir(parents=True, exist_ok=True)
    rows = []
    for lay in layouts(names, args.held_out):
        if args.only and args.only not in lay.name:
            continue
        path = lay.write(directory)
        row = {'layout': lay.name, 'family': lay.kind,
               'infeasible_by_construction': bool(lay.infeasible_by_construction)}
        for planner in planners:
            row[planner] = run(planner, path, args.limit)
        rows.append(row)
        print(json.dumps(row), flush=True)
    status = report(rows, planners, args.limit)
    family_report(rows, args.limit)
    return status


if __name__ == '__main__':
    sys.exit(main())
