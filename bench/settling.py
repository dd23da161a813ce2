"""How a run settles into each cell's goal intervals (docs/warehouse_run.md).

    ./transport env -- python bench/settling.py out/demo

From a run directory of `./transport run` (run.mcap, plan.json): per cell
transition, for the orientation and each arm joint, how far the state went
beyond the goal interval it was converging to while the cell executed
(overshoot, as a percentage of that interval's width: 0 when it stayed
inside once it entered) and how many times its rate changed sign after
entering it (oscillations); and over the whole run the peak total torque on
the object and the peak internal force.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from transport_common.plan import read_plan
from transport_common.resources import resolve_scenario
from transport_common.scenario import load_scenario
from transport_robot.controller import ControlGains, build_tasks
from transport_system.metrics import internal_forces, measured_span, object_wrench
from transport_system.plots import lifted_orientation
from transport_system.recording import read_recording


def _settling(x: np.ndarray, goal: tuple[float, float]) -> tuple[float, int]:
    """(overshoot % of the goal width after first entering it, sign changes of
    the rate after that)."""
    lo, hi = goal
    width = max(hi - lo, 1e-9)
    inside = np.flatnonzero((x >= lo) & (x <= hi))
    if not inside.size:
        return float('nan'), 0
    after = x[inside[0]:]
    beyond = max(float(np.max(after - hi)), float(np.max(lo - after)), 0.0)
    rate = np.diff(after)
    rate = rate[np.abs(rate) > 1e-6]   # ignore the flat parts (noise-free, at rest)
    return 100.0 * beyond / width, int(np.sum(np.diff(np.sign(rate)) != 0))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('run', type=Path, help='a run directory of ./transport run')
    parser.add_argument('--scenario', default='warehouse')
    args = parser.parse_args(argv)
    scenario = load_scenario(resolve_scenario(args.scenario))
    plan = read_plan(args.run / 'plan.json')
    rec = read_recording(args.run / 'run.mcap', scenario.n_robots)
    gains = ControlGains()
    span = measured_span(rec, plan, scenario, gains.ready_delay)
    theta = lifted_orientation(rec, plan)
    tasks = [build_tasks(scenario, plan, k, gains) for k in range(scenario.n_robots)]
    print('| cell | orientation overshoot (% of goal width) / oscillations | joints |')
    print('|---|---|---|')
    worst, most = 0.0, 0
    for c in range(len(plan.cells)):
        idx = np.flatnonzero(span.cell[:span.stop] == c)
        if not idx.size:
            continue
        o, n = _settling(theta[idx], tasks[0][c].theta_goal)
        parts = []
        for k in range(scenario.n_robots):
            for j, goal in enumerate(tasks[k][c].joint_goals):
                jo, jn = _settling(rec.joints[k][idx, 3 + j], goal)
                parts.append(f'robot_{k} joint {j + 1}: {jo:.1f} % / {jn}')
                worst, most = max(worst, jo), max(most, jn)
        worst, most = max(worst, o), max(most, n)
        print(f'| {c + 1} | {o:.1f} % / {n} | {"; ".join(parts)} |')
    wrench = object_wrench(rec)[:span.stop]
    print(f'\nworst overshoot {worst:.1f} % of a goal width, at most {most} rate reversals; '
          f'peak total torque on the object {np.abs(wrench[:, 2]).max():.2f} N m, peak total '
          f'force {np.hypot(wrench[:, 0], wrench[:, 1]).max():.2f} N, peak internal force '
          f'{internal_forces(rec)[:span.stop].max():.2f} N')
    return 0


if __name__ == '__main__':
    sys.exit(main())
