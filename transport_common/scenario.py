"""The scenario model: loading and validating the scenario format.

The format is the public contract of ``docs/scenario-format.md`` (see the
docs/scenario-format.md, "Scenario format"). Everything here is SI: metres, radians, kilograms,
world frame z up, yaw counter-clockwise (REP 103).

Invalid input raises :class:`ScenarioError`, whose one-line message names the
file, the field (a dotted path such as ``robots[1].arm.joints[0].type``) and
the offending value. Callers print it and exit with code 2; no traceback.
"""
from __future__ import annotations

import math
import os
import reprlib
import stat
from dataclasses import replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import shapely
import yaml
from shapely.geometry import LinearRing, Polygon

from transport_common.footprint import configuration_problems, object_pose_problems
from transport_common.model import (  # noqa: F401  (the model, as every caller imports it)
    Arm,
    Body,
    Configuration,
    Joint,
    Link,
    MapInfo,
    Robot,
    Scenario,
    Workspace,
)

JOINT_TYPES = ('revolute', 'prismatic')
_MIN_POLYGON_AREA = 1e-9  # m^2; below this a polygon is degenerate
# Bounded work on any input: a scenario file is small, its YAML plain.
MAX_FILE_BYTES = int(os.environ.get('COOP_TRANSPORT_MAX_SCENARIO_BYTES', 1_000_000))
MAX_ALIASES = 100          # YAML aliases (*name) in one file
MAX_VERTICES = 20_000      # polygon vertices in one scenario, all polygons together
MAX_POLYGON_VERTICES = 5_000
MAX_OBSTACLES = 2_000


class ScenarioError(ValueError):
    """A scenario file that does not follow the format.

    ``str(error)`` is one line: ``FILE: FIELD: PROBLEM (value: VALUE)``.
    """

    def __init__(self, source: str, field: str, problem: str, value: Any = None):
        self.source = source
        self.field = field
        self.problem = problem
        self.value = value
        where = _one_line(source)
        text = f'{where}: {field}: {problem}' if field else f'{where}: {problem}'
        if value is not None:
            shown = _SHORT.repr(value)    # bounded work whatever the value's size
            if len(shown) > 120:
                shown = shown[:117] + '...'
            text += f' (value: {shown})'
        super().__init__(text)


def _one_line(text: str) -> str:
    """``text`` with control characters escaped: an error stays one line."""
    return ''.join(c if c.isprintable() else repr(c)[1:-1] for c in text)


_SHORT = reprlib.Repr()
_SHORT.maxlist = _SHORT.maxtuple = _SHORT.maxdict = 6
_SHORT.maxlevel = 3
_SHORT.maxstring = _SHORT.maxother = 60
_SHORT.maxlong = 40


class _BoundedLoader(yaml.SafeLoader):
    """PyYAML's safe loader that refuses what makes small files expensive or
    ambiguous: more than MAX_ALIASES aliases (a "billion laughs" file), and
    a key given twice in one mapping (the last would silently win)."""

    def __init__(self, stream):
        super().__init__(stream)
        self.aliases = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.events.AliasEvent):
            self.aliases += 1
            if self.aliases > MAX_ALIASES:
                raise yaml.YAMLError(f'more than {MAX_ALIASES} aliases')
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if isinstance(key, (str, int, float, bool)) and key in seen:
                mark = key_node.start_mark
                raise yaml.YAMLError(f'duplicate key {_SHORT.repr(key)} at line '
                                     f'{mark.line + 1}, column {mark.column + 1}')
            if isinstance(key, (str, int, float, bool)):
                seen.add(key)
        return super().construct_mapping(node, deep)


