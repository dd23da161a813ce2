"""``./transport check SCENARIO.yaml``: validate a scenario and print a summary.

Exit 0 valid, 2 invalid (one line on stderr naming file, field and value)."""
from __future__ import annotations

import argparse
import sys

from transport_common.exit_codes import INVALID_INPUT as EXIT_INVALID_INPUT
from transport_common.interrupts import run_interruptible
from transport_common.resources import resolve_scenario
from transport_common.scenario import ScenarioError, load_scenario


def summary(scenario) -> str:
    ws = scenario.workspace
    lines = [f'scenario {scenario.name!r} ({scenario.source})',
             f'  workspace: boundary of {len(ws.boundary)} vertices, {len(ws.obstacles)} obstacles,'
             f' free area {ws.free.area:.2f} m^2',
             *([f'  map: {ws.map_info.source}: {ws.map_info.cells} occupied or unknown cells '
                f'in {ws.map_info.obstacles} obstacles, grown by at most '
                f'{ws.map_info.growth:.3f} m'] if ws.map_info else []),
             f'  object: {len(scenario.object.shape)}-gon, {scenario.object.mass} kg',
             f'  robots: {scenario.n_robots}, joints per robot {list(scenario.joint_counts)}',
             f'  start: object {list(scenario.start_object)}, joints '
             f'{[list(q) for q in scenario.start_joints]}',
             f'  goal: object {list(scenario.goal_object)}']
    return '\n'.join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='./transport', description=__doc__)
    sub = parser.add_subparsers(dest='command', required=True)
    check = sub.add_parser('check', help='validate a scenario file')
    check.add_argument('scenario')
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(resolve_scenario(args.scenario))
    except ScenarioError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return EXIT_INVALID_INPUT
    print(summary(scenario))
    return 0


if __name__ == '__main__':
    sys.exit(run_interruptible(main, 'check'))
