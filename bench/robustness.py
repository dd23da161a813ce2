"""Robustness to control rate, measurement delay, noise and loss (beyond the
paper, which leaves it to future work).

    ./transport env -- python bench/robustness.py [--scenario pillar_room] [--seeds 3]
        [--grid full|warehouse|corner] [--figure docs/images/robustness.png]
        [--robot-param NAME=VALUE ...]

Monte Carlo runs of the closed loop (the robot agents, exactly the nodes'
code, on the MuJoCo model in one process, transport_system/closed_loop.py)
over a grid of control period (the physics stays at 1 ms; each command is
held until the next control step), measurement delay, noise and loss. A run
succeeds when the object reaches the goal (0.01 m, 0.01 rad, at rest) within
the time limit, with no collision and no state outside its cell. Prints a
markdown table: success rate, invariance violations (physics steps, mean),
brakes (commands that were not the law's, mean), time to goal (mean over
successes) and peak internal force (median and max). ``--robot-param``
(repeatable, as ``./transport run`` takes it) sets a robot gain for every run.
"""
from __future__ import annotations

import argparse
import itertools
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
PERIODS = (0.001, 0.005, 0.01)              # s, control period
DELAYS = (0.0, 0.002, 0.005, 0.01)          # s, measurement delay
NOISES = (0.0, 0.002)                       # m and rad (10x on velocities)
DROPS = (0.0, 0.2)                          # probability per robot per control step
# The warehouse is ten times longer, and a 1 kHz control loop of it takes
# minutes to simulate: its grid is every delay x noise x loss at 5 and 10 ms,
# and 1 ms without faults.
WAREHOUSE_GRID = [(0.001, 0.0, 0.0, 0.0)] + list(itertools.product((0.005, 0.01), DELAYS,
                                                                   NOISES, DROPS))
# The corner (the slowest control, the longest delay, noise), with and
# without loss: for many seeds there.
CORNER_GRID = [(0.01, 0.01, 0.002, 0.0), (0.01, 0.01, 0.002, 0.2)]

_PLAN: dict[str, tuple] = {}


def _one(args):
    scenario_name, period, delay, noise, drop, seed, duration, gains = args
    from transport_common.scenario import load_scenario
    from transport_planner.decomposition import PlannerConfig, plan_scenario
    from transport_system.closed_loop import MeasurementFaults, run
    if scenario_name not in _PLAN:
        s = load_scenario(REPO / 'config' / 'scenarios' / f'{scenario_name}.yaml')
        _PLAN[scenario_name] = (s, plan_scenario(s, PlannerConfig()).plan)
    s, plan = _PLAN[scenario_name]
    tr, _, _ = run(s, plan, duration, period=period,
                   faults=MeasurementFaults(delay, drop, noise, seed), stop_at_goal=True,
                   gains=gains)
    ok = tr.goal_time is not None and not tr.violations and tr.collisions == 0
    return dict(period=period, delay=delay, noise=noise, drop=drop, seed=seed, ok=ok,
                violations=len(tr.violations), goal_time=tr.goal_time, brakes=tr.brakes,
                internal=tr.max_internal_force, diverged=tr.diverged)


def _row(results) -> dict:
    ok = [r for r in results if r['ok']]
    return dict(success=len(ok) / len(results),
                violations=float(np.mean([r['violations'] for r in results])),
                brakes=float(np.mean([r['brakes'] for r in results])),
                goal_time=float(np.mean([r['goal_time'] for r in ok])) if ok else None,
                internal=float(np.median([r['internal'] for r in results])),
                internal_max=float(np.max([r['internal'] for r in results])),
                diverged=sum(r['diverged'] for r in results), runs=len(results))


def _force(f: float) -> str:
    return f'{f:.1f}' if f < 1e4 else f'{f:.1e}'


def _fmt(key, row) -> str:
    period, d, n, p = key
    t = f'{row["goal_time"]:.1f}' if row['goal_time'] is not None else '-'
    return (f'| {period * 1000:g} | {d * 1000:g} | {n * 1000:g} | {p:.0%} | {row["runs"]} | '
            f'{row["success"]:.0%} | {row["violations"]:.0f} | {row["brakes"]:.0f} | {t} | '
            f'{_force(row["internal"])} | {_force(row["internal_max"])} | {row["diverged"]} |')


