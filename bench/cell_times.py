"""How long each cell takes, and how far the team moves in it, in the closed
loop of the robots' own agents on the MuJoCo model (transport_system/closed_loop.py,
10 ms control; the same run as lock-step ``./transport run`` to within a step):

    ./transport env -- python bench/cell_times.py SCENARIO.yaml [--plan PLAN.json]
        [--cells FIRST LAST] [--robot-param NAME=VALUE ...]

SCENARIO is a scenario file (or a shipped name: warehouse, maps/warehouse_map);
without ``--plan`` it is planned with the default planner configuration.
Prints the run's figures (time to the goal, collisions, invariance
violations, peak internal force, the longest stretch below 5 cm/s outside
the last cell and how far from the goal position the object is during it)
and a markdown table, one row per cell from FIRST to LAST (default: all):
when it began (s), how long it took (s), how far the object went (m) and
turned (rad), the largest joint travel (rad or m), the peak joint rate and
the peak orientation rate (rad/s), and the narrowest overlap of its joint
intervals with the next cell's (mrad or mm), where the team must arrive
before it may switch. A chain of short cells with narrow overlaps whose
object barely moves is a team reconfiguring in place (bench/maps/README.md,
tight_hall). ``--robot-param`` (repeatable, as ``./transport run`` takes it)
sets a robot gain.
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np
from speed import longest_slow, scenario_path

PERIOD = 0.01      # s: the robots' control period


def _narrowest_overlap(a, b) -> float:
    """The narrowest overlap of cell a's joint intervals with cell b's (rad or m)."""
    widths = [min(x[1], y[1]) - max(x[0], y[0])
              for arm_a, arm_b in zip(a.joints, b.joints) for x, y in zip(arm_a, arm_b)]
    return min(widths) if widths else float('nan')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('scenario')
    parser.add_argument('--plan', help='a plan.json of this scenario (default: plan it)')
    parser.add_argument('--cells', nargs=2, type=int, metavar=('FIRST', 'LAST'),
                        help='the cells to list (default: all)')
    parser.add_argument('--duration', type=float, default=300.0, help='simulated s at most')
    parser.add_argument('--robot-param', action='append', default=[], metavar='NAME=VALUE',
                        help='a robot gain, as ./transport run takes it')
    args = parser.parse_args(argv)
    from transport_common.plan import read_plan
    from transport_common.scenario import load_scenario
    from transport_planner.decomposition import PlannerConfig, plan_scenario
    from transport_robot.controller import ControlGains
    from transport_system.closed_loop import run
    from transport_system.run import robot_parameters
    scenario = load_scenario(scenario_path(args.scenario))
    plan = read_plan(args.plan) if args.plan else plan_scenario(scenario, PlannerConfig()).plan
    if plan.status != 'found':
        print(f'{args.scenario}: plan {plan.status}: nothing to run', file=sys.stderr)
        return 1
    gains = ControlGains.from_parameters(robot_parameters(args))
    trace, _, _ = run(scenario, plan, args.duration, period=PERIOD, gains=gains,
                      stop_at_goal=True)
    t, pose, twist = np.array(trace.t), np.array(trace.pose), np.array(trace.twist)
    joints = np.array([np.concatenate([np.ravel(q) for q in step]) for step in trace.joints])
    cell = np.array([min(c) for c in trace.cells])   # the team is in a cell once all are
    n_cells = len(plan.cells)
    speed = np.hypot(twist[:, 0], twist[:, 1])
    longest, since, far = longest_slow(t, np.full(len(t), PERIOD), speed, cell, n_cells,
                                       pose[:, :2], scenario.goal_object)
    goal = f'{trace.goal_time:.2f} s' if trace.goal_time is not None else 'not reached'
    shown = ' '.join(args.robot_param) or 'defaults'
    print(f'{scenario.name} ({shown}): goal {goal}, {n_cells} cells, collisions '
          f'{trace.collisions}, invariance violations {len(trace.violations)}, peak internal '
          f'force {trace.max_internal_force:.2f} N; longest below 5 cm/s outside the last '
          f'cell {longest:.2f} s (from t = {since:.2f} s, at most {far:.2f} m from the goal)\n')
    print('| cell | began [s] | took [s] | object moved [m] | turned [rad] | largest joint '
          'travel | peak joint rate | peak turn rate [rad/s] | narrowest joint overlap '
          'with the next [mrad, mm] |')
    print('|---|---|---|---|---|---|---|---|---|')
    first, last = args.cells if args.cells else (0, n_cells - 1)
    for k in range(max(first, 0), min(last, n_cells - 1) + 1):
        rows = np.flatnonzero(cell == k)
        if not len(rows):
            continue
        a, b = rows[0], rows[-1]
        dq = np.abs(joints[b] - joints[a]).max() if joints.shape[1] else 0.0
        rate = np.abs(np.diff(joints[a:b + 1], axis=0)).max() / PERIOD \
            if joints.shape[1] and b > a else 0.0
        overlap = (f'{1000 * _narrowest_overlap(plan.cells[k], plan.cells[k + 1]):.0f}'
                   if k + 1 < n_cells else '-')
        print(f'| {k} | {t[a]:.2f} | {t[b] - t[a] + PERIOD:.2f} | '
              f'{np.hypot(*(pose[b, :2] - pose[a, :2])):.3f} | '
              f'{abs(math.remainder(pose[b, 2] - pose[a, 2], 2 * math.pi)):.3f} | '
              f'{dq:.3f} | {rate:.2f} | '
              f'{np.abs(twist[a:b + 1, 2]).max():.2f} | {overlap} |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
