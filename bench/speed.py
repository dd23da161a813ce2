"""Benchmark: how fast the object moves, from the recordings of whole runs.

    ./transport env -- python bench/speed.py [--scenarios warehouse pillar_room ...]
        [--robot-param NAME=VALUE ...] [--run-args "--witness-room 0.5"] [--no-defaults]
    ./transport env -- python bench/speed.py --families rooms hairpin ... [--held-out]
        [--per-family 2]

Each scenario is run with ``./transport run`` (lock-step: the figures are the
same on every machine): the shipped ones, or with ``--families`` the first
``--per-family`` feasible layouts of each of the planner benchmark's
generated families (bench/families.py; ``--held-out`` its held-out seeds,
which nothing was tuned on). Its recording is measured up to the goal: the
simulated time to the goal, the object's path length and mean speed, the
time it spends below 5 cm/s, and the longest such stretch outside the final
approach (the last cell), with how far from its goal position the object
is during that stretch. ``--robot-param NAME=VALUE`` (repeatable) also
runs every scenario with those robot gains, side by side with the defaults,
e.g. ``--robot-param ready_speed=0.3`` (docs/method.md, "Speed"), or with
``--no-defaults`` only with them; ``--run-args`` adds other flags of
``./transport run`` to that second configuration (e.g. a planner flag).
Prints a markdown table.
"""
from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = ['warehouse', 'pillar_room', 'open_room', 'three_robots', 'four_robots',
             'maps/warehouse_map']
SLOW = 0.05   # m/s


def scenario_path(name: str) -> Path:
    """A shipped scenario's file (``warehouse``, ``maps/warehouse_map``), or the file named."""
    if name.endswith('.yaml'):
        return Path(name)
    if name.startswith('maps/'):
        return REPO / 'config' / f'{name}.yaml'
    return REPO / 'config' / 'scenarios' / f'{name}.yaml'


def generated(families: list[str], held_out: bool, per_family: int, directory: Path) -> list[str]:
    """The first ``per_family`` layouts of each family that have a path (the
    ones infeasible by construction have nothing to measure), written as
    scenario files into ``directory``: their paths."""
    sys.path.insert(0, str(REPO / 'bench'))
    from families import layouts
    chosen: dict[str, list[str]] = {f: [] for f in families}
    for lay in layouts(families, held_out):
        if not lay.infeasible_by_construction and len(chosen[lay.kind]) < per_family:
            chosen[lay.kind].append(str(lay.write(directory)))
    return [path for f in families for path in chosen[f]]


def longest_slow(t: np.ndarray, dt: np.ndarray, speed: np.ndarray, cell: np.ndarray,
                 n_cells: int, xy: np.ndarray, goal,
                 approach: float | None = None) -> tuple[float, float, float]:
    """The longest stretch below SLOW outside the final approach (the last
    cell, or with ``approach`` the last that many m from the goal position)
    of states at times ``t`` (s), each lasting ``dt`` (s), with the
    object's ``speed`` (m/s), the executing ``cell`` and position ``xy``
    (world frame, m): its length (s), its start (s) and how far the object
    is from its ``goal`` position during it (m): a team still far from the
    goal creeps; one at it may be turning its arms into the goal pose's free
    joints (bench/maps/README.md, tight_hall)."""
    longest, run, since = 0.0, 0.0, 0.0
    first, span = 0, (0, 0)   # the current stretch's first sample; the longest's samples
    if approach is None:
        counted = cell < n_cells - 1
    else:
        counted = np.hypot(xy[:, 0] - goal[0], xy[:, 1] - goal[1]) > approach
    for i in range(len(t)):
        if speed[i] < SLOW and counted[i]:
            first = i if run == 0.0 else first
            run += float(dt[i])
            if run > longest:
                longest, since, span = run, float(t[first]), (first, i + 1)
        else:
            run = 0.0
    part = xy[span[0]:span[1]]
    far = float(np.max(np.hypot(part[:, 0] - goal[0], part[:, 1] - goal[1]))) if len(part) else 0.0
    return longest, since, far