def _jobs(args, gains) -> list[tuple]:
    if args.grid == 'warehouse':
        points = WAREHOUSE_GRID
    elif args.grid == 'corner':
        points = CORNER_GRID
    else:
        points = list(itertools.product(PERIODS, DELAYS, NOISES, DROPS))
    jobs = []
    for period, d, n, p in points:
        seeds = 1 if n == 0 and p == 0 else args.seeds   # a fault-free run is deterministic
        for seed in range(seeds):
            jobs.append((args.scenario, period, d, n, p, seed, args.duration, gains))
    return jobs


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--scenario', default='pillar_room')
    parser.add_argument('--seeds', type=int, default=3, help='runs per noisy or lossy point')
    parser.add_argument('--duration', type=float, default=40.0, help='time limit, s simulated')
    parser.add_argument('--grid', choices=('full', 'warehouse', 'corner'), default='full',
                        help='full: every period x delay x noise x loss; warehouse: every '
                             'delay x noise x loss at 5 and 10 ms, 1 ms without faults; '
                             'corner: 10 ms x 10 ms x 2 mm with and without loss')
    parser.add_argument('--workers', type=int, default=2)
    parser.add_argument('--figure', type=Path, help='PNG of success rate and internal force')
    parser.add_argument('--robot-param', action='append', default=[], metavar='NAME=VALUE',
                        help='a robot parameter (config/parameters.yaml) for every run')
    args = parser.parse_args(argv)
    from transport_robot.controller import ControlGains
    from transport_system.run import robot_parameters
    jobs = _jobs(args, ControlGains.from_parameters(robot_parameters(args)))
    t0 = time.time()
    results = []
    with ProcessPoolExecutor(args.workers) as pool:
        for i, r in enumerate(pool.map(_one, jobs), 1):
            results.append(r)
            print(f'  {i}/{len(jobs)} period {r["period"] * 1000:g} ms, delay '
                  f'{r["delay"] * 1000:g} ms, noise {r["noise"] * 1000:g} mm, loss '
                  f'{r["drop"]:.0%}, seed {r["seed"]}: {"ok" if r["ok"] else "FAILED"}',
                  file=sys.stderr, flush=True)
    groups: dict[tuple, list] = {}
    for r in results:
        groups.setdefault((r['period'], r['delay'], r['noise'], r['drop']), []).append(r)
    gains_text = f' ({", ".join(args.robot_param)})' if args.robot_param else ''
    print(f'{args.scenario}{gains_text}, {len(jobs)} runs of at most {args.duration:g} s '
          'simulated; '
          f'{platform.machine()}, Python {platform.python_version()}, '
          f'{time.time() - t0:.0f} s wall\n')
    print('| period (ms) | delay (ms) | noise (mm, mrad) | loss | runs | success | invariance '
          'violations (steps, mean) | brakes (mean) | time to goal (s) | peak internal force '
          '(N, median) | (N, max) | diverged |')
    print('|---|---|---|---|---|---|---|---|---|---|---|---|')
    rows = {k: _row(v) for k, v in groups.items()}
    for key, row in rows.items():
        print(_fmt(key, row))
    if args.figure:
        _figure(rows, args.figure)
    return 0


def _figure(rows, path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for period, n, p in itertools.product(PERIODS, NOISES, DROPS):
        keys = [(period, d, n, p) for d in DELAYS if (period, d, n, p) in rows]
        if not keys:
            continue
        x = [k[1] * 1000 for k in keys]
        label = f'{period * 1000:g} ms, noise {n * 1000:g} mm, loss {p:.0%}'
        axes[0].plot(x, [rows[k]['success'] for k in keys], '-o', label=label)
        axes[1].semilogy(x, [rows[k]['internal_max'] for k in keys], '-o', label=label)
    axes[0].set_xlabel('measurement delay [ms]')
    axes[0].set_ylabel('success rate')
    axes[0].set_ylim(-0.05, 1.05)
    axes[1].set_xlabel('measurement delay [ms]')
    axes[1].set_ylabel('peak internal force [N] (max over runs)')
    axes[1].axhline(50.0, color='k', lw=0.8, ls='--')
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


if __name__ == '__main__':
    sys.exit(main())
