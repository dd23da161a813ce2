"""Occupancy maps as a workspace (transport_common.occupancy): conservative
polygons, map_server's modes and thresholds, MovingAI grids, bad maps in one
line, the shipped map checked and planned, and a map end to end."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import shapely
from PIL import Image
from shapely.geometry import Polygon, box

from scenario_fixtures import REPO
from transport_common.occupancy import (
    MapError,
    OccupancyMap,
    load_map,
    map_workspace,
    read_map_server,
)
from transport_common.scenario import ScenarioError, load_scenario

MAPS = REPO / 'config' / 'maps'


def _cells(grid: OccupancyMap):
    """The blocked cells as world boxes (origin yaw 0)."""
    x0, y0, _ = grid.origin
    res, rows = grid.resolution, grid.blocked.shape[0]
    return shapely.union_all([box(x0 + c * res, y0 + (rows - 1 - r) * res,
                                  x0 + (c + 1) * res, y0 + (rows - r) * res)
                              for r, c in zip(*np.nonzero(grid.blocked))])


def _random_grid(seed: int) -> OccupancyMap:
    rng = np.random.default_rng(seed)
    blocked = np.zeros((60, 80), bool)
    blocked[0, :] = blocked[-1, :] = blocked[:, 0] = blocked[:, -1] = True   # a walled hall
    for _ in range(12):
        r, c = rng.integers(2, 50), rng.integers(2, 70)
        blocked[r:r + rng.integers(1, 8), c:c + rng.integers(1, 8)] = True
    blocked |= rng.random(blocked.shape) < 0.01                              # speckle
    return OccupancyMap(blocked, 0.05, (1.0, -2.0, 0.0), 'random')


@pytest.mark.parametrize('seed', range(4))
def test_obstacles_cover_every_blocked_cell_and_grow_by_at_most_the_bound(seed):
    grid = _random_grid(seed)
    ws = map_workspace(grid)
    obstacles = shapely.union_all([Polygon(o) for o in ws.obstacles])
    cells = _cells(grid)
    assert obstacles.buffer(1e-9).covers(cells)                  # never shrink
    assert obstacles.difference(cells.buffer(ws.growth + 1e-9)).area < 1e-9   # grow <= bound
    assert all(Polygon(o).is_valid and not Polygon(o).interiors for o in ws.obstacles)
    # The hall inside the walls stays free (the ring of walls was cut, not filled).
    free = Polygon(ws.boundary).difference(obstacles)
    assert free.area > 0.8 * (78 * 58 * 0.05 ** 2) - cells.area


def _map_files(tmp_path, pixels, **meta):
    Image.fromarray(np.asarray(pixels, np.uint8)).save(tmp_path / 'm.pgm')
    fields = {'image': 'm.pgm', 'resolution': 0.1, 'origin': [0.0, 0.0, 0.0], 'negate': 0,
              'occupied_thresh': 0.65, 'free_thresh': 0.196, **meta}
    (tmp_path / 'm.yaml').write_text(json.dumps(fields))
    return tmp_path / 'm.yaml'


@pytest.mark.parametrize('mode,negate,pixels,blocked', [
    ('trinary', 0, [254, 0, 205], [False, True, True]),     # free, occupied, unknown
    ('scale', 0, [254, 0, 205], [False, True, True]),
    ('trinary', 1, [0, 254, 100], [False, True, True]),      # negated: black is free
    ('raw', 0, [0, 100, 255], [False, True, True]),          # per cent; > 100 unknown
])
def test_map_server_modes(tmp_path, mode, negate, pixels, blocked):
    path = _map_files(tmp_path, [pixels], mode=mode, negate=negate)
    assert read_map_server(path).blocked.tolist() == [blocked]


def test_a_rotated_origin_turns_the_map():
    grid = OccupancyMap(np.array([[True, False], [False, False]]), 1.0, (5.0, 0.0, np.pi / 2),
                        'turned')
    ws = map_workspace(grid)
    # The top-left cell [0, 1] x [1, 2] of the grid, turned by 90 deg about the origin.
    assert Polygon(ws.obstacles[0]).covers(box(3.0, 0.0, 4.0, 1.0))


def test_movingai_grids(tmp_path):
    path = tmp_path / 'g.map'
    path.write_text('type octile\nheight 3\nwidth 4\nmap\n@@@@\n@..T\n@.G.\n')
    ws = load_map(path, resolution=2.0)
    assert ws.cells == 7 and np.allclose(Polygon(ws.boundary).bounds, (0, 0, 8, 6))
    with pytest.raises(MapError, match='needs resolution'):
        load_map(path)


BAD = {
    'missing image': ({'image': 'nowhere.pgm'}, 'image', 'cannot read'),
    'resolution <= 0': ({'resolution': 0.0}, 'resolution', 'must be > 0'),
    'thresholds out of order': ({'free_thresh': 0.7, 'occupied_thresh': 0.6}, 'free_thresh',
                                'out of order'),
    'unknown mode': ({'mode': 'fancy'}, 'mode', 'trinary, scale or raw'),
    'origin': ({'origin': [0.0, 0.0]}, 'origin', 'expected [x, y, yaw]'),
}


@pytest.mark.parametrize('case', list(BAD))
def test_bad_maps_are_refused_in_one_line_naming_file_and_field(tmp_path, case):
    meta, field, words = BAD[case]
    path = _map_files(tmp_path, np.full((40, 40), 254), **meta)
    with pytest.raises(MapError) as err:
        load_map(path)
    assert str(err.value).startswith(f'{path}: {field}: ') and words in str(err.value)


def test_a_truncated_or_huge_image_is_refused(tmp_path):
    path = _map_files(tmp_path, np.full((40, 40), 254))
    data = (tmp_path / 'm.pgm').read_bytes()
    (tmp_path / 'm.pgm').write_bytes(data[:len(data) // 2])         # wrong size
    with pytest.raises(MapError, match='image: cannot read'):
        load_map(path)
    with open(tmp_path / 'm.pgm', 'wb') as f:                        # 100 MB
        f.truncate(100 * 1024 * 1024)
    with pytest.raises(MapError, match='more than the limit'):
        load_map(path)


def _scenario_on(tmp_path, map_name: str, start=(3.0, 1.8, 0.0)) -> str:
    text = (MAPS / 'warehouse_map.yaml').read_text()
    text = text.replace('map: warehouse_floor.yaml', f'map: {map_name}')
    text = text.replace('object: [3.0, 1.8, 0.0]', f'object: {list(start)}')
    path = tmp_path / 'scenario.yaml'
    path.write_text(text)
    return str(path)


def test_a_scenario_reads_its_map_relative_to_itself_and_refuses_bad_ones(tmp_path):
    for name in ('warehouse_floor.yaml', 'warehouse_floor.pgm'):
        (tmp_path / name).write_bytes((MAPS / name).read_bytes())
    s = load_scenario(_scenario_on(tmp_path, 'warehouse_floor.yaml'))
    assert s.workspace.map_info is not None and s.workspace.map_info.obstacles == 5
    # The start on a shelf: the scenario's own one-line error.
    with pytest.raises(ScenarioError, match='start'):
        load_scenario(_scenario_on(tmp_path, 'warehouse_floor.yaml', start=(7.0, 4.0, 0.0)))
    with pytest.raises(ScenarioError) as err:
        load_scenario(_scenario_on(tmp_path, 'missing.yaml'))
    assert 'missing.yaml' in str(err.value) and 'cannot read' in str(err.value)


def _run(*args):
    return subprocess.run([sys.executable, '-m', *args], capture_output=True, text=True,
                          cwd=REPO, timeout=600)


def test_the_shipped_map_checks_and_plans(tmp_path):
    """check and plan on the shipped map: its five obstacles, their growth,
    and a plan every cell of which is safe (bench/speed.py runs the whole
    system on it)."""
    r = _run('transport_common.cli', 'check', str(MAPS / 'warehouse_map.yaml'))
    assert r.returncode == 0, r.stderr
    assert '5 obstacles' in r.stdout and 'grown by at most 0.058 m' in r.stdout
    r = _run('transport_planner.cli', str(MAPS / 'warehouse_map.yaml'),
             '--out', str(tmp_path / 'plan.json'))
    assert r.returncode == 0, r.stderr
    plan = json.loads((tmp_path / 'plan.json').read_text())
    assert plan['status'] == 'found' and len(plan['cells']) >= 2


def _small_hall(tmp_path):
    """An 8 x 5 m hall as map_server writes it (10 cm pixels, walls round it,
    a 1 x 1.4 m box in its middle) and the warehouse team on it, from one
    side of the box to the other."""
    pixels = np.full((50, 80), 254, np.uint8)
    pixels[0, :] = pixels[-1, :] = pixels[:, 0] = pixels[:, -1] = 0
    pixels[18:32, 35:45] = 0
    _map_files(tmp_path, pixels, mode='trinary')
    text = (MAPS / 'warehouse_map.yaml').read_text()
    text = text.replace('map: warehouse_floor.yaml', 'map: m.yaml')
    text = text.replace('object: [3.0, 1.8, 0.0]', 'object: [1.8, 1.3, 0.0]')
    text = text.replace('object: [8.0, 10.3, 0.0]', 'object: [6.2, 3.7, 0.0]')
    path = tmp_path / 'hall.yaml'
    path.write_text(text)
    return path


def test_a_map_end_to_end(tmp_path):
    """The whole system on a map_server map: the walls of the simulator come
    from the same polygons as the planner's; the object reaches the goal
    untouched."""
    scenario = _small_hall(tmp_path)
    r = _run('transport_common.cli', 'check', str(scenario))
    assert r.returncode == 0, r.stderr
    assert '3 obstacles' in r.stdout, r.stdout
    out = tmp_path / 'run'
    r = _run('transport_system.run', str(scenario), '--out', str(out), '--quiet',
             '--no-video')
    assert r.returncode == 0, r.stderr
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['reached_goal'] and metrics['collisions'] == 0
    assert metrics['invariance_violations'] == 0
