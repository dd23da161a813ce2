"""The cell plan: data classes and the JSON format ``cell-plan/1``.

The format is the public contract of ``docs/scenario-format.md``. A plan is
a sequence of cells; each cell is the
under-approximation of a compound slice: every object position in
``region``, with every orientation in ``theta`` and every joint value in
``joints``, is a free configuration. Consecutive cells overlap.
"""
from __future__ import annotations

import enum
import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
import shapely
import shapely.ops
from shapely import wkt
from shapely.geometry import MultiPolygon, Polygon

from transport_common.grid_graph import grid_edges, node_clearance

FORMAT = 'cell-plan/1'


class PlanStatus(enum.StrEnum):
    """A plan's status (docs/scenario-format.md): its JSON and message value."""

    FOUND = 'found'            # a sequence of safe cells from start to goal
    INFEASIBLE = 'infeasible'  # a proof that none exists
    LIMIT = 'limit'            # a work (or time) limit stopped the search


STATUSES = tuple(s.value for s in PlanStatus)
TWO_PI = 2.0 * math.pi

Interval = tuple[float, float]
# rad or m: cell membership is of closed sets, up to float rounding (PlanCell.contains_states)
MEMBERSHIP_TOLERANCE = 1e-9


class PlanError(ValueError):
    """A plan that does not follow the format; the message is one line."""


@dataclass(frozen=True, eq=False)
class PlanCell:
    """One cell. ``theta``: object orientation interval, rad, not wrapped;
    ``joints``: per robot, per joint, its interval (rad or m); ``region``: set
    of object positions, world frame, m."""

    theta: Interval
    joints: tuple[tuple[Interval, ...], ...]
    region: MultiPolygon

    def contains_states(self, pose, joints: dict[int, Any]) -> np.ndarray:
        """(n,) bool: which of the object poses ``pose`` (n, 3: x, y in m,
        theta in rad, world frame) with the joints ``joints`` (robot index ->
        (n, its joint count)) lie in the cell. The one membership rule of the
        project (the planner's validation, the controllers, the closed loop and
        metrics.json all use it): closed sets, up to MEMBERSHIP_TOLERANCE for
        float rounding; robots not in ``joints`` are not checked."""
        pose = np.atleast_2d(np.asarray(pose, float))
        tol = MEMBERSHIP_TOLERANCE
        inside = shapely.intersects_xy(self.region, pose[:, 0], pose[:, 1])
        lo, hi = self.theta
        if hi - lo < TWO_PI:
            inside &= np.mod(pose[:, 2] - (lo - tol), TWO_PI) <= (hi - lo) + 2.0 * tol
        for k, q in joints.items():
            box = np.asarray(self.joints[k], float).reshape(-1, 2)
            q = np.asarray(q, float).reshape(len(pose), len(box))
            inside &= np.all((q >= box[:, 0] - tol) & (q <= box[:, 1] + tol), axis=1)
        return inside

    def contains(self, x: float, y: float, theta: float, joints) -> bool:
        """Whether configuration (x, y, theta, joints per robot) lies in the cell."""
        return bool(self.contains_states([[x, y, theta]],
                                         {k: [qk] for k, qk in enumerate(joints)})[0])


@dataclass(frozen=True)
class PlanStats:
    """``seconds``: wall time of the search; ``iterations`` of Algorithm 1;
    ``slices``: leaf compound slices; ``cells`` in the plan;
    ``unclassified_volume``: fraction of the joint-space volume neither proved
    free nor excluded when the search stopped."""

    seconds: float = 0.0
    iterations: int = 0
    slices: int = 0
    cells: int = 0
    unclassified_volume: float = 0.0


@dataclass(frozen=True)
class Task:
    """What a plan goes from and to: the object's start pose and the robots'
    start joints (a Configuration's fields: x, y in m, theta in rad, world
    frame; per robot its joint values), and the object's goal pose."""

    start_object: tuple[float, float, float]
    start_joints: tuple[tuple[float, ...], ...]
    goal_object: tuple[float, float, float]


