"""``./transport plan SCENARIO.yaml --out PLAN.json [--figure PLAN.png] [--time-limit S]``

Plans a scenario with the complete cell-decomposition planner and writes the
plan (format cell-plan/1). Exit codes: 0 found, 3 infeasible (proved),
4 limit (time, iteration or minimum slice size), 2 invalid input (nothing
written). Progress goes to stderr, a summary to stdout.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from transport_common import exit_codes
from transport_common.interrupts import run_interruptible
from transport_common.outputs import OutputError, check_output_file
from transport_common.parameters import ParameterError, defaults, node_schema
from transport_common.plan import CellPlan, PlanStatus
from transport_common.resources import resolve_scenario
from transport_common.scenario import ScenarioError, load_scenario
from transport_common.way_room import way_rooms
from transport_planner.decomposition import PlannerConfig, plan_scenario

EXIT_CODES = {PlanStatus.FOUND: exit_codes.OK, PlanStatus.INFEASIBLE: exit_codes.INFEASIBLE,
              PlanStatus.LIMIT: exit_codes.LIMIT}
EXIT_INVALID_INPUT = exit_codes.INVALID_INPUT

# command-line flag -> planner parameter (config/parameters.yaml, node "planner")
FLAGS = {'time_limit': '--time-limit', 'max_iterations': '--max-iterations',
         'max_slices': '--max-slices',
         'safety_margin': '--safety-margin', 'slice_overlap': '--slice-overlap',
         'min_slice_fraction': '--min-slice-fraction', 'min_region_width': '--min-region-width',
         'witness_attempts': '--witness-attempts', 'witness_room': '--witness-room',
         'orientation_splits': '--orientation-splits'}


def planner_config(values: dict) -> PlannerConfig:
    """The planner configuration from checked parameter values."""
    return PlannerConfig(**{k: values[k] for k in FLAGS})


def limits_text(values: dict) -> str:
    """The search's limits in words."""
    wall = f'{values["time_limit"]} s' if values['time_limit'] > 0 else 'none'
    return (f'{values["max_iterations"]} iterations, {values["max_slices"]} slices, '
            f'wall time {wall}')


def plan_summary(plan: CellPlan, start=None, goal=None) -> str:
    """The plan in words: its status and figures, then each cell's intervals,
    its region's area and, with the object's ``start`` and ``goal`` poses,
    the room along its way (the least distance from the way through the cell
    to its region's edge, where that is, and the median; way_room.py)."""
    s = plan.stats
    lines = [f'status: {plan.status}',
             f'cells: {len(plan.cells)}  slices: {s.slices}  iterations: {s.iterations}  '
             f'seconds: {s.seconds:.2f}  unclassified volume: {s.unclassified_volume:.4f}']
    if plan.reason:
        lines.append(f'reason: {plan.reason}')
    rooms = way_rooms(plan.cells, start, goal) if start is not None else []
    for i, c in enumerate(plan.cells):
        joints = '  '.join(f'[{lo:.3f}, {hi:.3f}]' for box in c.joints for lo, hi in box)
        line = (f'  {i + 1:3d}  theta [{c.theta[0]:.3f}, {c.theta[1]:.3f}]  q {joints}  '
                f'region {c.region.area:.2f} m^2')
        if rooms:
            r = rooms[i]
            line += (f'  way {r.length:.1f} m, room {r.least:.3f} m at ({r.at[0]:.2f}, '
                     f'{r.at[1]:.2f}), median {r.median:.3f} m' if r.at is not None else
                     f'  way {r.length:.1f} m (round: not straight in the region), room '
                     f'{r.least:.3f} m')
        lines.append(line)
    return '\n'.join(lines)


def progress_text(iteration, dec, elapsed) -> str:
    """One line of the search's progress (the CLI's and the planner node's)."""
    text = (f'{elapsed:6.1f} s  iteration {iteration}  slices {len(dec.leaves)}  '
            f'cells {dec.n_cells()}  unclassified {dec.unclassified_volume():.4f}')
    closest = dec.closest_to_goal()
    if closest is not None:
        text += f'  start reaches positions {closest:.2f} m from the goal position'
    if dec.witness_attempts:
        text += f'  witness attempt {dec.witness_attempts}'
    return text


class Progress:
    """Progress on stderr about once a second: iterations, slices, cells, and
    the volume not yet classified."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.last = -1.0

    def __call__(self, iteration, dec, elapsed) -> None:
        if self.quiet or elapsed - self.last < 1.0:
            return
        self.last = elapsed
        print(f'plan: {progress_text(iteration, dec, elapsed)}', file=sys.stderr, flush=True)


def main(argv=None) -> int:
    specs = node_schema('planner')
    parser = argparse.ArgumentParser(prog='./transport plan', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('scenario', help='scenario YAML file')
    parser.add_argument('--out', required=True, help='plan JSON to write')
    parser.add_argument('--figure', help='PNG picture of the plan to write')
    parser.add_argument('--quiet', action='store_true', help='no progress on stderr')
    kinds = {'double': float, 'integer': int}
    for name, flag in FLAGS.items():
        spec = specs[name]
        parser.add_argument(flag, dest=name, type=kinds[spec.type], default=spec.default,
                            help=f'{spec.description} (default {spec.default})')
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse has printed its message
        return EXIT_INVALID_INPUT if exc.code else 0
    try:
        values = defaults(tuple(specs.values()))
        values.update({k: specs[k].check(getattr(args, k)) for k in FLAGS})
        scenario_path = resolve_scenario(args.scenario)
        # Every output checked before any work: never replace an input or a device.
        check_output_file('--out', args.out, (scenario_path,))
        if args.figure is not None:
            check_output_file('--figure', args.figure, (scenario_path, Path(args.out)))
        scenario = load_scenario(scenario_path)
    except (ScenarioError, ParameterError, OutputError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return EXIT_INVALID_INPUT

    t0 = time.monotonic()
    print(f'plan: {scenario.name}: {scenario.n_robots} robots, joints '
          f'{list(scenario.joint_counts)}, limits: {limits_text(values)}',
          file=sys.stderr, flush=True)
    result = plan_scenario(scenario, planner_config(values), Progress(args.quiet))
    plan = result.plan
    plan.write(args.out)
    if args.figure:
        from transport_planner.figure import draw_plan
        draw_plan(scenario, plan, args.figure, result.blocked)
    print(f'plan: {plan.status} after {time.monotonic() - t0:.1f} s; wrote {args.out}'
          + (f' and {args.figure}' if args.figure else ''), file=sys.stderr)
    print(plan_summary(plan, scenario.start_object, scenario.goal_object))
    for note in result.notes(values['safety_margin']):
        print(f'  note: {note}')
    return EXIT_CODES[plan.status]


if __name__ == '__main__':
    sys.exit(run_interruptible(main, 'plan'))
