"""Fleets: several teams on one floor, each carrying its own object.

A fleet scenario has ``teams:`` instead of one team: a list whose every
entry is a one-team scenario without its workspace (``name``, ``object``,
``robots``, ``start``, ``goal``), all sharing the file's ``workspace``
(docs/scenario-format.md, "Fleets"). A one-team scenario is a fleet of one
team, named by the scenario.

Beyond what each team must satisfy alone, a fleet is refused when two teams
have the same name, when a name cannot be a ROS namespace (each team runs
in ``/<team>/``), or when two teams' start footprints (object, robots'
bases and links at the start) meet, or their goal footprints do (at the
goal pose with the team's start joints: the footprint each team keeps if
it arrives with its arms as it left).

Pure (no rclpy): shapely and the scenario model.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import shapely

from transport_common.footprint import placed_polygons
from transport_common.model import Configuration, Scenario, Workspace
from transport_common.scenario import (
    TEAM_FIELDS,
    FieldReader,
    read_document,
    read_name,
    read_team,
    read_workspace,
    scenario_from_dict,
)

# A ROS 2 name token: a letter, then letters, digits and single underscores.
TEAM_NAME = re.compile(r'[A-Za-z](?:[A-Za-z0-9]|_(?!_))*')
MAX_TEAMS = 32


@dataclass(frozen=True, eq=False)
class Fleet:
    """A validated fleet: ``teams``, each a one-team Scenario named by its
    team and sharing ``workspace``; ``listed``: False for a one-team
    scenario read as a fleet of one."""

    name: str
    source: str
    workspace: Workspace
    teams: tuple[Scenario, ...]
    listed: bool = True

    @property
    def team_names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.teams)


def load_fleet(path: str | Path) -> Fleet:
    """The fleet in ``path``, or the one team of a one-team scenario;
    ScenarioError naming the file, field and value otherwise."""
    data, source = read_document(path)
    return fleet_from_dict(data, source)


def fleet_from_dict(data: Any, source: str = '<dict>') -> Fleet:
    """Validate parsed fleet data (or one team's: a fleet of one)."""
    if not (isinstance(data, dict) and 'teams' in data):
        team = scenario_from_dict(data, source)
        return Fleet(team.name, source, team.workspace, (team,), listed=False)
    rd = FieldReader(source)
    top = rd.mapping(data, '', ['name', 'workspace', 'teams'])
    name = read_name(rd, top['name'], 'name')
    workspace = read_workspace(rd, top['workspace'])
    entries = rd.sequence(top['teams'], 'teams', min_len=1)
    if len(entries) > MAX_TEAMS:
        rd.fail('teams', f'{len(entries)} teams, more than the limit of {MAX_TEAMS}')
    teams: list[Scenario] = []
    for i, entry in enumerate(entries):
        field = f'teams[{i}]'
        node = rd.mapping(entry, field, ['name', *TEAM_FIELDS])
        team_name = _team_name(rd, node['name'], f'{field}.name', [t.name for t in teams])
        teams.append(read_team(rd, node, f'{field}.', team_name, workspace))
    _check_apart(rd, teams)
    return Fleet(name, source, workspace, tuple(teams))


def _team_name(rd: FieldReader, node: Any, field: str, taken: list[str]) -> str:
    name = read_name(rd, node, field)
    if not TEAM_NAME.fullmatch(name):
        rd.fail(field, 'not a ROS namespace (a letter, then letters, digits and single '
                'underscores)', name)
    if name in taken:
        rd.fail(field, f'duplicate team name (teams[{taken.index(name)}] has it)', name)
    return name


def start_footprint(team: Scenario):
    """The team's footprint (object, bases, links; world frame, m) at its start."""
    config = Configuration(*team.start_object, joints=team.start_joints)
    return shapely.union_all(list(placed_polygons(team, config).values()))


def goal_footprint(team: Scenario):
    """The team's footprint at its goal pose with its start joints."""
    config = Configuration(*team.goal_object, joints=team.start_joints)
    return shapely.union_all(list(placed_polygons(team, config).values()))


def _check_apart(rd: FieldReader, teams: list[Scenario]) -> None:
    for end, footprint in (('start', start_footprint), ('goal', goal_footprint)):
        shapes = [footprint(t) for t in teams]
        for j in range(len(teams)):
            for i in range(j):
                if shapes[i].intersects(shapes[j]):
                    field = f'teams[{j}].{end}' + ('.object' if end == 'goal' else '')
                    pose = teams[j].start_object if end == 'start' else teams[j].goal_object
                    rd.fail(field, f'its {end} footprint meets that of teams[{i}] '
                            f'({teams[i].name!r})', list(pose))
