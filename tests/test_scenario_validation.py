"""Every invalid scenario is refused with one line naming file, field and value."""
import subprocess
import sys

import pytest

from scenario_fixtures import BAD_CASES, REPO, SCENARIOS, set_field as _set, variant, \
    warehouse_dict, write
from transport_common.scenario import ScenarioError, load_scenario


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