@dataclass(frozen=True, eq=False)
class CellPlan:
    """A planner result. ``cells`` is empty unless ``status == 'found'``;
    ``reason`` explains an ``infeasible`` or ``limit`` status.

    ``plan_id`` numbers the plans of one system (0: the run's one plan; each
    goal served after it, docs/usage.md "Goals as actions", one more); ``task`` is
    the start and goal the plan answers when they are not the scenario's
    (None: the scenario's). Neither is in the JSON format: a plan file is the
    scenario's plan."""

    scenario: str
    status: PlanStatus
    stats: PlanStats
    cells: tuple[PlanCell, ...] = field(default_factory=tuple)
    reason: str = ''
    plan_id: int = 0
    task: Task | None = None

    def to_json(self) -> dict[str, Any]:
        out = {
            'format': FORMAT,
            'scenario': self.scenario,
            'status': self.status,
            'stats': {'seconds': self.stats.seconds, 'iterations': self.stats.iterations,
                      'slices': self.stats.slices, 'cells': self.stats.cells,
                      'unclassified_volume': self.stats.unclassified_volume},
            'cells': [{'theta': list(c.theta),
                       'joints': [[list(iv) for iv in box] for box in c.joints],
                       'region': c.region.wkt} for c in self.cells],
        }
        if self.reason:
            out['reason'] = self.reason
        return out

    def same_route(self, other: 'CellPlan') -> bool:
        """Whether ``other`` has the same status and cells (its statistics,
        such as the search time, may differ): a replanned identical plan."""
        mine, theirs = self.to_json(), other.to_json()
        return all(mine.get(k) == theirs.get(k) for k in ('scenario', 'status', 'cells'))

    def write(self, path: str | Path) -> None:
        """Write the JSON atomically: a reader never sees a half-written plan."""
        write_atomic(path, json.dumps(self.to_json(), indent=1) + '\n')


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: str | Path, data: str | bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename, so
    that a reader never sees a half-written file and a failure leaves none."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f'.{path.name}.', suffix='.tmp')
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600; give what open() would
        with os.fdopen(fd, 'wb') as fh:
            fh.write(data.encode('utf-8') if isinstance(data, str) else data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def angle_in_interval(theta: float, interval: Interval, tol: float = 0.0) -> bool:
    """Whether angle ``theta`` lies in ``[lo - tol, hi + tol]`` modulo 2 pi."""
    lo, hi = interval
    if hi - lo >= TWO_PI:
        return True
    return (theta - (lo - tol)) % TWO_PI <= (hi - lo) + 2.0 * tol


def lift_angle(theta: float, interval: Interval) -> float:
    """The representative of ``theta`` modulo 2 pi closest to the interval's middle."""
    mid = 0.5 * (interval[0] + interval[1])
    return theta + TWO_PI * round((mid - theta) / TWO_PI)


def interval_overlap(a: Interval, b: Interval, periodic: bool = False) -> float:
    """Length of the overlap of two intervals (modulo 2 pi when ``periodic``)."""
    if not periodic:
        return max(0.0, min(a[1], b[1]) - max(a[0], b[0]))
    shift = TWO_PI * round((0.5 * (a[0] + a[1]) - 0.5 * (b[0] + b[1])) / TWO_PI)
    return interval_overlap(a, (b[0] + shift, b[1] + shift))


def largest_polygon(geom) -> Polygon:
    """The largest polygon of a (multi)polygon geometry."""
    polys = [geom] if isinstance(geom, Polygon) else list(getattr(geom, 'geoms', []))
    return max((p for p in polys if isinstance(p, Polygon)), key=lambda p: p.area)


TRANSITION_CLEARANCE = 0.3   # m: a transition point keeps this from its overlap's edge, at most
TRANSITION_SWEEPS = 30       # passes of the string pulling below (work, not time)
GEODESIC_NODES = 300_000     # the chain's grid has about this many nodes at most (work, not time)
GEODESIC_LOOKED_AT = 4       # and the points tested (the regions' bounding boxes) this many times
GEODESIC_MIN_SPACING = 0.02  # m: its finest spacing
# m: the clearance the geodesic tries to keep. The governor, with the shipped
# gains, moves at its speed cap from 0.17 m (docs/method.md, "Governor margin
# bound": s <= 5.8 d along an edge); up to the transition sets' erosion, so
# that the way runs through the sets wherever it can.
GEODESIC_FREE_CLEARANCE = TRANSITION_CLEARANCE
# m: where the geodesic way may also pass from one cell to the next, at
# least this far from their overlap's edge, though its set (eroded by up to
# TRANSITION_CLEARANCE) is further in: the object then passes at the ready
# speed (0.3 m/s) without slowing for the next cell's energy margin
# (s <= 5.8 d, docs/method.md "Governor margin bound": d >= 5.2 cm).
TRANSITION_PASSING_CLEARANCE = 0.05
PULL_HALVINGS = 4            # a pull that would bend a straight leg is tried this often shorter


def cell_overlap(a: PlanCell, b: PlanCell) -> Polygon:
    """The largest polygon of the overlap of cells a and b's regions (world
    frame, m), where a transition from a to b happens."""
    return largest_polygon(largest_polygon(a.region).intersection(largest_polygon(b.region)))


def transition_points(cells, start, goal) -> list[tuple[float, float]]:
    """The transition points of ``transition_way``."""
    return transition_way(cells, start, goal)[0]


def transition_way(cells, start, goal) -> tuple[list[tuple[float, float]], bool]:
    """Where the object is sent to pass from each cell to the next (world
    frame, m; one point fewer than cells), from the object's ``start`` and
    ``goal`` positions (x, y, ...) (docs/method.md, "Transition points").

    Each point lies in the overlap of its two cells' regions eroded by
    d = min(TRANSITION_CLEARANCE, r / 2), r the radius of the overlap's
    largest inscribed circle, so that it is well inside both regions (in any
    of the pieces the erosion leaves, not only the one round the circle's
    centre: three robots' overlaps erode into two, 3 m apart). Within
    those sets the points are pulled towards the straight line through their
    neighbours (start, points, goal): TRANSITION_SWEEPS passes that move each
    point to the nearest point of its set to its neighbours' midpoint
    (block coordinate descent on the sum of squared legs), from the
    overlaps' centres. The centres alone send the object zig-zagging across
    a room whose cells all cover it (the pillar room's 7.6 m witness became
    19 m of travel); the pulled points stay in their overlaps, which in an
    aisle are narrow anyway.

    Where a pulled leg (from one point to the next) leaves its cell's
    region, the straight line has cut across an obstacle (a rack's end) and
    sent the object the long way round it; then the points are the
    geodesic ones instead (``_geodesic_points``), each pulled further only
    where both its legs stay straight in their regions. The geodesic way
    may pass from one cell to the next in the overlap eroded by only
    TRANSITION_PASSING_CLEARANCE where the set has no way through (a narrow
    aisle both cells hold, beside a wide overlap far from it).
    Deterministic: every robot computes the same.

    Also returned: whether every leg keeps to its cell's region (straight,
    or along the geodesic way); False where the grid has no geodesic way
    either and the pulled points are kept with a leg across an obstacle."""
    if len(cells) < 2:
        return [], True
    sets, passing, centres = [], [], []
    for a, b in zip(cells, cells[1:]):
        overlap = cell_overlap(a, b)
        circle = shapely.maximum_inscribed_circle(overlap)
        centre = shapely.Point(circle.coords[0])
        # Every piece the erosion leaves (it keeps the centre: d < r): an
        # overlap that erodes into two lets the point sit in the piece on the way.
        clearance = min(TRANSITION_CLEARANCE, 0.5 * circle.length)
        eroded = overlap.buffer(-clearance)
        sets.append(eroded if not eroded.is_empty else centre)
        wider = overlap.buffer(-min(clearance, TRANSITION_PASSING_CLEARANCE))
        passing.append(wider if not wider.is_empty else sets[-1])
        centres.append(np.array(centre.coords[0]))
    ends = np.array(start[:2], float), np.array(goal[:2], float)
    regions = [largest_polygon(c.region) for c in cells]
    for region in regions:
        shapely.prepare(region)
    points = _pulled(sets, centres, ends)
    kept = all(_straight(regions, points, ends, k) for k in range(len(regions)))
    if not kept:
        geodesic = _geodesic_points(regions, sets, passing, ends)
        if geodesic is not None:
            # Pulled within the set where the geodesic point lies in it, else
            # within the passing set it was found in.
            within = [s if s.covers(shapely.Point(p)) else w
                      for s, w, p in zip(sets, passing, geodesic)]
            points = _pulled(within, geodesic, ends, regions)
            kept = True
    return [(float(x), float(y)) for x, y in points], kept


def _leg(points: list[np.ndarray], ends, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Leg k, the object's way through cell k: from the point it enters by
    (the start) to the point it leaves by (the goal)."""
    return (points[k - 1] if k > 0 else ends[0]), (points[k] if k < len(points) else ends[1])


def _straight(regions: list[Polygon], points: list[np.ndarray], ends, k: int) -> bool:
    """Whether leg k lies in cell k's region."""
    a, b = _leg(points, ends, k)
    segment = shapely.LineString([a, b]) if np.any(a != b) else shapely.Point(a)
    return bool(regions[k].covers(segment))


def _pulled(sets, points: list[np.ndarray], ends,
            regions: list[Polygon] | None = None) -> list[np.ndarray]:
    """TRANSITION_SWEEPS passes of block coordinate descent on the sum of
    squared legs, each point within its set. With ``regions``, a move is
    taken only where both the point's legs are straight in their regions
    afterwards (tried PULL_HALVINGS times shorter before it is given up)."""
    points = [np.array(p, float) for p in points]
    for _ in range(TRANSITION_SWEEPS):
        for i, where in enumerate(sets):
            before, after = _leg(points, ends, i)[0], _leg(points, ends, i + 1)[1]
            mid = shapely.Point(0.5 * (before + after))
            nearest = mid if where.covers(mid) else shapely.ops.nearest_points(where, mid)[0]
            target = np.array(nearest.coords[0])
            if regions is None:
                points[i] = target
                continue
            was = points[i]
            for _ in range(PULL_HALVINGS + 1):
                points[i] = target
                if (where.covers(shapely.Point(target)) and _straight(regions, points, ends, i)
                        and _straight(regions, points, ends, i + 1)):
                    break
                target = 0.5 * (was + target)
            else:
                points[i] = was
    return points


@dataclass
class _Layer:
    """One cell's nodes on the chain's grid: its window of the grid (rows
    r0.., columns c0..) and each window node's index, -1 outside the region."""

    r0: int
    c0: int
    node_of: np.ndarray      # (rows, cols) int
    first: int               # the index of its first node (row-major)

    def window(self, r0: int, r1: int, c0: int, c1: int) -> np.ndarray:
        """node_of over grid rows r0..r1 - 1 and columns c0..c1 - 1 (-1 off the window)."""
        out = np.full((max(r1 - r0, 0), max(c1 - c0, 0)), -1, dtype=np.int64)
        rows, cols = self.node_of.shape
        lo_r, hi_r = max(r0, self.r0), min(r1, self.r0 + rows)
        lo_c, hi_c = max(c0, self.c0), min(c1, self.c0 + cols)
        if lo_r < hi_r and lo_c < hi_c:
            out[lo_r - r0:hi_r - r0, lo_c - c0:hi_c - c0] = \
                self.node_of[lo_r - self.r0:hi_r - self.r0, lo_c - self.c0:hi_c - self.c0]
        return out


def _geodesic_points(regions: list[Polygon], sets, passing,
                     ends) -> list[np.ndarray] | None:
    """The transition points of a quickest way from the start to the goal
    that runs through each cell's region in turn and passes from one to the
    next in their passing set (``passing``, each holding its ``sets``
    member): one Dijkstra over a grid of the chain (a layer of nodes per
    cell, the nodes of a region and the eight-neighbour steps between them,
    each costing its length times ``_time_per_metre``; a step of no length
    from a node of a passing set to the same node of the next layer). Each
    point is a node of the way, in its set where the way has one there
    between its neighbours, else in its passing set (``_spread_along``).
    The grid's spacing bounds the work: about GEODESIC_NODES nodes, and
    GEODESIC_LOOKED_AT times as many points tested (each region's bounding
    box) at most. None where the grid has no such way (a passage narrower
    than its spacing, or a passing set with no node)."""
    bounds = np.array([r.bounds for r in regions])
    area = sum(r.area for r in regions)
    boxes = float(np.sum((bounds[:, 2] - bounds[:, 0]) * (bounds[:, 3] - bounds[:, 1])))
    spacing = max(GEODESIC_MIN_SPACING, float(np.sqrt(area / GEODESIC_NODES)),
                  float(np.sqrt(boxes / (GEODESIC_LOOKED_AT * GEODESIC_NODES))))
    origin = bounds[:, :2].min(axis=0)

    def cell_of(x: float, y: float) -> tuple[int, int]:   # grid (row, column)
        return int(np.floor((y - origin[1]) / spacing)), int(np.floor((x - origin[0]) / spacing))

    def centres(r0: int, r1: int, c0: int, c1: int) -> tuple[np.ndarray, np.ndarray]:
        gx, gy = np.meshgrid(origin[0] + (np.arange(c0, c1) + 0.5) * spacing,
                             origin[1] + (np.arange(r0, r1) + 0.5) * spacing)
        return gx, gy

    layers, positions, count = [], [], 0
    for region, (minx, miny, maxx, maxy) in zip(regions, bounds):
        (r0, c0), (r1, c1) = cell_of(minx, miny), cell_of(maxx, maxy)
        gx, gy = centres(r0, r1 + 1, c0, c1 + 1)
        mask = shapely.contains_xy(region, gx, gy)
        if not mask.any():
            return None
        node_of = np.full(mask.shape, -1, dtype=np.int64)
        node_of[mask] = count + np.arange(int(mask.sum()))
        count += int(mask.sum())
        layers.append(_Layer(r0, c0, node_of, count - int(mask.sum())))
        positions.append(np.column_stack([gx[mask], gy[mask]]))
    us, vs, ws = [], [], []
    for k, layer in enumerate(layers):
        u, v, steps = grid_edges(layer.node_of)
        per_metre = _time_per_metre(layer.node_of >= 0, spacing)
        w = 0.5 * spacing * steps * (per_metre[u - layer.first] + per_metre[v - layer.first])
        us += [u, v]                          # both ways: the graph is directed
        vs += [v, u]
        ws += [w, w]
        if k + 1 < len(layers):
            rows, cols = layer.node_of.shape
            window = (layer.r0, layer.r0 + rows, layer.c0, layer.c0 + cols)
            here, there = layer.node_of, layers[k + 1].window(*window)
            across = (here >= 0) & (there >= 0) & shapely.contains_xy(passing[k], *centres(*window))
            us.append(here[across])
            vs.append(there[across])
            ws.append(np.full(int(across.sum()), 1e-9))   # no length would vanish from the matrix
    graph = scipy.sparse.csr_matrix(
        (np.concatenate(ws), (np.concatenate(us), np.concatenate(vs))), shape=(count, count))
    position = np.concatenate(positions)
    first = [layer.first for layer in layers]
    source = first[0] + int(np.argmin(np.sum((positions[0] - ends[0]) ** 2, axis=1)))
    target = first[-1] + int(np.argmin(np.sum((positions[-1] - ends[1]) ** 2, axis=1)))
    distance, predecessor = scipy.sparse.csgraph.dijkstra(
        graph, directed=True, indices=source, return_predecessors=True)
    if not np.isfinite(distance[target]):
        return None
    layer_of = np.searchsorted(first, np.arange(count), side='right') - 1
    chain = [target]
    while chain[-1] != source:
        chain.append(int(predecessor[chain[-1]]))
    chain.reverse()
    # The path's node where it steps from layer k into layer k + 1 (the
    # same position twice: keep the first).
    crossings = [i for i in range(len(chain) - 1)
                 if layer_of[chain[i]] != layer_of[chain[i + 1]]]
    keep = np.ones(len(chain), bool)
    keep[np.array(crossings, int) + 1] = False
    # each crossing drops one later node: crossing k's node sits at crossings[k] - k
    return _spread_along(position[np.array(chain)[keep]],
                         [i - k for k, i in enumerate(crossings)], regions, sets, passing)


def _time_per_metre(mask: np.ndarray, spacing: float) -> np.ndarray:
    """A step's cost per metre at each node of ``mask`` (row-major):
    c / min(d, c), c = GEODESIC_FREE_CLEARANCE, d the node's clearance
    (``node_clearance``), m. Near an edge the governor's time per metre
    grows as 1 / d; 1 where the node is c or more from the edge."""
    clearance = node_clearance(mask, spacing)
    return GEODESIC_FREE_CLEARANCE / np.minimum(clearance, GEODESIC_FREE_CLEARANCE)


def _spread_along(path: np.ndarray, at: list[int], regions: list[Polygon],
                  sets, passing) -> list[np.ndarray]:
    """The transition points moved along a path through the cells (``path``,
    (m, 2) m; ``at``, the index of each transition's node on it) so that
    the legs' lengths along it are even (TRANSITION_SWEEPS passes of block
    coordinate descent on the sum of their squares): the shortest way
    passes from one cell to the next wherever its nodes lie in both, and
    Dijkstra's choice of where is arbitrary. A transition's node stays in
    its set (in its passing set where the way has no node of the set between
    its neighbours), and every node of a leg in its cell's region."""
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    in_region = np.array([shapely.contains_xy(r, path[:, 0], path[:, 1]) for r in regions])
    in_set = np.array([shapely.contains_xy(s, path[:, 0], path[:, 1]) for s in sets])
    in_passing = np.array([shapely.contains_xy(s, path[:, 0], path[:, 1]) for s in passing])
    at, last = list(at), len(path) - 1
    for _ in range(TRANSITION_SWEEPS):
        for k in range(len(at)):
            lo = at[k - 1] if k > 0 else 0
            hi = at[k + 1] if k + 1 < len(at) else last
            # [lo, j] in cell k's region, [j, hi] in cell k + 1's
            outside_k = np.flatnonzero(~in_region[k, lo:hi + 1])
            latest = lo + (int(outside_k[0]) - 1 if len(outside_k) else hi - lo)
            outside_next = np.flatnonzero(~in_region[k + 1, lo:hi + 1])
            earliest = lo + (int(outside_next[-1]) + 1 if len(outside_next) else 0)
            candidates = earliest + np.flatnonzero(in_set[k, earliest:latest + 1])
            if not len(candidates):
                candidates = earliest + np.flatnonzero(in_passing[k, earliest:latest + 1])
            if len(candidates):
                middle = 0.5 * (along[lo] + along[hi])
                at[k] = int(candidates[np.argmin(np.abs(along[candidates] - middle))])
    return [path[j] for j in at]


# ---------------------------------------------------------------------------
# Reading


def _interval(value: Any, where: str) -> Interval:
    if (not isinstance(value, list) or len(value) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        raise PlanError(f'{where}: expected [lo, hi], got {value!r}')
    lo, hi = float(value[0]), float(value[1])
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise PlanError(f'{where}: expected finite lo <= hi, got {value!r}')
    return lo, hi


def _region(text: Any, where: str) -> MultiPolygon:
    try:
        geom = wkt.loads(text)
    except Exception:
        raise PlanError(f'{where}: not a WKT geometry: {str(text)[:60]!r}') from None
    if isinstance(geom, Polygon):
        geom = MultiPolygon([geom])
    if not isinstance(geom, MultiPolygon) or geom.is_empty or not geom.is_valid:
        raise PlanError(f'{where}: expected a valid, non-empty MULTIPOLYGON')
    return geom


def plan_from_json(data: Any, source: str = '<plan>') -> CellPlan:
    """Parse a ``cell-plan/1`` JSON object; raises PlanError naming the field."""
    if not isinstance(data, dict) or data.get('format') != FORMAT:
        raise PlanError(f'{source}: format: expected {FORMAT!r}')
    status = data.get('status')
    if status not in STATUSES:
        raise PlanError(f'{source}: status: expected one of {STATUSES}, got {status!r}')
    st = data.get('stats', {})
    stats = PlanStats(seconds=float(st.get('seconds', 0.0)),
                      iterations=int(st.get('iterations', 0)),
                      slices=int(st.get('slices', 0)), cells=int(st.get('cells', 0)),
                      unclassified_volume=float(st.get('unclassified_volume', 0.0)))
    cells = []
    for i, c in enumerate(data.get('cells', [])):
        where = f'{source}: cells[{i}]'
        if not isinstance(c, dict):
            raise PlanError(f'{where}: expected an object')
        joints = tuple(tuple(_interval(iv, f'{where}.joints[{k}][{j}]')
                             for j, iv in enumerate(box))
                       for k, box in enumerate(c.get('joints', [])))
        cells.append(PlanCell(theta=_interval(c.get('theta'), f'{where}.theta'),
                              joints=joints, region=_region(c.get('region'), f'{where}.region')))
    if status != PlanStatus.FOUND and cells:
        raise PlanError(f'{source}: cells: must be empty when status is {status!r}')
    return CellPlan(scenario=str(data.get('scenario', '')), status=PlanStatus(status),
                    stats=stats,
                    cells=tuple(cells), reason=str(data.get('reason', '')))


def read_plan(path: str | Path) -> CellPlan:
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding='utf-8'))
    except OSError as exc:
        raise PlanError(f'{path}: cannot read file: {exc.strerror}') from None
    except json.JSONDecodeError as exc:
        raise PlanError(f'{path}: invalid JSON at line {exc.lineno}: {exc.msg}') from None
    return plan_from_json(data, str(path))


def plan_problems(plan: CellPlan, joint_counts: tuple[int, ...],
                  min_overlap: float = 0.0) -> list[str]:
    """Structural problems of a plan for a scenario with ``joint_counts``
    (empty: usable). Checks the joint counts, empty regions and that
    consecutive cells overlap (intervals by more than ``min_overlap``,
    regions with positive area)."""
    problems = []
    if plan.status == PlanStatus.FOUND and not plan.cells:
        problems.append('status is found but the plan has no cells')
    for i, cell in enumerate(plan.cells):
        counts = tuple(len(box) for box in cell.joints)
        if counts != tuple(joint_counts):
            problems.append(f'cells[{i}]: joint counts {counts} do not match the robots '
                            f'{tuple(joint_counts)}')
        if cell.region.is_empty or cell.region.area <= 0.0:
            problems.append(f'cells[{i}]: empty region')
    for i, (a, b) in enumerate(zip(plan.cells, plan.cells[1:])):
        if interval_overlap(a.theta, b.theta, periodic=True) <= min_overlap:
            problems.append(f'cells[{i}] and cells[{i + 1}]: theta intervals do not overlap')
        for k, (ba, bb) in enumerate(zip(a.joints, b.joints)):
            for j, (ia, ib) in enumerate(zip(ba, bb)):
                if interval_overlap(ia, ib) <= min_overlap:
                    problems.append(f'cells[{i}] and cells[{i + 1}]: robot_{k} joint {j} '
                                    'intervals do not overlap')
        if a.region.intersection(b.region).area <= 0.0:
            problems.append(f'cells[{i}] and cells[{i + 1}]: regions do not overlap')
    return problems
