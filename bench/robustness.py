"""Robustness to measurement delay, noise and loss (beyond the paper, which
leaves it to future work).

    ./transport env -- python bench/robustness.py [--scenario pillar_room] [--seeds 3]
        [--out docs/robustness.md --figure docs/images/robustness.png]

Monte Carlo runs of the closed loop (the real controllers on the MuJoCo
model in one process, transport_system/closed_loop.py) over a grid of
measurement delay and noise, and of measurement loss. A run succeeds when
the object reaches the goal (0.01 m, 0.01 rad, at rest) within the time
limit, with no collision and no state outside its cell. Prints a markdown
table: success rate, invariance violations (control steps, mean), time to
goal (mean over successes) and peak internal force (median).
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
DELAYS = (0.0, 0.001, 0.002, 0.005)          # s
NOISES = (0.0, 0.0005, 0.002)               # m and rad (10x on velocities)
DROPS = (0.1, 0.2, 0.4)                     # probability per robot per control step

_PLAN = {}


def _one(args):
    scenario_name, delay, noise, drop, seed, duration = args
    from transport_common.scenario import load_scenario
    from transport_planner.decomposition import PlannerConfig, plan_scenario
    from transport_system.closed_loop import MeasurementFaults, run
    if scenario_name not in _PLAN:
        s = load_scenario(REPO / 'config' / 'scenarios' / f'{scenario_name}.yaml')
        _PLAN[scenario_name] = (s, plan_scenario(s, PlannerConfig())[0])
    s, plan = _PLAN[scenario_name]
    tr, _, _ = run(s, plan, duration, faults=MeasurementFaults(delay, drop, noise, seed),
                   stop_at_goal=True)
    ok = tr.goal_time is not None and not tr.violations and tr.collisions == 0
    return dict(delay=delay, noise=noise, drop=drop, seed=seed, ok=ok,
                violations=len(tr.violations), goal_time=tr.goal_time,
                internal=tr.max_internal_force, diverged=tr.diverged)


def _row(results) -> dict:
    ok = [r for r in results if r['ok']]
    return dict(success=len(ok) / len(results),
                violations=float(np.mean([r['violations'] for r in results])),
                goal_time=float(np.mean([r['goal_time'] for r in ok])) if ok else None,
                internal=float(np.median([r['internal'] for r in results])),
                diverged=sum(r['diverged'] for r in results), runs=len(results))


def _fmt(key, row) -> str:
    d, n, p = key
    t = f'{row["goal_time"]:.1f}' if row['goal_time'] is not None else '-'
    f = f'{row["internal"]:.1f}' if row['internal'] < 1e4 else f'{row["internal"]:.1e}'
    return (f'| {d * 1000:g} | {n * 1000:g} | {p:.0%} | {row["runs"]} | {row["success"]:.0%} | '
            f'{row["violations"]:.0f} | {t} | {f} | {row["diverged"]} |')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--scenario', default='pillar_room')
    parser.add_argument('--seeds', type=int, default=3, help='runs per noisy or lossy cell')
    parser.add_argument('--duration', type=float, default=25.0, help='time limit, s simulated')
    parser.add_argument('--workers', type=int, default=2)
    parser.add_argument('--figure', type=Path, help='PNG of success rate and internal force')
    args = parser.parse_args(argv)
    jobs = []
    for d, n in itertools.product(DELAYS, NOISES):
        for seed in range(1 if n == 0 else args.seeds):
            jobs.append((args.scenario, d, n, 0.0, seed, args.duration))
    for p in DROPS:
        for seed in range(args.seeds):
            jobs.append((args.scenario, 0.0, 0.0, p, seed, args.duration))
    t0 = time.time()
    results = []
    with ProcessPoolExecutor(args.workers) as pool:
        for i, r in enumerate(pool.map(_one, jobs), 1):
            results.append(r)
            print(f'  {i}/{len(jobs)} delay {r["delay"] * 1000:g} ms, noise {r["noise"] * 1000:g}'
                  f' mm, drop {r["drop"]:.0%}, seed {r["seed"]}: '
                  f'{"ok" if r["ok"] else "FAILED"}', file=sys.stderr, flush=True)
    groups = {}
    for r in results:
        groups.setdefault((r['delay'], r['noise'], r['drop']), []).append(r)
    print(f'{args.scenario}, {len(jobs)} runs of at most {args.duration:g} s simulated, control '
          f'at 1 kHz; {platform.machine()}, Python {platform.python_version()}, '
          f'{time.time() - t0:.0f} s wall\n')
    print('| delay (ms) | noise (mm, mrad) | loss | runs | success | invariance violations '
          '(steps, mean) | time to goal (s) | peak internal force (N, median) | diverged |')
    print('|---|---|---|---|---|---|---|---|---|')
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
    for n in NOISES:
        keys = [(d, n, 0.0) for d in DELAYS if (d, n, 0.0) in rows]
        x = [k[0] * 1000 for k in keys]
        axes[0].plot(x, [rows[k]['success'] for k in keys], '-o', label=f'noise {n * 1000:g} mm')
        axes[1].semilogy(x, [rows[k]['internal'] for k in keys], '-o',
                         label=f'noise {n * 1000:g} mm')
    axes[0].set_xlabel('measurement delay [ms]')
    axes[0].set_ylabel('success rate')
    axes[1].set_xlabel('measurement delay [ms]')
    axes[1].set_ylabel('peak internal force [N] (median)')
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


if __name__ == '__main__':
    sys.exit(main())
