"""Fleet scenarios (transport_common/fleet.py): several teams, one workspace.

The format's rules (docs/scenario-format.md, "Fleets"): each team valid on
the shared workspace, names unique and usable as ROS namespaces, start and
goal footprints of different teams apart; a one-team scenario is a fleet of
one, and the one-team loaders refuse a fleet naming it."""
from __future__ import annotations

import copy

import pytest
import yaml

from scenario_fixtures import REPO
from transport_common.cli import main as check_main
from transport_common.fleet import fleet_from_dict, load_fleet
from transport_common.scenario import ScenarioError, load_scenario

TWO_TEAMS = REPO / 'config' / 'fleets' / 'two_teams.yaml'


def _fleet() -> dict:
    return yaml.safe_load(TWO_TEAMS.read_text())


def test_the_shipped_fleet_loads_with_its_teams_on_one_workspace():
    fleet = load_fleet(TWO_TEAMS)
    assert fleet.listed and fleet.team_names == ('north', 'south')
    north, south = fleet.teams
    assert north.workspace is south.workspace is fleet.workspace
    assert north.start_object == (2.5, 6.0, 0.0) and south.goal_object[:2] == (2.5, 3.2)


def test_a_one_team_scenario_is_a_fleet_of_one():
    fleet = load_fleet(REPO / 'config' / 'scenarios' / 'open_room.yaml')
    assert not fleet.listed and fleet.team_names == ('open_room',)


@pytest.mark.parametrize('mutate, field, words', [
    (lambda d: d['teams'][1].update(name='north'), 'teams[1].name', 'duplicate team name'),
    (lambda d: d['teams'][0].update(name='2nd'), 'teams[0].name', 'not a ROS namespace'),
    (lambda d: d['teams'][0].update(name='a__b'), 'teams[0].name', 'not a ROS namespace'),
    (lambda d: d['teams'][1].update(name='south-1'), 'teams[1].name', 'not a ROS namespace'),
    (lambda d: d['teams'][1]['start'].update(object=[3.0, 6.1, 0.0]), 'teams[1].start',
     "meets that of teams[0] ('north')"),
    (lambda d: d['teams'][1]['goal'].update(object=[7.4, 5.9, 0.0]), 'teams[1].goal.object',
     "meets that of teams[0] ('north')"),
    (lambda d: d['teams'][1].update(robots=d['teams'][1]['robots'][:1]), 'teams[1].robots',
     'at least 2 robots'),
    (lambda d: d['teams'][0]['start'].update(object=[4.9, 1.0, 0.0]), 'teams[0].start',
     'not free'),
    (lambda d: d['teams'][0].pop('goal'), 'teams[0].goal', 'missing required field'),
    (lambda d: d.update(teams=[]), 'teams', 'at least 1'),
])
def test_a_bad_fleet_is_refused_naming_the_field(mutate, field, words):
    data = _fleet()
    mutate(data)
    with pytest.raises(ScenarioError) as err:
        fleet_from_dict(data, 'fleet.yaml')
    assert err.value.field == field and words in str(err.value)
    assert len(str(err.value).splitlines()) == 1


def test_the_one_team_loaders_refuse_a_fleet_and_say_what_it_is():
    with pytest.raises(ScenarioError) as err:
        load_scenario(TWO_TEAMS)
    assert err.value.field == 'teams' and 'a fleet of 2 teams' in str(err.value)


def test_check_summarises_every_team_and_exits_2_on_a_bad_one(tmp_path, capsys):
    assert check_main(['check', str(TWO_TEAMS)]) == 0
    out = capsys.readouterr().out
    assert "fleet 'two_teams'" in out and "team 'north'" in out and "team 'south'" in out
    bad = copy.deepcopy(_fleet())
    bad['teams'][1]['name'] = 'north'
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump(bad))
    assert check_main(['check', str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith('error: ') and 'teams[1].name' in err and len(err.splitlines()) == 1
