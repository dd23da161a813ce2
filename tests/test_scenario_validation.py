"""Every invalid scenario is refused with one line naming file, field and value,
with bounded work whatever the file holds."""
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from scenario_fixtures import BAD_CASES, REPO, SCENARIOS, variant, warehouse_dict, write
from scenario_fixtures import set_field as _set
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


# Hostile or odd inputs: bounded work, one line, the right verdict.

def _write(tmp_path, name, data) -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def _offset(data, off):
    ws = data['workspace']
    ws['boundary'] = [[x + off, y + off] for x, y in ws['boundary']]
    ws['obstacles'] = [[[x + off, y + off] for x, y in o] for o in ws['obstacles']]
    for key in ('start', 'goal'):
        data[key]['object'][0] += off
        data[key]['object'][1] += off
    return data


def test_map_coordinates_far_from_the_origin_are_accepted(tmp_path):
    load_scenario(_write(tmp_path, 'utm.yaml', _offset(warehouse_dict(), 5e5)))


@pytest.mark.parametrize('value', [0, False, '', 'none'])
def test_obstacles_that_are_not_a_list_are_refused(tmp_path, value):
    data = warehouse_dict()
    data['workspace']['obstacles'] = value
    with pytest.raises(ScenarioError, match='workspace.obstacles: expected a list'):
        load_scenario(_write(tmp_path, 's.yaml', data))


def test_a_key_given_twice_is_refused(tmp_path):
    text = yaml.safe_dump(warehouse_dict(), sort_keys=False) + 'goal:\n  object: [1, 1, 0]\n'
    with pytest.raises(ScenarioError, match="duplicate key 'goal'"):
        load_scenario(_write(tmp_path, 's.yaml', text))


def test_nested_aliases_are_bounded(tmp_path):
    # A "billion laughs" file (12 levels of 9 aliases: 9**12 strings if expanded),
    # under a field the reader checks.
    text = 'name: {a: &a ["x","x","x","x","x","x","x","x","x"]'
    for i in range(1, 13):
        prev, cur = chr(96 + i), chr(97 + i)
        text += f', {cur}: &{cur} [' + ','.join([f'*{prev}'] * 9) + ']'
    text += '}\n'
    t0 = time.monotonic()
    with pytest.raises(ScenarioError, match='invalid YAML.*more than 100 aliases'):
        load_scenario(_write(tmp_path, 'l.yaml', text))
    assert time.monotonic() - t0 < 2.0


def test_a_huge_integer_is_refused_in_one_short_line(tmp_path):
    data = warehouse_dict()
    data['object']['mass'] = int('9' * 400)
    with pytest.raises(ScenarioError, match='object.mass: number too large') as err:
        load_scenario(_write(tmp_path, 's.yaml', data))
    assert len(str(err.value)) < 300 and '\n' not in str(err.value)


def test_non_regular_and_oversized_files_are_refused(tmp_path):
    fifo = tmp_path / 'fifo.yaml'
    os.mkfifo(fifo)
    with pytest.raises(ScenarioError, match='not a regular file'):
        load_scenario(fifo)          # would block forever if read
    with pytest.raises(ScenarioError, match='not a regular file'):
        load_scenario('/dev/zero')   # would never end
    big = _write(tmp_path, 'big.yaml', 'name: ' + 'a' * 1_100_000)
    with pytest.raises(ScenarioError, match='larger than the limit'):
        load_scenario(big)


def test_too_many_obstacles_or_vertices_are_refused(tmp_path):
    data = warehouse_dict()
    data['workspace']['obstacles'] = [[[0.1 + 0.001 * i, 0.1], [0.1005 + 0.001 * i, 0.1],
                                       [0.1005 + 0.001 * i, 0.1005]] for i in range(2500)]
    with pytest.raises(ScenarioError, match='more than the limit'):
        load_scenario(_write(tmp_path, 's.yaml', data))
    data = warehouse_dict()
    n = 6000
    data['workspace']['boundary'] = [[5 + 4 * math.cos(2 * math.pi * k / n),
                                      5 + 4 * math.sin(2 * math.pi * k / n)] for k in range(n)]
    with pytest.raises(ScenarioError, match='vertices, more than the limit'):
        load_scenario(_write(tmp_path, 's.yaml', data))


def test_an_error_naming_a_file_with_a_newline_stays_one_line(tmp_path):
    path = _write(tmp_path, 'bad\nname.yaml', 'name: [1')
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    assert '\n' not in str(err.value) and 'bad\\nname.yaml' in str(err.value)


def test_an_unknown_scenario_name_lists_the_shipped_ones():
    from transport_common.resources import resolve_scenario
    with pytest.raises(ScenarioError, match=r'cannot read file: .*shipped: .*warehouse'):
        resolve_scenario('warehous')
    assert resolve_scenario('warehouse').name == 'warehouse.yaml'
