"""Occupancy-grid maps as a scenario's workspace: map_server maps (YAML +
PGM/PNG/BMP, as Nav2's map_server and SLAM tools write them) and MovingAI
benchmark ``.map`` grids, turned into the scenario model's polygons.

The polygons are conservative: every occupied or unknown cell lies inside an
obstacle (obstacles may grow, never shrink). They are made in three steps
(docs/scenario-format.md, "Workspace from a map"):

1. the union of the occupied and unknown cells (row runs of cells as boxes);
2. grown by ``GROW`` cells (a mitre offset: squares stay squares) and then
   simplified by Douglas-Peucker with a tolerance of ``SIMPLIFY`` cells
   (< ``GROW``), which moves no boundary point by more than the tolerance:
   the cells, ``GROW`` inside the grown boundary, stay inside. A wall drawn
   as a staircase of cells becomes a few straight edges. Growth: at most
   ``GROW * sqrt(2) + SIMPLIFY`` cells anywhere;
3. obstacles with free space inside (a ring of walls round a hall) are cut
   into pieces without holes, as the scenario format wants simple polygons.

The workspace's boundary is the map's extent. Units: m; the map frame is the
world frame of the scenario (REP 105 ``map``).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
import shapely.affinity
import shapely.ops
import yaml
from shapely.geometry import LineString, Polygon, box

GROW = 0.5          # cells: the mitre offset of step 2
SIMPLIFY = 0.45     # cells: the Douglas-Peucker tolerance of step 2 (< GROW)
MAX_MAP_BYTES = 32 * 1024 * 1024   # a map image or grid file larger than this is refused
MAX_CELLS = 25_000_000             # cells of one map (5000 x 5000)


class MapError(ValueError):
    """A map that cannot be used: ``file``, ``field`` and the problem."""

    def __init__(self, file: str, field: str, problem: str):
        self.file, self.field, self.problem = file, field, problem
        super().__init__(f'{file}: {field}: {problem}' if field else f'{file}: {problem}')


@dataclass(frozen=True)
class OccupancyMap:
    """``blocked`` (rows, cols) bool, row 0 at the top of the image (the
    largest y): occupied or unknown cells. ``resolution``: m per cell;
    ``origin``: (x, y, yaw) of the lower-left corner of the grid in the map
    frame (map_server's convention)."""

    blocked: np.ndarray
    resolution: float
    origin: tuple[float, float, float]
    source: str


@dataclass(frozen=True)
class MapWorkspace:
    """The polygons of a map: ``boundary`` (k, 2) and ``obstacles`` ((k, 2)
    arrays, simple polygons), world frame, m; ``growth``: the bound on how
    far any obstacle reaches beyond the cells it covers, m."""

    boundary: np.ndarray
    obstacles: tuple[np.ndarray, ...]
    growth: float
    cells: int           # occupied or unknown cells
    source: str


def _size_checked(path: Path, file: str, field: str) -> None:
    try:
        info = os.stat(path)
    except OSError as exc:
        raise MapError(file, field, f'cannot read {str(path)!r}: {exc.strerror}') from None
    if info.st_size > MAX_MAP_BYTES:
        raise MapError(file, field, f'{str(path)!r} has {info.st_size} bytes, more than the '
                                    f'limit of {MAX_MAP_BYTES}')


def read_map_server(path: str | Path) -> OccupancyMap:
    """A map_server map YAML (``image``, ``resolution``, ``origin``,
    ``negate``, ``occupied_thresh``, ``free_thresh``, ``mode``), its image
    relative to it. Unknown cells count as blocked."""
    path = Path(path)
    file = str(path)
    _size_checked(path, file, '')
    try:
        meta = yaml.safe_load(path.read_text(encoding='utf-8'))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise MapError(file, '', f'not a map YAML: {exc}') from None
    if not isinstance(meta, dict):
        raise MapError(file, '', 'not a map YAML (expected a mapping)')
    for key in ('image', 'resolution', 'origin'):
        if key not in meta:
            raise MapError(file, key, 'missing')
    resolution = _number(meta['resolution'], file, 'resolution')
    if not resolution > 0.0:
        raise MapError(file, 'resolution', f'must be > 0 m per cell, got {resolution}')
    origin = meta['origin']
    if not isinstance(origin, list) or len(origin) != 3:
        raise MapError(file, 'origin', f'expected [x, y, yaw], got {origin!r}')
    origin_t = tuple(_number(v, file, f'origin[{i}]') for i, v in enumerate(origin))
    negate = meta.get('negate', 0)
    if negate not in (0, 1, True, False):
        raise MapError(file, 'negate', f'expected 0 or 1, got {negate!r}')
    occupied = _number(meta.get('occupied_thresh', 0.65), file, 'occupied_thresh')
    free = _number(meta.get('free_thresh', 0.196), file, 'free_thresh')
    if not 0.0 <= free <= occupied <= 1.0:
        raise MapError(file, 'free_thresh', f'thresholds out of order: need 0 <= free_thresh '
                                            f'({free}) <= occupied_thresh ({occupied}) <= 1')
    mode = meta.get('mode', 'trinary')
    if mode not in ('trinary', 'scale', 'raw'):
        raise MapError(file, 'mode', f'expected trinary, scale or raw, got {mode!r}')
    if not isinstance(meta['image'], str) or not meta['image']:
        raise MapError(file, 'image', f'expected a file name, got {meta["image"]!r}')
    image = path.parent / meta['image']
    pixels = _read_image(image, file)
    if mode == 'raw':
        # The pixel is the occupancy in per cent (above 100: unknown, so blocked too).
        blocked = ~(pixels.astype(float) < free * 100.0)
    else:
        occ = pixels / 255.0 if negate else (255.0 - pixels) / 255.0
        blocked = ~(occ < free)   # occupied (> occupied_thresh) and unknown alike
    return OccupancyMap(blocked, float(resolution), origin_t, file)  # type: ignore[arg-type]


def _number(value, file: str, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value):
        raise MapError(file, field, f'expected a finite number, got {value!r}')
    return float(value)


def _read_image(image: Path, file: str) -> np.ndarray:
    """The image's grey levels (rows, cols) uint8 (colour is averaged, alpha ignored)."""
    from PIL import Image
    _size_checked(image, file, 'image')
    try:
        with Image.open(image) as im:
            if im.width * im.height > MAX_CELLS:
                raise MapError(file, 'image', f'{im.width} x {im.height} pixels, more than '
                                              f'the limit of {MAX_CELLS}')
            im.load()
            grey = im.convert('L') if im.mode not in ('L', 'I', 'I;16') else im
            pixels = np.asarray(grey)
    except MapError:
        raise
    except (OSError, ValueError, Image.DecompressionBombError) as exc:
        raise MapError(file, 'image', f'cannot read {str(image)!r}: {exc}') from None
    if pixels.ndim != 2 or pixels.size == 0:
        raise MapError(file, 'image', f'{str(image)!r} holds no grid of pixels')
    return np.clip(pixels, 0, 255).astype(np.uint8) if pixels.dtype != np.uint8 else pixels


def read_movingai(path: str | Path, resolution: float) -> OccupancyMap:
    """A MovingAI benchmark grid (``type``, ``height``, ``width``, ``map``,
    then the rows; ``.``, ``G`` and ``S`` passable, anything else blocked),
    ``resolution`` m per cell, the lower-left corner at the origin."""
    path = Path(path)
    file = str(path)
    if not resolution > 0.0:
        raise MapError(file, 'resolution', f'must be > 0 m per cell, got {resolution}')
    _size_checked(path, file, '')
    try:
        lines = path.read_text(encoding='ascii').splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise MapError(file, '', f'not a MovingAI map: {exc}') from None
    header: dict[str, str] = {}
    row = 0
    for row, line in enumerate(lines):
        if line.strip() == 'map':
            break
        key, _, value = line.partition(' ')
        header[key] = value.strip()
    else:
        raise MapError(file, '', 'not a MovingAI map (no "map" line)')
    try:
        height, width = int(header['height']), int(header['width'])
    except (KeyError, ValueError):
        raise MapError(file, 'height', 'the header needs integer height and width') from None
    grid = lines[row + 1:row + 1 + height]
    if len(grid) != height or any(len(r) < width for r in grid) or height * width == 0:
        raise MapError(file, 'map', f'expected {height} rows of {width} cells')
    if height * width > MAX_CELLS:
        raise MapError(file, 'map', f'{width} x {height} cells, more than {MAX_CELLS}')
    chars = np.array([list(r[:width]) for r in grid])
    blocked = ~np.isin(chars, ['.', 'G', 'S'])
    return OccupancyMap(blocked, float(resolution), (0.0, 0.0, 0.0), file)


# nav_msgs/OccupancyGrid values: -1 unknown, 0..100 the occupancy in per cent.
# A cell is free below map_server's default free_thresh (0.196), as read_map_server
# counts an image's pixels; unknown and anything above is blocked.
GRID_FREE_BELOW = 19.6


def occupancy_from_grid(values, width: int, height: int, resolution: float,
                        origin: tuple[float, float, float], source: str) -> OccupancyMap:
    """A ``nav_msgs/OccupancyGrid``'s cells (``values`` row-major from the
    cell at ``origin``, i.e. the lowest y first, as the message orders them),
    ``resolution`` m per cell, ``origin`` (x, y, yaw) of that cell's corner.
    MapError names ``source`` (the topic) and the field that does not fit."""
    if not (math.isfinite(resolution) and resolution > 0.0):
        raise MapError(source, 'info.resolution', f'must be > 0 m per cell, got {resolution}')
    if not all(math.isfinite(v) for v in origin):
        raise MapError(source, 'info.origin', f'not finite: {origin}')
    if width <= 0 or height <= 0 or width * height > MAX_CELLS:
        raise MapError(source, 'info.width', f'{width} x {height} cells: need 1 to '
                                             f'{MAX_CELLS} cells')
    data = np.asarray(values, dtype=np.int16)
    if data.size != width * height:
        raise MapError(source, 'data', f'{data.size} values for {width} x {height} cells')
    occupancy = data.reshape(height, width)[::-1]   # row 0 at the top, as read_map_server's
    blocked = ~((occupancy >= 0) & (occupancy < GRID_FREE_BELOW))
    return OccupancyMap(blocked, float(resolution), origin, source)


def _cell_union(blocked: np.ndarray):
    """The union of the blocked cells in grid units (x right, y up, the
    lower-left corner of the grid at 0): row runs as boxes."""
    rows = blocked.shape[0]
    boxes = []
    for r in range(rows):
        line = np.concatenate([[False], blocked[r], [False]])
        edges = np.flatnonzero(np.diff(line.astype(np.int8)))
        y0 = rows - 1 - r
        boxes += [box(a, y0, b, y0 + 1) for a, b in zip(edges[::2], edges[1::2])]
    return shapely.union_all(boxes) if boxes else Polygon()


def _polygons(geometry) -> list[Polygon]:
    if geometry.is_empty:
        return []
    if isinstance(geometry, Polygon):
        return [geometry]
    return [g for g in getattr(geometry, 'geoms', []) if isinstance(g, Polygon) and
            not g.is_empty]


def _without_holes(poly: Polygon) -> list[Polygon]:
    """``poly`` cut into pieces without holes: a horizontal cut through each
    hole opens it (each cut leaves fewer holes in every piece)."""
    pending, out = [poly], []
    while pending:
        p = pending.pop()
        if not p.interiors:
            out.append(p)
            continue
        y = Polygon(p.interiors[0]).representative_point().y
        minx, _, maxx, _ = p.bounds
        pieces = shapely.ops.split(p, LineString([(minx - 1.0, y), (maxx + 1.0, y)]))
        pending += [q for q in _polygons(pieces) if q.area > 1e-12]
    return out


def map_workspace(grid: OccupancyMap) -> MapWorkspace:
    """The conservative polygons of ``grid`` (module docstring)."""
    cells = _cell_union(grid.blocked)
    grown = cells.buffer(GROW, join_style='mitre', mitre_limit=2.0)
    simple = grown.simplify(SIMPLIFY, preserve_topology=True)
    if not simple.covers(cells):   # not expected (SIMPLIFY < GROW); never give cells away
        simple = grown
    rows, cols = grid.blocked.shape
    extent = box(0.0, 0.0, cols, rows)
    pieces = [q for p in _polygons(simple.intersection(extent)) for q in _without_holes(p)]
    x0, y0, yaw = grid.origin
    res = grid.resolution

    def to_world(geometry):
        g = shapely.affinity.scale(geometry, res, res, origin=(0.0, 0.0))
        g = shapely.affinity.rotate(g, yaw, origin=(0.0, 0.0), use_radians=True)
        return shapely.affinity.translate(g, x0, y0)

    def ring(p: Polygon) -> np.ndarray:
        p = shapely.geometry.polygon.orient(p.simplify(0.0), 1.0)
        return np.asarray(p.exterior.coords)[:-1]

    obstacles = tuple(ring(to_world(p)) for p in pieces if p.area > 1e-9)
    return MapWorkspace(boundary=ring(to_world(extent)), obstacles=obstacles,
                        growth=(GROW * math.sqrt(2.0) + SIMPLIFY) * res,
                        cells=int(grid.blocked.sum()), source=grid.source)


def load_map(path: str | Path, resolution: float | None = None) -> MapWorkspace:
    """The workspace of a map_server YAML or (with ``resolution``) a MovingAI ``.map``."""
    path = Path(path)
    if path.suffix == '.map':
        if resolution is None:
            raise MapError(str(path), 'resolution', 'a MovingAI .map needs resolution: M '
                                                    '(metres per cell) beside it')
        return map_workspace(read_movingai(path, resolution))
    return map_workspace(read_map_server(path))