class _Reader:
    """Typed access to the parsed YAML that reports errors with field paths."""

    def __init__(self, source: str):
        self.source = source
        self.vertices = 0

    def fail(self, field: str, problem: str, value: Any = None):
        raise ScenarioError(self.source, field, problem, value)

    def mapping(self, node: Any, field: str, required: Sequence[str],
                optional: Sequence[str] = ()) -> dict:
        if not isinstance(node, dict):
            self.fail(field or '(top level)', 'expected a mapping', node)
        for key in node:
            if key not in required and key not in optional:
                self.fail(_join(field, str(key)), 'unknown field (allowed: '
                          + ', '.join(list(required) + list(optional)) + ')')
        for key in required:
            if key not in node:
                self.fail(_join(field, key), 'missing required field')
        return node

    def sequence(self, node: Any, field: str, min_len: int = 0) -> list:
        if not isinstance(node, list):
            self.fail(field, 'expected a list', node)
        if len(node) < min_len:
            self.fail(field, f'expected at least {min_len} entries, got {len(node)}', node)
        return node

    def number(self, node: Any, field: str, positive: bool = False,
               non_negative: bool = False) -> float:
        if isinstance(node, bool) or not isinstance(node, (int, float)):
            self.fail(field, 'expected a number', node)
        try:
            value = float(node)
        except OverflowError:   # an integer of hundreds of digits
            self.fail(field, 'number too large', node)
        if not math.isfinite(value):
            self.fail(field, 'must be a finite number', node)
        if positive and value <= 0.0:
            self.fail(field, 'must be positive', node)
        if non_negative and value < 0.0:
            self.fail(field, 'must not be negative', node)
        return value

    def pose(self, node: Any, field: str) -> tuple[float, float, float]:
        """[x, y, theta]."""
        x, y, theta = self.vector(node, field, 3)
        return x, y, theta

    def vector(self, node: Any, field: str, length: int) -> tuple[float, ...]:
        items = self.sequence(node, field)
        if len(items) != length:
            self.fail(field, f'expected {length} numbers, got {len(items)}', node)
        return tuple(self.number(v, f'{field}[{i}]') for i, v in enumerate(items))

    def polygon(self, node: Any, field: str) -> np.ndarray:
        items = self.sequence(node, field, min_len=3)
        if len(items) > MAX_POLYGON_VERTICES:
            self.fail(field, f'{len(items)} vertices, more than the limit of '
                      f'{MAX_POLYGON_VERTICES}')
        self.vertices += len(items)
        if self.vertices > MAX_VERTICES:
            self.fail(field, f'more than {MAX_VERTICES} polygon vertices in the scenario')
        pts = np.array([self.vector(v, f'{field}[{i}]', 2) for i, v in enumerate(items)])
        # Absolute tolerance: map coordinates (UTM, 1e5-1e6 m) are fine.
        if np.allclose(pts[0], pts[-1], rtol=0.0, atol=1e-9):
            self.fail(field, 'polygon is closed: the first vertex must not be repeated at the end',
                      node)
        steps = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1)
        if np.any(steps < 1e-12):
            self.fail(field, 'degenerate polygon: two consecutive vertices coincide', node)
        if np.linalg.matrix_rank(pts - pts.mean(axis=0), tol=1e-9) < 2:
            self.fail(field, 'degenerate polygon: all vertices on one line', node)
        ring = LinearRing(pts)
        if not ring.is_simple:
            self.fail(field, 'self-intersecting polygon', node)
        if Polygon(pts).area < _MIN_POLYGON_AREA:
            self.fail(field, 'degenerate polygon: zero area', node)
        return pts


FieldReader = _Reader   # the reader other modules of the format use (transport_common.fleet)


def _join(field: str, key: str) -> str:
    return f'{field}.{key}' if field else key


# ---------------------------------------------------------------------------
# Loading


def load_scenario(path: str | Path) -> Scenario:
    """Load, validate and return the scenario in ``path``.

    Raises :class:`ScenarioError` for any problem, including an unreadable
    file or invalid YAML."""
    data, source = read_document(path)
    return scenario_from_dict(data, source)


