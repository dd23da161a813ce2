"""Where a plan makes the object pass a narrow way: the diagnosis of a creep.

    ./transport env -- python bench/narrow_ways.py RUN_DIR/plan.json SCENARIO.yaml [--width 0.1]

The governor's speed falls with its clearance (docs/method.md, "Governor
margin bound"), so a cell whose region joins where the object enters it
(the previous transition point, or the start) to where it leaves (the next
transition point, or the goal) only through a way narrower than a few
centimetres makes the object creep. For each cell this script splits the
region (world frame, m) into its *wide parts*, the components of the region
opened by ``width`` (eroded by width / 2, then grown back: what a disk of
that diameter sweeps), and reports the cells whose entry and exit lie in
different parts, with the narrow connectors between those parts.

It then asks whether other transition points could avoid that: a part per
cell, consecutive cells' parts meeting in their overlap, the start's part
first and the goal's last, with the fewest cells whose entry and exit parts
differ (a shortest path over the parts, layer by layer). If even that count
is not zero, the narrow ways are the plan's, not the transition points':
every choice of points crosses them.
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from transport_common.plan import cell_overlap, largest_polygon, plan_from_json, transition_points
from transport_common.scenario import load_scenario

MIN_AREA = 1e-4   # m²: a meeting of two parts smaller than this is not a way


@dataclass
class WideParts:
    """A cell's region opened by a disk of ``width`` (m), split into parts."""

    region: Polygon
    parts: list[Polygon]

    @classmethod
    def of(cls, region, width: float) -> WideParts:
        r = largest_polygon(region)
        core = r.buffer(-0.5 * width)
        parts = [p.buffer(0.5 * width) for p in getattr(core, 'geoms', [core]) if not p.is_empty]
        return cls(r, parts)

    def holding(self, point) -> int:
        """The part ``point`` (x, y) lies in, or the nearest (there must be parts)."""
        p = Point(point[:2])
        return int(np.argmin([part.distance(p) for part in self.parts]))

    def connectors(self, a: int, b: int) -> list[Polygon]:
        """The narrow pieces of the region (outside every part) touching parts a and b."""
        rest = self.region.difference(shapely.union_all(self.parts).buffer(1e-6))
        return [g for g in getattr(rest, 'geoms', [rest])
                if self.parts[a].distance(g) < 1e-5 and self.parts[b].distance(g) < 1e-5]


def fewest_narrow_crossings(cells, walls: list[WideParts], start, goal) -> tuple[int, list[int]]:
    """(count, cells): the fewest cells whose entry and exit parts must differ
    over every choice of transition points, and one such set of cells."""
    n = len(cells)
    # cost[a] of entering cell j in part a, with the cells crossed so far
    entry: dict[int, tuple[int, list[int]]] = {walls[0].holding(start): (0, [])}
    for j in range(n):
        exits: dict[int, tuple[int, list[int]]] = {}
        for b in range(len(walls[j].parts)):
            for a, (c, crossed) in entry.items():
                cand = (c + (a != b), crossed + ([j] if a != b else []))
                if b not in exits or cand[0] < exits[b][0]:
                    exits[b] = cand
        if j == n - 1:
            g = walls[j].holding(goal)
            return exits[g] if g in exits else min(exits.values())
        overlap = cell_overlap(cells[j], cells[j + 1])
        nxt: dict[int, tuple[int, list[int]]] = {}
        for b, cand in exits.items():
            ob = overlap.intersection(walls[j].parts[b])
            if ob.area < MIN_AREA:
                continue
            for a, part in enumerate(walls[j + 1].parts):
                if ob.intersection(part).area >= MIN_AREA and (a not in nxt or cand[0] < nxt[a][0]):
                    nxt[a] = cand
        if not nxt:   # no wide way through this overlap at all: count it, any parts
            nxt = {a: (min(c for c, _ in exits.values()) + 1,
                       min(exits.values())[1] + [j]) for a in range(len(walls[j + 1].parts))}
        entry = nxt
    raise AssertionError('unreachable')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('plan', type=Path, help="a run's plan.json (format cell-plan/1)")
    parser.add_argument('scenario', type=Path)
    parser.add_argument('--width', type=float, default=0.1, help='the narrowest way wide enough, m')
    args = parser.parse_args(argv)
    plan = plan_from_json(json.loads(args.plan.read_text()), str(args.plan))
    sc = load_scenario(args.scenario)
    cells = plan.cells
    points = [sc.start_object[:2]] + transition_points(cells, sc.start_object, sc.goal_object) \
        + [sc.goal_object[:2]]
    walls = [WideParts.of(c.region, args.width) for c in cells]
    print(f'{args.plan}: {len(cells)} cells; ways narrower than {100 * args.width:.0f} cm '
          'between where the object enters a cell and where it leaves it:')
    narrow = 0
    for j, w in enumerate(walls):
        if not w.parts:
            print(f'  cell {j}: no part {100 * args.width:.0f} cm wide at all '
                  f'(region {w.region.area:.2f} m²)')
            continue
        a, b = w.holding(points[j]), w.holding(points[j + 1])
        if a == b:
            continue
        narrow += 1
        pieces = w.connectors(a, b)
        where = '; '.join(f'{g.area:.4f} m² at x {g.bounds[0]:.2f}-{g.bounds[2]:.2f}, '
                          f'y {g.bounds[1]:.2f}-{g.bounds[3]:.2f}' for g in pieces) \
            or 'through further narrow parts'
        print(f'  cell {j}: enters at ({points[j][0]:.2f}, {points[j][1]:.2f}) in a part of '
              f'{w.parts[a].area:.2f} m², leaves at ({points[j + 1][0]:.2f}, '
              f'{points[j + 1][1]:.2f}) in one of {w.parts[b].area:.2f} m² '
              f'(of {len(w.parts)} parts); narrow pieces: {where}')
    if not narrow:
        print('  none')
    if any(not w.parts for w in walls):
        print('some cell has no wide part: every way through it is narrow')
        return 0
    count, crossed = fewest_narrow_crossings(cells, walls, sc.start_object, sc.goal_object)
    print(f'the transition points cross {narrow} cell(s) through a narrow way; whatever the '
          f'points, at least {count} must be'
          + (f' (one choice: cells {crossed})' if crossed else ''))
    return 0


if __name__ == '__main__':
    sys.exit(main())
