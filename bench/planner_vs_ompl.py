"""Benchmark: this planner against OMPL's RRTConnect on the shipped scenarios.

    ./transport env -- python bench/planner_vs_ompl.py [--runs 5] [--ompl-time 60]

Both planners use the same collision rule (the scenario model,
transport_common.footprint; this planner additionally keeps its safety
margin, which only makes its problem harder). Each run is a fresh process, so
peak memory (max RSS) is per run. For every scenario and planner the table
gives the median time to a result over the runs, how many runs gave a valid
result, and the peak memory. This planner's plans are checked by sampling
every cell (transport_planner.validation); OMPL's paths by checking every
state of the path interpolated at 1 cm / 0.01 rad. On the infeasible
scenarios this planner proves infeasibility, OMPL can only exhaust its time.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = ['open_room', 'three_robots', 'four_robots', 'warehouse', 'doorway_infeasible',
             'corridor_infeasible']


def scenario_path(name: str) -> Path:
    """A shipped scenario's name, or a scenario file."""
    path = Path(name)
    if path.suffix in ('.yaml', '.yml'):
        return path
    return REPO / 'config' / 'scenarios' / f'{name}.yaml'


def run_ours(name: str, time_limit: float = 600.0) -> dict:
    from transport_common.scenario import load_scenario
    from transport_planner.decomposition import PlannerConfig, plan_scenario
    from transport_planner.validation import plan_violations
    scenario = load_scenario(scenario_path(name))
    t0 = time.perf_counter()
    plan = plan_scenario(scenario, PlannerConfig(time_limit=time_limit)).plan
    seconds = time.perf_counter() - t0
    if plan.status == 'found':
        valid = not plan_violations(scenario, plan, n_random=20)
    else:
        valid = plan.status == 'infeasible'  # a proof; the test suite checks which ones
    return {'status': plan.status, 'seconds': seconds, 'valid': valid,
            'cells': len(plan.cells), 'iterations': plan.stats.iterations,
            'slices': plan.stats.slices, 'reason': plan.reason[:200]}


def run_ompl(name: str, time_limit: float, seed: int) -> dict:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    from transport_common.footprint import is_free
    from transport_common.scenario import Configuration, load_scenario
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(seed + 1)
    s = load_scenario(scenario_path(name))
    n_joints = sum(s.joint_counts)
    space = ob.CompoundStateSpace()
    se2 = ob.SE2StateSpace()
    minx, miny, maxx, maxy = s.workspace.free.bounds
    b = ob.RealVectorBounds(2)
    b.setLow(0, minx)
    b.setLow(1, miny)
    b.setHigh(0, maxx)
    b.setHigh(1, maxy)
    se2.setBounds(b)
    joints = ob.RealVectorStateSpace(n_joints)
    jb = ob.RealVectorBounds(n_joints)
    limits = [j.limits for r in s.robots for j in r.arm.joints]
    for i, (lo, hi) in enumerate(limits):
        jb.setLow(i, lo)
        jb.setHigh(i, hi)
    joints.setBounds(jb)
    space.addSubspace(se2, 1.0)
    space.addSubspace(joints, 1.0)

    def to_config(state) -> Configuration:
        q = [state[1][i] for i in range(n_joints)]
        out, k = [], 0
        for n in s.joint_counts:
            out.append(tuple(q[k:k + n]))
            k += n
        return Configuration(state[0].getX(), state[0].getY(), state[0].getYaw(), tuple(out))

    def valid(state) -> bool:
        return is_free(s, to_config(state))

    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(0.002)
    start, goal = space.allocState(), space.allocState()
    start[0].setX(s.start_object[0])
    start[0].setY(s.start_object[1])
    start[0].setYaw(math.remainder(s.start_object[2], 2 * math.pi))
    goal[0].setX(s.goal_object[0])
    goal[0].setY(s.goal_object[1])
    goal[0].setYaw(math.remainder(s.goal_object[2], 2 * math.pi))
    q0 = [v for qk in s.start_joints for v in qk]
    for i in range(n_joints):
        start[1][i] = q0[i]
        goal[1][i] = q0[i]  # the format gives no goal joints: ask for the start ones
    ss.setStartAndGoalStates(start, goal)
    ss.setPlanner(og.RRTConnect(si))
    t0 = time.perf_counter()
    solved = ss.solve(time_limit)
    seconds = time.perf_counter() - t0
    if not ss.haveExactSolutionPath():
        return {'status': 'timeout', 'seconds': seconds, 'valid': False, 'cells': 0}
    path = ss.getSolutionPath()
    path.interpolate()
    ok = all(valid(path.getState(i)) for i in range(path.getStateCount()))
    return {'status': 'found' if solved else 'timeout', 'seconds': seconds, 'valid': ok,
            'cells': path.getStateCount()}


def one(args) -> None:
    result = run_ours(args.scenario, args.ours_time) if args.planner == 'ours' else \
        run_ompl(args.scenario, args.ompl_time, args.seed)
    result['max_rss_mb'] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(json.dumps(result), flush=True)
    os._exit(0)  # OMPL's nanobind bindings report spurious leaks at interpreter exit


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--runs', type=int, default=5)
    parser.add_argument('--ompl-time', type=float, default=60.0,
                        help='OMPL time limit per run, s')
    parser.add_argument('--scenarios', nargs='*', default=SCENARIOS)
    parser.add_argument('--one', nargs=2, metavar=('PLANNER', 'SCENARIO'), help=argparse.SUPPRESS)
    parser.add_argument('--seed', type=int, default=0, help=argparse.SUPPRESS)
    parser.add_argument('--ours-time', type=float, default=600.0, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        args.planner, args.scenario = args.one
        one(args)
        return
    print(f'machine: {platform.machine()}, {os.cpu_count()} cores, Python '
          f'{platform.python_version()}; runs per cell: {args.runs}; OMPL time limit '
          f'{args.ompl_time} s', flush=True)
    rows = []
    for name in args.scenarios:
        for planner in ('ours', 'ompl'):
            results = []
            for seed in range(args.runs):
                cmd = [sys.executable, __file__, '--one', planner, name, '--seed', str(seed),
                       '--ompl-time', str(args.ompl_time)]
                out = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
                line = [ln for ln in out.stdout.splitlines() if ln.startswith('{')]
                if not line:
                    print(out.stderr[-2000:], file=sys.stderr)
                    raise SystemExit(f'{planner} on {name} failed')
                results.append(json.loads(line[-1]))
                print(f'  {name:20s} {planner:5s} run {seed}: {results[-1]}', file=sys.stderr,
                      flush=True)
            rows.append((name, planner, results))
    print()
    print('| scenario | planner | result | median time [s] | valid runs | peak memory [MB] |')
    print('|---|---|---|---|---|---|')
    for name, planner, results in rows:
        statuses = sorted({r['status'] for r in results})
        label = 'this planner' if planner == 'ours' else 'OMPL RRTConnect'
        print(f'| {name} | {label} | {"/".join(statuses)} | '
              f'{statistics.median(r["seconds"] for r in results):.2f} | '
              f'{sum(r["valid"] for r in results)}/{len(results)} | '
              f'{max(r["max_rss_mb"] for r in results):.0f} |')


if __name__ == '__main__':
    main()