def read_document(path: str | Path) -> tuple[Any, str]:
    """The parsed YAML of the scenario file ``path`` (bounded work: a regular
    file of at most MAX_FILE_BYTES, at most MAX_ALIASES aliases) and the
    source name errors give; ScenarioError when it cannot be read or parsed."""
    path = Path(path)
    source = str(path)
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):   # a FIFO would block, a device never end
            raise ScenarioError(source, '', 'not a regular file')
        if info.st_size > MAX_FILE_BYTES:
            raise ScenarioError(source, '', f'file of {info.st_size} bytes is larger than the '
                                f'limit of {MAX_FILE_BYTES} (raise it with the environment '
                                'variable COOP_TRANSPORT_MAX_SCENARIO_BYTES)')
        with open(path, 'rb') as f:
            text = f.read(MAX_FILE_BYTES + 1).decode('utf-8')
    except OSError as exc:
        raise ScenarioError(source, '', f'cannot read file: {exc.strerror}') from None
    except UnicodeDecodeError:
        raise ScenarioError(source, '', 'file is not UTF-8 text') from None
    return parse_document(text, source), source


def parse_scenario(text: str, source: str = '<string>') -> Scenario:
    """Parse and validate scenario YAML ``text`` (``source`` names it in errors)."""
    return scenario_from_dict(parse_document(text, source), source)


def parse_document(text: str, source: str = '<string>') -> Any:
    """YAML ``text`` parsed with the bounded loader; ScenarioError if invalid."""
    if len(text) > MAX_FILE_BYTES:
        raise ScenarioError(source, '', f'more than {MAX_FILE_BYTES} characters')
    try:
        return yaml.load(text, Loader=_BoundedLoader)  # noqa: S506 (a SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark else ''
        problem = getattr(exc, 'problem', None) or str(exc) or 'syntax error'
        raise ScenarioError(source, '', f'invalid YAML{where}: {problem}') from None


TEAM_FIELDS = ('object', 'robots', 'start', 'goal')


def scenario_from_dict(data: Any, source: str = '<dict>') -> Scenario:
    """Validate already-parsed scenario data (a dict as YAML gives it)."""
    rd = FieldReader(source)
    if isinstance(data, dict) and 'teams' in data:
        n = len(data['teams']) if isinstance(data['teams'], list) else '?'
        rd.fail('teams', f'a fleet of {n} teams: ./transport check validates it '
                '(docs/scenario-format.md, "Fleets"); planning, running and the nodes '
                'take one team, the scenario of one entry of teams with the workspace')
    top = rd.mapping(data, '', ['name', 'workspace', *TEAM_FIELDS])
    name = read_name(rd, top['name'], 'name')
    workspace = _read_workspace(rd, top['workspace'])
    return read_team(rd, top, '', name, workspace)


def read_name(rd: 'FieldReader', node: Any, field: str) -> str:
    if not isinstance(node, str) or not node.strip():
        rd.fail(field, 'expected a non-empty string', node)
    return node


def read_workspace(rd: 'FieldReader', node: Any) -> Workspace:
    """The ``workspace`` field (a boundary and obstacles, or a map)."""
    return _read_workspace(rd, node)


def read_team(rd: 'FieldReader', top: dict, prefix: str, name: str,
              workspace: Workspace) -> Scenario:
    """One team (``object``, ``robots``, ``start``, ``goal`` of the mapping
    ``top``, whose fields are named ``prefix`` + field in errors) on
    ``workspace``, validated: its start and goal free."""
    obj = _read_body(rd, top['object'], f'{prefix}object', shape_key='shape')
    robots_node = rd.sequence(top['robots'], f'{prefix}robots')
    if len(robots_node) < 2:
        rd.fail(f'{prefix}robots', f'at least 2 robots are required, got {len(robots_node)}')
    robots = tuple(_read_robot(rd, r, f'{prefix}robots[{i}]') for i, r in enumerate(robots_node))

    start = rd.mapping(top['start'], f'{prefix}start', ['object', 'joints'])
    start_object = rd.pose(start['object'], f'{prefix}start.object')
    joints_node = rd.sequence(start['joints'], f'{prefix}start.joints')
    if len(joints_node) != len(robots):
        rd.fail(f'{prefix}start.joints', f'expected one list per robot ({len(robots)}), '
                f'got {len(joints_node)}', joints_node)
    start_joints = []
    for k, (robot, qk) in enumerate(zip(robots, joints_node)):
        field = f'{prefix}start.joints[{k}]'
        if not isinstance(qk, list) or len(qk) != robot.n_joints:
            got = f'{len(qk)} values' if isinstance(qk, list) else 'no list'
            rd.fail(field, f'robot_{k} has {robot.n_joints} joints, got {got}', qk)
        values = rd.vector(qk, field, robot.n_joints)
        for j, (v, joint) in enumerate(zip(values, robot.arm.joints)):
            lo, hi = joint.limits
            if not lo <= v <= hi:
                rd.fail(f'{field}[{j}]', f'outside the joint limits [{lo}, {hi}] of '
                        f'{prefix}robots[{k}].arm.joints[{j}]', v)
        start_joints.append(values)

    goal = rd.mapping(top['goal'], f'{prefix}goal', ['object'])
    goal_object = rd.pose(goal['object'], f'{prefix}goal.object')

    scenario = Scenario(name=name, source=rd.source, workspace=workspace, object=obj,
                        robots=robots, start_object=start_object,
                        start_joints=tuple(start_joints), goal_object=goal_object)
    _check_start_and_goal(rd, scenario, prefix)
    return scenario


