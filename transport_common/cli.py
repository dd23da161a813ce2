"""``./transport check SCENARIO.yaml``: validate a scenario (one team, or a
fleet of teams) and print a summary.

Exit 0 valid, 2 invalid (one line on stderr naming file, field and value)."""
from __future__ import annotations

import argparse
import sys

from transport_common.exit_codes import INVALID_INPUT as EXIT_INVALID_INPUT
from transport_common.fleet import Fleet, load_fleet
from transport_common.interrupts import run_interruptible
from transport_common.resources import resolve_scenario
from transport_common.scenario import ScenarioError


def summary(scenario) -> str:
    """A one-team scenario's summary."""
    return '\n'.join([f'scenario {scenario.name!r} ({scenario.source})',
                      *_workspace_lines(scenario.workspace), *_team_lines(scenario, '  ')])


def fleet_summary(fleet: Fleet) -> str:
    """A fleet's summary: the shared workspace, then each team."""
    lines = [f'fleet {fleet.name!r} ({fleet.source}): {len(fleet.teams)} teams',
             *_workspace_lines(fleet.workspace)]
    for team in fleet.teams:
        lines += [f'  team {team.name!r}', *_team_lines(team, '    ')]
    return '\n'.join(lines)


def _workspace_lines(ws) -> list[str]:
    return [f'  workspace: boundary of {len(ws.boundary)} vertices, {len(ws.obstacles)} '
            f'obstacles, free area {ws.free.area:.2f} m^2',
            *([f'  map: {ws.map_info.source}: {ws.map_info.cells} occupied or unknown cells '
               f'in {ws.map_info.obstacles} obstacles, grown by at most '
               f'{ws.map_info.growth:.3f} m'] if ws.map_info else [])]


def _team_lines(team, indent: str) -> list[str]:
    return [f'{indent}object: {len(team.object.shape)}-gon, {team.object.mass} kg',
            f'{indent}robots: {team.n_robots}, joints per robot {list(team.joint_counts)}',
            f'{indent}start: object {list(team.start_object)}, joints '
            f'{[list(q) for q in team.start_joints]}',
            f'{indent}goal: object {list(team.goal_object)}']


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='./transport', description=__doc__)
    sub = parser.add_subparsers(dest='command', required=True)
    check = sub.add_parser('check', help='validate a scenario file')
    check.add_argument('scenario')
    args = parser.parse_args(argv)
    try:
        fleet = load_fleet(resolve_scenario(args.scenario))
    except ScenarioError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return EXIT_INVALID_INPUT
    print(fleet_summary(fleet) if fleet.listed else summary(fleet.teams[0]))
    return 0


if __name__ == '__main__':
    sys.exit(run_interruptible(main, 'check'))
