"""Every invalid scenario is refused with one line naming file, field and value."""
import math
import subprocess
import sys

import pytest

from scenario_fixtures import REPO, SCENARIOS, variant, warehouse_dict, write
from transport_common.scenario import ScenarioError, load_scenario


def _set(path, value):
    def mutate(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return mutate


BOWTIE = [[0, 0], [1, 1], [1, 0], [0, 1]]

# (case id, mutation, expected field in the message, expected words in the message)
BAD_CASES = [
    ('missing-field', lambda d: d['object'].pop('mass'), 'object.mass', 'missing'),
    ('mistyped-field', _set(['object', 'mass'], 'heavy'), 'object.mass', 'expected a number'),
    ('nan', _set(['start', 'object'], [math.nan, 2.0, 1.57]), 'start.object[0]', 'finite'),
    ('infinite', _set(['object', 'inertia'], math.inf), 'object.inertia', 'finite'),
    ('negative-mass', _set(['robots', 0, 'base', 'mass'], -1.0), 'robots[0].base.mass',
     'positive'),
    ('self-intersecting', _set(['object', 'shape'], BOWTIE), 'object.shape',
     'self-intersecting'),
    ('degenerate-collinear', _set(['robots', 1, 'base', 'shape'], [[0, 0], [1, 0], [2, 0]]),
     'robots[1].base.shape', 'degenerate'),
    ('degenerate-two-vertices', _set(['object', 'shape'], [[0, 0], [1, 0]]), 'object.shape',
     'at least 3'),
    ('closed-polygon', _set(['workspace', 'boundary'], [[0, 0], [7, 0], [7, 9.6], [0, 0]]),
     'workspace.boundary', 'closed'),
    ('one-robot', lambda d: (d['robots'].pop(), d['start']['joints'].pop()), 'robots',
     'at least 2 robots'),
    ('start-joint-count', _set(['start', 'joints'], [[0.0, 0.0], [0.0]]), 'start.joints[0]',
     '1 joints'),
    ('start-joint-lists', _set(['start', 'joints'], [[0.0]]), 'start.joints', 'one list per'),
    ('arm-joint-count', lambda d: d['robots'][0]['arm']['joints'].append(
        {'type': 'revolute', 'limits': [-1, 1]}), 'robots[0].arm.joints', 'need 1 joints'),
    ('one-link', lambda d: (d['robots'][0]['arm']['links'].pop(),
                            d['robots'][0]['arm']['joints'].pop()),
     'robots[0].arm.links', 'at least 2 links'),
    ('start-outside-limits', _set(['start', 'joints'], [[0.0], [2.5]]), 'start.joints[1][0]',
     'outside the joint limits'),
    ('unknown-joint-type', _set(['robots', 1, 'arm', 'joints', 0, 'type'], 'ball'),
     'robots[1].arm.joints[0].type', 'unknown joint type'),
    ('inverted-limits', _set(['robots', 0, 'arm', 'joints', 0, 'limits'], [1.0, -1.0]),
     'robots[0].arm.joints[0].limits', 'lower < upper'),
    ('start-in-obstacle', _set(['start', 'object'], [3.4, 3.0, 1.57]), 'start',
     'meets workspace.obstacles[0]'),
    ('start-outside-boundary', _set(['start', 'object'], [0.9, 1.0, 1.57]), 'start',
     'workspace'),
    ('goal-in-obstacle', _set(['goal', 'object'], [3.0, 3.0, 0.0]), 'goal.object',
     'meets workspace.obstacles[0]'),
    ('goal-outside-boundary', _set(['goal', 'object'], [8.0, 8.0, 0.0]), 'goal.object',
     'workspace.boundary'),
    ('start-self-collision', _set(['start', 'object'], [1.2, 2.0, 0.0]), 'start', 'workspace'),
    ('unknown-field', _set(['object', 'colour'], 'red'), 'object.colour', 'unknown field'),
    ('not-a-list', _set(['workspace', 'obstacles'], 'none'), 'workspace.obstacles',
     'expected a list'),
]


@pytest.mark.parametrize('case,mutate,field,words', BAD_CASES, ids=[c[0] for c in BAD_CASES])
def test_invalid_scenario_is_refused(tmp_path, case, mutate, field, words):
    path = write(tmp_path, variant(mutate))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert message.startswith(f'{path}: {field}:'), message
    assert words in message, message
    assert '\n' not in message


def test_yaml_syntax_error_names_line(tmp_path):
    path = write(tmp_path, 'name: x\nworkspace: [1, 2\n')
    with pytest.raises(ScenarioError, match=r'invalid YAML at line \d+'):
        load_scenario(path)


def test_missing_file_and_empty_file(tmp_path):
    with pytest.raises(ScenarioError, match='cannot read file'):
        load_scenario(tmp_path / 'absent.yaml')
    with pytest.raises(ScenarioError, match='expected a mapping'):
        load_scenario(write(tmp_path, ''))


def test_self_collision_between_robots_is_refused(tmp_path):
    # Both robots grasp the same end of the object: their arms and bases coincide.
    data = variant(_set(['robots', 1, 'grasp'], [0.6, 0.0, 3.14159265]))
    with pytest.raises(ScenarioError, match=r'start configuration is not free: '
                       r'robot_0/\w+ overlaps robot_1/\w+'):
        load_scenario(write(tmp_path, data))


def test_shipped_scenarios_are_valid():
    paths = sorted(SCENARIOS.glob('*.yaml'))
    assert paths
    for path in paths:
        scenario = load_scenario(path)
        assert scenario.n_robots >= 2


def test_nan_written_as_yaml_nan_is_refused(tmp_path):
    text = (SCENARIOS / 'warehouse.yaml').read_text().replace('mass: 1.0', 'mass: .nan', 1)
    with pytest.raises(ScenarioError, match=r'object\.mass: must be a finite number'):
        load_scenario(write(tmp_path, text))


def test_check_command_exits_2_with_one_line_and_no_traceback(tmp_path):
    path = write(tmp_path, variant(_set(['robots', 1, 'arm', 'joints', 0, 'type'], 'ball')))
    result = subprocess.run([sys.executable, '-m', 'transport_common.cli', 'check', str(path)],
                            capture_output=True, text=True, cwd=REPO)
    assert result.returncode == 2
    assert 'Traceback' not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert str(path) in lines[0] and 'robots[1].arm.joints[0].type' in lines[0] \
        and "'ball'" in lines[0]


def test_valid_scenario_loads_with_its_values():
    s = load_scenario(SCENARIOS / 'warehouse.yaml')
    assert s.name == 'warehouse'
    assert s.start_object == (0.9, 2.0, 1.57)
    assert s.goal_object == (5.0, 8.0, 4.663)
    assert s.joint_counts == (1, 1)
    assert s.robots[0].arm.joints[0].limits == (-1.8, 1.8)
    assert warehouse_dict()['robots'][0]['grasp'][0] == s.robots[0].grasp[0]