def _read_map(rd: _Reader, node: dict) -> tuple[Any, list, MapInfo]:
    """``workspace: {map: FILE[, resolution: M]}``: the map's polygons
    (transport_common.occupancy), FILE relative to the scenario file."""
    from transport_common.occupancy import MapError, load_map
    ws = rd.mapping(node, 'workspace', ['map'], ['resolution'])
    name = ws['map']
    if not isinstance(name, str) or not name:
        rd.fail('workspace.map', 'expected a file name', name)
    path = Path(name).expanduser()
    if not path.is_absolute() and rd.source not in ('<string>', '<dict>'):
        path = Path(rd.source).parent / path
    resolution = None
    if 'resolution' in ws:
        resolution = rd.number(ws['resolution'], 'workspace.resolution', positive=True)
    try:
        m = load_map(path, resolution)
    except MapError as exc:
        raise ScenarioError(exc.file, exc.field, exc.problem) from None
    info = MapInfo(source=str(path), cells=m.cells, obstacles=len(m.obstacles),
                   growth=m.growth)
    return m.boundary.tolist(), [o.tolist() for o in m.obstacles], info


def scenario_on_map(scenario: Scenario, boundary, obstacles, info: MapInfo,
                    source: str) -> Scenario:
    """``scenario`` with the workspace of a map received at run time (the
    planner's and simulator's ``map_topic``: transport_common.occupancy),
    the start and goal checked on it; ScenarioError names ``source`` (the
    topic) when the map is unusable or they are not free on it."""
    rd = _Reader(source)
    workspace = _workspace(rd, rd.polygon(np.asarray(boundary).tolist(), 'map (boundary)'),
                           [np.asarray(o).tolist() for o in obstacles], info)
    out = replace(scenario, workspace=workspace)
    _check_start_and_goal(rd, out)
    return out


def _read_workspace(rd: _Reader, node: Any) -> Workspace:
    map_info = None
    if isinstance(node, dict) and 'map' in node:
        boundary_node, obstacles_node, map_info = _read_map(rd, node)
        boundary = rd.polygon(boundary_node, 'workspace.map (boundary)')
        return _workspace(rd, boundary, obstacles_node, map_info)
    ws = rd.mapping(node, 'workspace', ['boundary'], ['obstacles'])
    boundary = rd.polygon(ws['boundary'], 'workspace.boundary')
    return _workspace(rd, boundary, ws.get('obstacles'), None)


