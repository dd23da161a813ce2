"""Scenario data for tests: the shipped warehouse as a dict, and writers."""
from __future__ import annotations

import copy
import math
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = REPO / 'config' / 'scenarios'

# open_room planned by the decomposition alone: two cells, so one transition
# to test (the witness, which goes first, plans the open room in one cell).
TWO_CELLS = {'witness_attempts': 0}
TWO_CELLS_FLAGS = ('--witness-attempts', '0')


def warehouse_dict() -> dict:
    return yaml.safe_load((SCENARIOS / 'warehouse.yaml').read_text())


def variant(mutate) -> dict:
    """A deep copy of the warehouse scenario changed by ``mutate(data)``."""
    data = copy.deepcopy(warehouse_dict())
    mutate(data)
    return data


def write(tmp_path: Path, data, name: str = 'scenario.yaml') -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return path


def set_field(path, value):
    """A mutation setting the field at ``path`` (keys and indices) to ``value``."""
    def mutate(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return mutate


BOWTIE = [[0, 0], [1, 1], [1, 0], [0, 1]]

# Invalid scenarios, each a mutation of the warehouse:
# (case id, mutation, expected field in the message, expected words in the message)
BAD_CASES = [
    ('missing-field', lambda d: d['object'].pop('mass'), 'object.mass', 'missing'),
    ('mistyped-field', set_field(['object', 'mass'], 'heavy'), 'object.mass', 'expected a number'),
    ('nan', set_field(['start', 'object'], [math.nan, 2.0, 1.57]), 'start.object[0]', 'finite'),
    ('infinite', set_field(['object', 'inertia'], math.inf), 'object.inertia', 'finite'),
    ('negative-mass', set_field(['robots', 0, 'base', 'mass'], -1.0), 'robots[0].base.mass',
     'positive'),
    ('self-intersecting', set_field(['object', 'shape'], BOWTIE), 'object.shape',
     'self-intersecting'),
    ('degenerate-collinear', set_field(['robots', 1, 'base', 'shape'], [[0, 0], [1, 0], [2, 0]]),
     'robots[1].base.shape', 'degenerate'),
    ('degenerate-two-vertices', set_field(['object', 'shape'], [[0, 0], [1, 0]]), 'object.shape',
     'at least 3'),
    ('closed-polygon', set_field(['workspace', 'boundary'], [[0, 0], [7, 0], [7, 9.6], [0, 0]]),
     'workspace.boundary', 'closed'),
    ('one-robot', lambda d: (d['robots'].pop(), d['start']['joints'].pop()), 'robots',
     'at least 2 robots'),
    ('start-joint-count', set_field(['start', 'joints'], [[0.0, 0.0], [0.0]]), 'start.joints[0]',
     '1 joints'),
    ('start-joint-lists', set_field(['start', 'joints'], [[0.0]]), 'start.joints', 'one list per'),
    ('arm-joint-count', lambda d: d['robots'][0]['arm']['joints'].append(
        {'type': 'revolute', 'limits': [-1, 1]}), 'robots[0].arm.joints', 'need 1 joints'),
    ('one-link', lambda d: (d['robots'][0]['arm']['links'].pop(),
                            d['robots'][0]['arm']['joints'].pop()),
     'robots[0].arm.links', 'at least 2 links'),
    ('start-outside-limits', set_field(['start', 'joints'], [[0.0], [2.5]]), 'start.joints[1][0]',
     'outside the joint limits'),
    ('unknown-joint-type', set_field(['robots', 1, 'arm', 'joints', 0, 'type'], 'ball'),
     'robots[1].arm.joints[0].type', 'unknown joint type'),
    ('inverted-limits', set_field(['robots', 0, 'arm', 'joints', 0, 'limits'], [1.0, -1.0]),
     'robots[0].arm.joints[0].limits', 'lower < upper'),
    ('start-in-obstacle', set_field(['start', 'object'], [3.4, 3.0, 1.57]), 'start',
     'meets workspace.obstacles[0]'),
    ('start-outside-boundary', set_field(['start', 'object'], [0.9, 1.0, 1.57]), 'start',
     'workspace'),
    ('goal-in-obstacle', set_field(['goal', 'object'], [3.0, 3.0, 0.0]), 'goal.object',
     'meets workspace.obstacles[0]'),
    ('goal-outside-boundary', set_field(['goal', 'object'], [8.0, 8.0, 0.0]), 'goal.object',
     'workspace.boundary'),
    ('start-self-collision', set_field(['start', 'object'], [1.2, 2.0, 0.0]), 'start', 'workspace'),
    ('unknown-field', set_field(['object', 'colour'], 'red'), 'object.colour', 'unknown field'),
    ('not-a-list', set_field(['workspace', 'obstacles'], 'none'), 'workspace.obstacles',
     'expected a list'),
]