def measure(out: Path, n_robots: int, goal: tuple[float, float],
            approach: float | None = None) -> dict:
    """The figures of the run recorded in ``out``, up to its first state at the
    goal; ``goal``: the object's goal position (world frame, m); ``approach``:
    see :func:`longest_slow`."""
    from transport_common.announcements import counted, executing_cell
    from transport_robot.controller import ControlGains
    from transport_system.recording import read_recording
    rec = read_recording(out / 'run.mcap', n_robots)
    metrics = json.loads((out / 'metrics.json').read_text())
    n_cells = metrics['cells']
    starts = counted(rec.ready, n_robots, n_cells, ControlGains().ready_delay).starts
    cell = executing_cell(rec.t, starts)
    stop = int(np.searchsorted(rec.t, metrics['sim_time'], side='right'))
    t, v = rec.t[:stop], np.hypot(rec.twist[:stop, 0], rec.twist[:stop, 1])
    dt = np.diff(t, append=t[-1])
    slow = v < SLOW
    longest, since, far = longest_slow(t, dt, v, cell, n_cells, rec.pose[:stop, :2], goal,
                                        approach)
    path = float(np.sum(v * dt))
    return {'reached': metrics['reached_goal'], 'sim_time': metrics['sim_time'],
            'cells': n_cells, 'path': path, 'mean_speed': path / max(metrics['sim_time'], 1e-9),
            'slow_time': float(dt[slow].sum()), 'longest_slow': longest, 'at': since,
            'from_goal': far,
            'collisions': metrics['collisions'],
            'violations': metrics['invariance_violations'],
            'internal_force': metrics['max_internal_force']}


def run(name: str, extra: list[str]) -> dict:
    from transport_common.scenario import load_scenario
    scenario = load_scenario(scenario_path(name))
    with tempfile.TemporaryDirectory(prefix='speed-') as tmp:
        out = Path(tmp) / 'run'
        proc = subprocess.run([sys.executable, '-m', 'transport_system.run',
                               str(scenario_path(name)), '--out', str(out), '--quiet',
                               '--time-limit', '300', *extra],
                              capture_output=True, text=True)
        if not (out / 'metrics.json').exists():
            return {'error': proc.stderr.strip().splitlines()[-1:]}
        metrics = json.loads((out / 'metrics.json').read_text())
        if metrics['plan_status'] != 'found':
            return {'error': f'plan {metrics["plan_status"]} after '
                             f'{metrics["planner_seconds"]:.1f} s'}
        return measure(out, scenario.n_robots, scenario.goal_object[:2])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--scenarios', nargs='*', default=SCENARIOS,
                        help='shipped scenario names or scenario files')
    parser.add_argument('--families', nargs='*', default=[],
                        help="the planner benchmark's generated families instead")
    parser.add_argument('--held-out', action='store_true', help="the families' held-out seeds")
    parser.add_argument('--per-family', type=int, default=2)
    parser.add_argument('--robot-param', action='append', default=[], metavar='NAME=VALUE',
                        help='robot gains to run besides the defaults')
    parser.add_argument('--run-args', default='', metavar='FLAGS',
                        help='other ./transport run flags for the second configuration, '
                             'e.g. "--witness-room 0.5"')
    parser.add_argument('--no-defaults', action='store_true',
                        help='run only with the --robot-param gains and --run-args')
    args = parser.parse_args()
    other = [a for p in args.robot_param for a in ('--robot-param', p)] + \
        shlex.split(args.run_args)
    if args.no_defaults and not other:
        parser.error('--no-defaults needs --robot-param or --run-args')
    label = ' '.join(args.robot_param + ([args.run_args] if args.run_args else []))
    configs: list[tuple[str, list[str]]] = ([] if args.no_defaults else [('defaults', [])]) + (
        [(label, other)] if other else [])
    print('| scenario | gains | at the goal | sim time [s] | cells | path [m] | mean speed '
          '[m/s] | below 5 cm/s [s] | longest below 5 cm/s outside the last cell [s] | '
          'farthest from the goal during it [m] | collisions | violations | '
          'internal force [N] |')
    print('|---|---|---|---|---|---|---|---|---|---|---|---|---|')
    means: dict[str, list[float]] = {c: [] for c, _ in configs}
    layouts_dir = tempfile.TemporaryDirectory(prefix='speed-layouts-')
    names = generated(args.families, args.held_out, args.per_family,
                      Path(layouts_dir.name)) if args.families else args.scenarios
    for name in names:
        for label, extra in configs:
            r = run(name, extra)
            shown = Path(name).stem if name.endswith('.yaml') else name
            if 'error' in r:
                print(f'| {shown} | {label} | error: {r["error"]} |', flush=True)
                continue
            means[label].append(r['mean_speed'])
            print(f'| {shown} | {label} | {"yes" if r["reached"] else "no"} | '
                  f'{r["sim_time"]:.2f} | {r["cells"]} | {r["path"]:.2f} | '
                  f'{r["mean_speed"]:.3f} | {r["slow_time"]:.2f} | {r["longest_slow"]:.2f} '
                  f'(t = {r["at"]:.2f}) | {r["from_goal"]:.2f} | {r["collisions"]} | '
                  f'{r["violations"]} | '
                  f'{r["internal_force"]:.2f} |', flush=True)
    for label, values in means.items():
        if values:
            print(f'\n{label}: median mean speed {np.median(values):.3f} m/s over '
                  f'{len(values)} runs')
    return 0


if __name__ == '__main__':
    sys.exit(main())