def _workspace(rd: _Reader, boundary: np.ndarray, obstacles_node: Any,
               map_info: MapInfo | None) -> Workspace:
    if obstacles_node is None:    # absent or empty (`obstacles:`): none
        obstacles_node = []
    rd.sequence(obstacles_node, 'workspace.obstacles')   # 0, false or '' are not lists
    if len(obstacles_node) > MAX_OBSTACLES:
        rd.fail('workspace.obstacles', f'{len(obstacles_node)} obstacles, more than the limit '
                f'of {MAX_OBSTACLES}')
    field = 'workspace.obstacles' if map_info is None else 'workspace.map (obstacles)'
    obstacles = tuple(rd.polygon(o, f'{field}[{i}]') for i, o in enumerate(obstacles_node))
    free = Polygon(boundary)
    if obstacles:
        free = free.difference(shapely.union_all([Polygon(o) for o in obstacles]))
    if free.is_empty or free.area < _MIN_POLYGON_AREA:
        rd.fail('workspace', 'the obstacles cover the whole boundary: no free workspace')
    return Workspace(boundary=boundary, obstacles=obstacles, free=free, map_info=map_info)


def _read_body(rd: _Reader, node: Any, field: str, shape_key: str) -> Body:
    body = rd.mapping(node, field, [shape_key, 'mass', 'inertia'])
    return Body(shape=rd.polygon(body[shape_key], f'{field}.{shape_key}'),
                mass=rd.number(body['mass'], f'{field}.mass', positive=True),
                inertia=rd.number(body['inertia'], f'{field}.inertia', positive=True))


def _read_robot(rd: _Reader, node: Any, field: str) -> Robot:
    robot = rd.mapping(node, field, ['grasp', 'base', 'arm'])
    grasp = rd.pose(robot['grasp'], f'{field}.grasp')
    base = _read_body(rd, robot['base'], f'{field}.base', shape_key='shape')
    arm_node = rd.mapping(robot['arm'], f'{field}.arm', ['mount', 'links', 'joints'])
    mount = rd.pose(arm_node['mount'], f'{field}.arm.mount')
    links_node = rd.sequence(arm_node['links'], f'{field}.arm.links')
    if len(links_node) < 2:
        rd.fail(f'{field}.arm.links', f'an arm needs at least 2 links, got {len(links_node)}')
    links = []
    for i, ln in enumerate(links_node):
        lf = f'{field}.arm.links[{i}]'
        link = rd.mapping(ln, lf, ['length', 'shape', 'mass', 'inertia'])
        links.append(Link(length=rd.number(link['length'], f'{lf}.length', non_negative=True),
                          shape=rd.polygon(link['shape'], f'{lf}.shape'),
                          mass=rd.number(link['mass'], f'{lf}.mass', positive=True),
                          inertia=rd.number(link['inertia'], f'{lf}.inertia', positive=True)))
    joints_node = rd.sequence(arm_node['joints'], f'{field}.arm.joints')
    if len(joints_node) != len(links) - 1:
        rd.fail(f'{field}.arm.joints', f'{len(links)} links need {len(links) - 1} joints, '
                f'got {len(joints_node)}')
    joints = []
    for i, jn in enumerate(joints_node):
        jf = f'{field}.arm.joints[{i}]'
        joint = rd.mapping(jn, jf, ['type', 'limits'])
        if joint['type'] not in JOINT_TYPES:
            rd.fail(f'{jf}.type', 'unknown joint type (expected revolute or prismatic)',
                    joint['type'])
        lo, hi = rd.vector(joint['limits'], f'{jf}.limits', 2)
        if not lo < hi:
            rd.fail(f'{jf}.limits', 'expected [lower, upper] with lower < upper', [lo, hi])
        joints.append(Joint(type=joint['type'], limits=(lo, hi)))
    return Robot(grasp=grasp, base=base,
                 arm=Arm(mount=mount, links=tuple(links), joints=tuple(joints)))


def _check_start_and_goal(rd: _Reader, scenario: Scenario, prefix: str = '') -> None:
    start = Configuration(*scenario.start_object, joints=scenario.start_joints)
    problems = configuration_problems(scenario, start)
    if problems:
        rd.fail(f'{prefix}start', 'start configuration is not free: ' + problems[0],
                list(scenario.start_object))
    problems = object_pose_problems(scenario, scenario.goal_object)
    if problems:
        rd.fail(f'{prefix}goal.object', 'goal pose is not free: ' + problems[0],
                list(scenario.goal_object))
