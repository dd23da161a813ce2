"""Convergence of the position law in cells with holes (docs/method.md, "Holes").

    ./transport env -- python bench/holes.py [--cases 48] [--starts 4] [--closed-loop 8]
        [--robot-param NAME=VALUE ...]

Two generated families, seeded (the same cases on every machine):

* **position law**: a 10 x 8 m region minus one to three rectangular holes of
  random size and position, the target sampled in it; starts sampled over the
  region, a quarter exactly aligned with a hole's centre and the target, a
  quarter nearly (1 cm off), a quarter a hand's width (0.1 m) from a hole,
  the rest anywhere. The object is a point mass under the law itself
  (PositionLaw: harmonic map, route round the punctures, reference governor,
  Eq. 14a's force), integrated at 1 ms. A case succeeds when the object comes
  within 1 cm of the target, at rest, within the time limit, never leaving
  the region.
* **closed loop**: open_room's team (two robots, a 1.2 m object) in that room
  with one to three pillars between start and goal, the first exactly on
  their line: planned, then run by the robots' agents on MuJoCo at 100 Hz
  (transport_system/closed_loop.py); success is the goal reached with no
  state outside its cell and no collision.

Prints the number of cases, the successes and the worst time to the target;
for the closed loop also how far from its region's edge the object's path
keeps, as a fraction of the local free width there (the chord of the region
through the point along the normal from its nearest edge; 0.5 is the
middle), every 5 cm of path outside 0.5 m of a cell's ends.
``--robot-param`` (repeatable, as ``./transport run`` takes it) sets a gain
for both families, e.g. ``--robot-param governor_middle_cap=0.5``.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from shapely.geometry import Point, Polygon, box

REPO = Path(__file__).resolve().parent.parent
ROOM = (0.0, 0.0, 10.0, 8.0)
DT = 0.001            # s, integration step of the point-mass family
REACH = 0.01          # m
HAND = 0.1            # m: "a hand's width from a hole"


@dataclass(frozen=True)
class HoleCase:
    """A region with holes, a target and a start (m, world frame)."""

    region: Polygon
    target: tuple[float, float]
    start: tuple[float, float]
    kind: str


def _holes(rng, k: int) -> list[Polygon]:
    holes: list[Polygon] = []
    while len(holes) < k:
        w, h = rng.uniform(0.3, 1.2, 2)
        x, y = rng.uniform(1.5, 8.5), rng.uniform(1.5, 6.5)
        hole = box(x - w / 2, y - h / 2, x + w / 2, y + h / 2)
        if all(hole.distance(o) > 0.6 for o in holes):
            holes.append(hole)
    return holes


def _start(rng, kind: str, region: Polygon, holes, target) -> tuple[float, float] | None:
    t = np.asarray(target)
    if kind in ('aligned', 'nearly'):
        c = np.asarray(holes[0].centroid.coords[0])
        d = (c - t) / max(np.linalg.norm(c - t), 1e-9)
        minx, miny, maxx, maxy = holes[0].bounds
        extent = max(maxx - minx, maxy - miny)
        s = c + d * (extent + rng.uniform(0.3, 1.5))       # beyond the hole, seen from the target
        if kind == 'nearly':
            s = s + 0.01 * np.array([-d[1], d[0]])
    elif kind == 'hand':
        ring = holes[0].buffer(HAND).exterior
        p = ring.interpolate(rng.uniform(0.0, ring.length))
        s = np.array([p.x, p.y])
    else:
        minx, miny, maxx, maxy = region.bounds
        s = np.array([rng.uniform(minx, maxx), rng.uniform(miny, maxy)])
    p = Point(*s)
    if not region.contains(p) or region.exterior.distance(p) < HAND or \
            np.linalg.norm(s - t) < 0.5:
        return None
    return float(s[0]), float(s[1])


def position_cases(n: int, starts: int, seed: int = 7) -> list[HoleCase]:
    """``n`` regions with ``starts`` starts each (fewer where a kind does not fit)."""
    rng = np.random.default_rng(seed)
    kinds = ('aligned', 'nearly', 'hand', 'anywhere')
    cases = []
    for i in range(n):
        holes = _holes(rng, 1 + i % 3)
        region = box(*ROOM).difference(holes[0])
        for h in holes[1:]:
            region = region.difference(h)
        while True:
            target = (rng.uniform(1.0, 9.0), rng.uniform(1.0, 7.0))
            tp = Point(*target)
            if region.contains(tp) and region.boundary.distance(tp) > 0.4:
                break
        for j in range(starts):
            kind = kinds[(i + j) % len(kinds)]
            for _ in range(20):
                start = _start(rng, kind, region, holes, target)
                if start is not None:
                    cases.append(HoleCase(region, target, start, kind))
                    break
    return cases


def run_position_case(case: HoleCase, duration: float = 60.0, gains=None
                      ) -> tuple[bool, float, str]:
    """(reached, time to reach s, why not) of one case under the position law
    (``gains``: a ControlGains, default config/parameters.yaml's)."""
    from transport_robot.controller import ControlGains
    from transport_robot.governor import PositionLaw
    law = PositionLaw(case.region, np.array(case.target), (gains or ControlGains()).governor,
                      entry=np.array(case.start))
    p: np.ndarray = np.array(case.start, float)
    v: np.ndarray = np.zeros(2)
    gov = p.copy()
    for i in range(int(duration / DT)):
        gov, _ = law.governor_step(gov, p, v, DT)
        a = law.force(1.0, gov, p, v)
        v = v + DT * a
        p = p + DT * v
        if i % 10 == 0 and not case.region.covers(Point(*p)):
            return False, i * DT, f'left the region at {p.round(3).tolist()}'
        if np.linalg.norm(p - case.target) < REACH and np.linalg.norm(v) < REACH:
            return True, (i + 1) * DT, ''
    return False, duration, f'{np.linalg.norm(p - case.target):.3f} m from the target'


def closed_loop_scenarios(n: int, seed: int = 11) -> list[dict]:
    """open_room variants: start (2, 4), goal (8, 4), one to three pillars,
    the first centred on the line between them (odd cases 2 cm off it)."""
    import yaml
    rng = np.random.default_rng(seed)
    base = yaml.safe_load((REPO / 'config' / 'scenarios' / 'open_room.yaml').read_text())
    out = []
    for i in range(n):
        data = dict(base)
        data['name'] = f'holes_{i}'
        w, h = rng.uniform(0.4, 1.0, 2)
        cx, cy = rng.uniform(4.2, 5.8), 4.0 + (0.02 if i % 2 else 0.0)
        pillars = [[[cx - w / 2, cy - h / 2], [cx + w / 2, cy - h / 2], [cx + w / 2, cy + h / 2],
                    [cx - w / 2, cy + h / 2]]]
        for _ in range(i % 3):
            px, py = rng.uniform(3.0, 7.0), rng.choice([rng.uniform(0.8, 1.6),
                                                       rng.uniform(6.4, 7.2)])
            pillars.append([[px - 0.25, py - 0.25], [px + 0.25, py - 0.25],
                            [px + 0.25, py + 0.25], [px - 0.25, py + 0.25]])
        data['workspace'] = {'boundary': base['workspace']['boundary'], 'obstacles': pillars}
        data['start'] = {**base['start'], 'object': [2.0, 4.0, 0.0]}
        data['goal'] = {'object': [8.0, 4.0, 0.0]}
        out.append(data)
    return out


EDGE_STEP = 0.05     # m of path between the points whose edge distance is measured
END_ZONE = 0.5       # m round a cell's first and last point, which the plan fixes


def free_width(region, point: Point) -> tuple[float, float]:
    """(distance to the region's edge, local free width) at ``point`` (m):
    the width is the chord of the region through the point along the normal
    from its nearest edge point, from that edge to the next."""
    from shapely.geometry import LineString
    from shapely.ops import nearest_points
    edge = region.boundary
    d = edge.distance(point)
    if d <= 1e-9:
        return 0.0, 0.0
    b = np.asarray(nearest_points(edge, point)[0].coords[0])
    p = np.asarray(point.coords[0])
    u = (p - b) / d
    reach = 2.0 * math.hypot(*np.ptp(np.asarray(region.envelope.exterior.coords), axis=0))
    chord = LineString([b - 1e-6 * u, b + reach * u]).intersection(region)
    pieces = getattr(chord, 'geoms', [chord])
    width = next((g.length for g in pieces if g.distance(point) < 1e-6), 2.0 * d)
    return d, width


def edge_fractions(plan, trace) -> tuple[float, float]:
    """Along the path, every EDGE_STEP m, the distance to the executing
    cell's region edge as a fraction of the local free width (0.5: the
    middle), outside END_ZONE of the cell's first and last point: (the
    share of those points at a quarter or more, the smallest fraction)."""
    pose = np.asarray(trace.pose)[:, :2]
    cells = np.array([max(c) for c in trace.cells])
    fractions = []
    for k, cell in enumerate(plan.cells):
        xy = pose[cells == k]
        if len(xy) < 2:
            continue
        along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
        for s in np.arange(0.0, along[-1], EDGE_STEP):
            q = xy[min(int(np.searchsorted(along, s)), len(xy) - 1)]
            if min(np.linalg.norm(q - xy[0]), np.linalg.norm(q - xy[-1])) < END_ZONE:
                continue
            d, width = free_width(cell.region, Point(q))
            fractions.append(d / width if width > 0 else 0.0)
    if not fractions:
        return 1.0, 0.5
    f = np.asarray(fractions)
    return float(np.mean(f >= 0.25)), float(f.min())


def run_closed_loop(data: dict, duration: float = 90.0, gains=None
                    ) -> tuple[bool, float | None, str, tuple[float, float] | None]:
    from transport_common.scenario import scenario_from_dict
    from transport_planner.decomposition import PlannerConfig, plan_scenario
    from transport_system.closed_loop import run
    scenario = scenario_from_dict(data, data['name'])
    plan = plan_scenario(scenario, PlannerConfig()).plan
    if plan.status != 'found':
        return False, None, f'plan {plan.status}: {plan.reason}', None
    trace, _, _ = run(scenario, plan, duration, period=0.01, stop_at_goal=True, gains=gains)
    ok = trace.goal_time is not None and not trace.violations and trace.collisions == 0
    why = '' if ok else (f'goal {trace.goal_time}, {len(trace.violations)} violations, '
                         f'{trace.collisions} collisions')
    return ok, trace.goal_time, why, edge_fractions(plan, trace)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--cases', type=int, default=48, help='regions of the position family')
    parser.add_argument('--starts', type=int, default=4, help='starts per region')
    parser.add_argument('--closed-loop', type=int, default=8, help='closed-loop scenarios')
    parser.add_argument('--robot-param', action='append', default=[], metavar='NAME=VALUE',
                        help='a robot parameter (config/parameters.yaml) for every case')
    args = parser.parse_args(argv)
    from transport_robot.controller import ControlGains
    from transport_system.run import robot_parameters
    gains = ControlGains.from_parameters(robot_parameters(args))
    t0 = time.time()
    cases = position_cases(args.cases, args.starts)
    results = [run_position_case(c, gains=gains) for c in cases]
    times = [t for ok, t, _ in results if ok]
    print(f'position law: {len(cases)} cases (regions with 1-3 holes; starts aligned, nearly '
          f'aligned, a hand\'s width from a hole, anywhere), {len(times)} reached the target; '
          f'worst time {max(times):.1f} s ({time.time() - t0:.0f} s wall)')
    for case, (ok, _, why) in zip(cases, results):
        if not ok:
            print(f'  FAILED {case.kind}: start {case.start}, target {case.target}: {why}')
    t1 = time.time()
    loops = [run_closed_loop(d, gains=gains) for d in closed_loop_scenarios(args.closed_loop)]
    goal_times = [t for ok, t, _, _ in loops if ok and t is not None]
    print(f'closed loop: {len(loops)} scenarios (a pillar on the start-goal line, 1-3 '
          f'pillars), {len(goal_times)} reached the goal safely; worst time '
          f'{max(goal_times) if goal_times else math.nan:.1f} s ({time.time() - t1:.0f} s wall)')
    print('  distance to the region\'s edge as a fraction of the local free width, every '
          f'{EDGE_STEP * 100:.0f} cm of path, {END_ZONE} m or more from a cell\'s ends:')
    for i, (ok, t, why, edges) in enumerate(loops):
        state = f'goal at {t:.1f} s' if ok and t is not None else f'FAILED: {why}'
        edge = '' if edges is None else \
            f'; a quarter or more at {100 * edges[0]:.0f} % of points, smallest {edges[1]:.2f}'
        print(f'  holes_{i}: {state}{edge}')
    return 0 if len(times) == len(cases) and len(goal_times) == len(loops) else 1


if __name__ == '__main__':
    sys.exit(main())
