"""Benchmark: teams from the dock into the aisles of a public warehouse floor, together.

    ./transport env -- python bench/fleet_floors.py [--teams 2 3] [--layouts 0 1]
        [--duration 200] [--write DIR] [--figures DIR]

A crop of the MovingAI warehouse floor warehouse-10-20-10-2-1 (bench/maps/;
as bench/aisles.py crops it: the dock band and 3 columns by 4 rows of its
shelves, a grid cell scaled to 3 m, so the aisles are 3 m wide) with 2 or 3
teams of the warehouse pair starting in the dock, each bound for its own
row aisle (one to three shelves deep, heading along it), the teams' order
in the dock the reverse of their aisles' so that their ways cross in the
dock. Seeded: layout i is always the same. Each fleet is measured as
bench/fleet.py measures one (together under the traffic rule in closed
loop, then each team alone); ``--write`` also writes each fleet's file.
Exit 1 if any team missed its goal or anything touched.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import yaml
from shapely.geometry import box

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from aisles import BAND, ROW_PITCH, SHELF_PITCH, SHELF_X0  # noqa: E402
from families import MOVINGAI_MAP, _ring, _scenario, _valid, grid_obstacles, read_movingai  # noqa: E402
from fleet import measure_fleet  # noqa: E402
from layouts import _team  # noqa: E402

SCALE = 3.0        # m a grid cell
COLUMNS, ROWS = 3, 4


def fleet_layout(i: int, n_teams: int) -> dict:
    """Fleet ``i`` of ``n_teams`` teams as a fleet scenario document."""
    rng = np.random.default_rng(9000 + 10 * n_teams + i)
    grid = read_movingai(MOVINGAI_MAP)
    for _ in range(200):
        r0 = int(rng.integers(0, 20 - ROWS + 1))
        x0, x1 = SHELF_X0 - BAND, SHELF_X0 + SHELF_PITCH * COLUMNS
        y0, y1 = 1 + ROW_PITCH * r0, 2 + ROW_PITCH * (r0 + ROWS)
        sub = grid[y0:y1, x0:x1]
        h, w = sub.shape
        aisles = sorted(rng.choice(list(range(ROW_PITCH, h - 1, ROW_PITCH)), n_teams,
                                   replace=False))
        # starts spread up the dock, the lowest one bound for the top aisle
        ys = np.linspace(4.0, h * SCALE - 4.0, n_teams) + rng.uniform(-1.0, 1.0, n_teams)
        xs = rng.uniform(6.0, BAND * SCALE - 6.0, n_teams)
        teams = []
        for k, row in enumerate(aisles):
            depth = int(rng.integers(1, 4))
            col = BAND + SHELF_PITCH * (depth - 1) + 5
            goal = [(col + 0.5) * SCALE, (h - 0.5 - row) * SCALE, 0.0]
            start = [float(xs[k]), float(ys[k]), float(rng.uniform(-0.5, 0.5))]
            sc = _scenario(f'team_{k}', _ring(box(0.0, 0.0, w * SCALE, h * SCALE)),
                           [_ring(o) for o in grid_obstacles(sub, SCALE)], _team('pair'),
                           start, goal)
            if not _valid(sc, 0.1):
                break
            teams.append(sc)
        else:
            doc = {'name': f'floor_{n_teams}teams_{i:02d}', 'workspace': teams[0]['workspace'],
                   'teams': [{k: v for k, v in t.items() if k != 'workspace'} for t in teams]}
            from transport_common.fleet import fleet_from_dict
            from transport_common.scenario import ScenarioError
            try:
                fleet_from_dict(doc)
            except ScenarioError:
                continue            # start or goal footprints meet: draw again
            return doc
    raise RuntimeError(f'fleet layout {i} of {n_teams} teams: no valid draw in 200')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--teams', type=int, nargs='+', default=[2, 3])
    parser.add_argument('--layouts', type=int, nargs='+', default=[0])
    parser.add_argument('--duration', type=float, default=200.0, help='s simulated at most')
    parser.add_argument('--write', type=Path, help='also write each fleet file here')
    parser.add_argument('--figures', type=Path, help="draw each fleet's run here (NAME.png)")
    args = parser.parse_args()
    from transport_common.fleet import fleet_from_dict
    good = True
    for n in args.teams:
        for i in args.layouts:
            doc = fleet_layout(i, n)
            if args.write:
                args.write.mkdir(parents=True, exist_ok=True)
                (args.write / f'{doc["name"]}.yaml').write_text(yaml.safe_dump(doc))
            good &= measure_fleet(fleet_from_dict(doc, doc['name']), args.duration, args.figures)
    return 0 if good else 1


if __name__ == '__main__':
    sys.exit(main())
