"""Benchmark: from the dock into the aisles of a public warehouse floor, driven.

    ./transport env -- python bench/aisles.py [--layouts all] [--out DIR] [--write-only]
        [--closed-loop [--planner NAME=VALUE ...]] [--run-args FLAGS]

Eighteen layouts, crops of the MovingAI MAPF benchmark's warehouse floor
warehouse-10-20-10-2-1 (bench/maps/; Sturtevant, "Benchmarks for Grid-Based
Pathfinding", 2012): the open band beside the shelves (the dock: 9 of its
25 cells in layouts 0-11, all of it from layout 12 on) and 3-6
columns by 3-6 rows of its 10 x 2-cell shelves with their one-cell aisles,
a grid cell scaled to 2, 2.5 or 3 m (so the aisles are as wide; the
warehouse team is 2.8 m long and fits them lengthwise only), the whole world
turned by 0 or 90 degrees or an odd angle (walls at any angle). The team
starts in the dock at a random heading and ends

* ``row``: 2-5 shelves deep in a row aisle, heading along it;
* ``column``: in a column aisle between two shelf columns, reached through
  a row aisle (a right-angle turn between aisles), heading along it.

Each layout is planned and transported by ``./transport run`` in lock-step
(the figures are the same on every machine), or with ``--closed-loop`` in
this process (the robots' own agents on the MuJoCo model; much quicker),
and measured from its recording
as bench/speed.py measures (time to the goal, mean speed, the longest
stretch below 5 cm/s before the last 0.5 m); one markdown row each, the
failures first, then the totals. Exit code 1 if any layout failed the
issue's bar (at the goal, no collision, no state outside its cell, no
stretch over 2 s below 5 cm/s outside the last 0.5 m, mean speed at least
0.3 m/s). ``--write-only`` writes the scenario files into ``--out`` and
stops (to run one by hand).
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import shapely.affinity
from shapely.geometry import box

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from families import MOVINGAI_MAP, _ring, _scenario, _valid, grid_obstacles, read_movingai  # noqa: E402
from layouts import Layout, _team  # noqa: E402

BAND = 9                  # cells of the open band (the dock) kept beside the shelves
WIDE_BAND = 25            # the whole band, from layout WIDE_FROM on (a dock of 50-75 m)
WIDE_FROM = 12
SHELF_X0, SHELF_PITCH = 26, 11   # the map's first shelf column and the column pitch (cells)
ROW_PITCH = 3             # a shelf row and its aisle (cells); aisles at rows 1 + 3 k
SCALES = (2.0, 2.5, 3.0)
TURNS_DEG = (0.0, 90.0, 17.0, 41.0, 73.0, 121.0)
APPROACH = 0.5            # m from the goal where the final approach begins
SLOW_LIMIT = 2.0          # s: the longest stretch below 5 cm/s allowed before it
MIN_SPEED = 0.3           # m/s: the least mean speed allowed


def _turned(poly, angle: float):
    return shapely.affinity.rotate(poly, angle, origin=(0.0, 0.0), use_radians=True)


def _pose_turned(pose, angle: float) -> list[float]:
    c, s = math.cos(angle), math.sin(angle)
    x, y, th = pose
    return [c * x - s * y, s * x + c * y, math.remainder(th + angle, 2.0 * math.pi)]


def aisle_layout(i: int) -> Layout:
    """Layout ``i`` (seeded: the same index always gives the same layout):
    scale, turn and kind cycle with i so that every combination appears."""
    rng = np.random.default_rng(7000 + i)
    kind = 'row' if i % 2 == 0 else 'column'
    scale = SCALES[(i // 2) % len(SCALES)]
    turn_deg = TURNS_DEG[(i + 3 * (i // 6)) % len(TURNS_DEG)]   # other pairs the second time round
    angle = math.radians(turn_deg)
    team = _team('pair')
    grid = read_movingai(MOVINGAI_MAP)
    band = WIDE_BAND if i >= WIDE_FROM else BAND
    for _ in range(200):
        cols, rows = int(rng.integers(3, 7)), int(rng.integers(3, 7))
        r0 = int(rng.integers(0, 20 - rows + 1))
        x0, x1 = SHELF_X0 - band, SHELF_X0 + SHELF_PITCH * cols
        y0, y1 = 1 + ROW_PITCH * r0, 2 + ROW_PITCH * (r0 + rows)
        sub = grid[y0:y1, x0:x1]
        h, w = sub.shape

        def x_of(col: float) -> float:   # the centre of crop column ``col``, m
            return (col + 0.5) * scale

        def y_of(row: float) -> float:   # the centre of crop row ``row`` (0: top), m
            return (h - 0.5 - row) * scale
        aisle_rows = list(range(ROW_PITCH, h - 1, ROW_PITCH))   # inner row aisles
        start = [float(rng.uniform(1.6, band * scale - 1.6)),
                 float(rng.uniform(1.6, h * scale - 1.6)), float(rng.uniform(-math.pi, math.pi))]
        if kind == 'row':
            depth = int(rng.integers(2, min(cols, 5) + 1))    # shelves deep
            col = band + SHELF_PITCH * (depth - 1) + 5
            goal = [x_of(col), y_of(int(rng.choice(aisle_rows))), float(rng.choice([0.0, math.pi]))]
        else:
            k = int(rng.integers(1, cols))                   # after shelf column k
            col = band + SHELF_PITCH * k - 1
            shelf_row = int(rng.choice(aisle_rows)) - 1       # beside the lower shelf's row
            goal = [x_of(col), y_of(shelf_row - 0.5), float(rng.choice([0.5, -0.5])) * math.pi]
        boundary = _turned(box(0.0, 0.0, w * scale, h * scale), angle)
        obstacles = [_turned(o, angle) for o in grid_obstacles(sub, scale)]
        dock = 'wide_' if band == WIDE_BAND else ''
        name = f'aisle_{i:02d}_{dock}{kind}_{scale:g}m_{turn_deg:g}deg'
        sc = _scenario(name, _ring(boundary), [_ring(o) for o in obstacles], team,
                       _pose_turned(start, angle), _pose_turned(goal, angle))
        if _valid(sc, 0.1):
            return Layout(i, kind, 'pair', '', sc)
    raise RuntimeError(f'aisle layout {i}: no valid draw in 200')


COUNT = 18


def run_layout(path: Path, n_robots: int, goal, extra: list[str]) -> dict:
    """``./transport run`` on one scenario file, measured as bench/speed.py does."""
    from speed import measure
    with tempfile.TemporaryDirectory(prefix='aisles-') as tmp:
        out = Path(tmp) / 'run'
        proc = subprocess.run([sys.executable, '-m', 'transport_system.run', str(path),
                               '--out', str(out), '--quiet', '--time-limit', '300', *extra],
                              capture_output=True, text=True)
        if not (out / 'metrics.json').exists():
            return {'error': ' '.join(proc.stderr.strip().splitlines()[-1:])}
        metrics = json.loads((out / 'metrics.json').read_text())
        if metrics['plan_status'] != 'found':
            return {'error': f'plan {metrics["plan_status"]}'}
        row = measure(out, n_robots, goal, approach=APPROACH)
        row['outcome'] = metrics.get('outcome', '')
        row['planner_seconds'] = metrics['planner_seconds']
        return row


def closed_loop_layout(lay: Layout, planner_args: dict) -> dict:
    """The same layout planned and run in this process (the robots' own
    agents on the MuJoCo model, transport_system/closed_loop.py, 10 ms
    control: lock-step ``./transport run`` to within a step, without DDS)."""
    from transport_common.scenario import scenario_from_dict
    return closed_loop_scenario(scenario_from_dict(lay.scenario), planner_args)


def closed_loop_scenario(scenario, planner_args: dict, time_limit: float = 300.0) -> dict:
    """``scenario`` planned with the defaults (and ``planner_args``, PlannerConfig
    fields) and driven in the closed loop for at most ``time_limit`` s
    simulated: one row, as bench/speed.py measures a run; planning in CPU s."""
    import time

    from speed import longest_slow

    from transport_planner.decomposition import PlannerConfig, plan_scenario
    from transport_system.closed_loop import run
    t0 = time.process_time()
    plan = plan_scenario(scenario, PlannerConfig(**planner_args)).plan
    planning = time.process_time() - t0
    if plan.status != 'found':
        return {'error': f'plan {plan.status}'}
    trace, _, _ = run(scenario, plan, time_limit, period=0.01, stop_at_goal=True)
    t, pose, twist = np.array(trace.t), np.array(trace.pose), np.array(trace.twist)
    speed = np.hypot(twist[:, 0], twist[:, 1])
    stop = int(np.searchsorted(t, trace.goal_time, side='right')) if trace.goal_time else len(t)
    cell = np.array([min(c) for c in trace.cells])
    dt = np.full(stop, 0.01)
    longest, since, far = longest_slow(t[:stop], dt, speed[:stop], cell[:stop], len(plan.cells),
                                       pose[:stop, :2], scenario.goal_object, APPROACH)
    path = float(np.sum(speed[:stop] * dt))
    end = trace.goal_time if trace.goal_time is not None else float(t[-1])
    return {'reached': trace.goal_time is not None, 'sim_time': end, 'cells': len(plan.cells),
            'path': path, 'mean_speed': path / max(end, 1e-9), 'longest_slow': longest,
            'at': since, 'from_goal': far, 'collisions': trace.collisions,
            'violations': len(trace.violations), 'internal_force': trace.max_internal_force,
            'outcome': 'goal' if trace.goal_time is not None else 'time_limit',
            'planner_seconds': planning}


def failures(r: dict, min_speed: float = MIN_SPEED) -> list[str]:
    """What of the bar the row misses (the mean speed judged against
    ``min_speed``: the bar asks it of floor layouts)."""
    if 'error' in r:
        return [r['error']]
    out = []
    if not r['reached']:
        out.append(f'not at the goal ({r["outcome"]})')
    if r['collisions']:
        out.append(f'{r["collisions"]} collisions')
    if r['violations']:
        out.append(f'{r["violations"]} violations')
    if r['longest_slow'] > SLOW_LIMIT:
        out.append(f'{r["longest_slow"]:.1f} s below 5 cm/s')
    if r['mean_speed'] < min_speed:
        out.append(f'mean speed {r["mean_speed"]:.2f} m/s')
    return out


def print_table(rows: list[dict]) -> int:
    """The markdown table of measured rows, the failures first, and the
    totals line; how many rows met the bar."""
    print('\n| layout | outcome | sim time [s] | cells | path [m] | mean speed [m/s] | '
          'longest below 5 cm/s before the last 0.5 m [s] | collisions | violations | '
          'internal force [N] | planning [s] |')
    print('|---|---|---|---|---|---|---|---|---|---|---|')
    for r in sorted(rows, key=lambda r: not r['failed']):
        if 'error' in r:
            print(f'| {r["name"]} | **{r["error"]}** |')
            continue
        mark = f'**{"; ".join(r["failed"])}**' if r['failed'] else 'at the goal'
        print(f'| {r["name"]} | {mark} | {r["sim_time"]:.2f} | {r["cells"]} | '
              f'{r["path"]:.1f} | {r["mean_speed"]:.3f} | {r["longest_slow"]:.2f} | '
              f'{r["collisions"]} | {r["violations"]} | {r["internal_force"]:.2f} | '
              f'{r["planner_seconds"]:.1f} |')
    good = sum(not r['failed'] for r in rows)
    print(f'\n{good} of {len(rows)} layouts met the bar')
    return good



def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--layouts', default='all', help='indices, e.g. 0-11 or 1,4,7')
    parser.add_argument('--out', type=Path, default=None, help='write the scenario files here')
    parser.add_argument('--write-only', action='store_true')
    parser.add_argument('--run-args', default='', help='other ./transport run flags')
    parser.add_argument('--closed-loop', action='store_true',
                        help='plan and run in this process instead (quicker)')
    parser.add_argument('--planner', action='append', default=[], metavar='NAME=VALUE',
                        help='with --closed-loop: a PlannerConfig field, e.g. witness_room=0.5')
    args = parser.parse_args()
    from warehouses import seeds

    from transport_common.scenario import scenario_from_dict
    chosen = list(range(COUNT)) if args.layouts == 'all' else seeds(args.layouts)
    keep = tempfile.TemporaryDirectory(prefix='aisle-layouts-')
    directory = args.out or Path(keep.name)
    directory.mkdir(parents=True, exist_ok=True)
    lays = [aisle_layout(i) for i in chosen]
    paths = [lay.write(directory) for lay in lays]
    if args.write_only:
        for p in paths:
            print(p)
        return 0
    rows = []
    for lay, path in zip(lays, paths):
        model = scenario_from_dict(lay.scenario)
        if args.closed_loop:
            fields = {k: float(v) if '.' in v else int(v)
                      for k, v in (a.split('=', 1) for a in args.planner)}
            r = closed_loop_layout(lay, fields)
        else:
            r = run_layout(path, model.n_robots, model.goal_object[:2], args.run_args.split())
        r['name'] = lay.name
        r['failed'] = failures(r)
        rows.append(r)
        print(json.dumps(r), flush=True)
    good = print_table(rows)
    return 0 if good == len(rows) else 1


if __name__ == '__main__':
    sys.exit(main())
