"""Footprints and the collision rule of the scenario format.

The system is a tree of components rooted at the object (paper Section 4.1,
the "virtual robot"): the object, then each robot's links from the last one
(rigid with the object through the grasp) back to link 1, then the base
(rigid with link 1). A component's pose depends only on the object pose and
on the joints between it and the object.

A configuration is free when (format, "Footprint and collisions"):

1. every component lies in the interior of the free workspace (boundary minus
   obstacles): touching a wall or an obstacle counts as a collision, and
2. no two components that are not directly joined overlap with positive area.
   Directly joined pairs: the object and each robot's last link; link j and
   link j+1; link 1 and its base.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import shapely
from shapely.geometry import Polygon

from transport_common.kinematics import system_frames, transform_points
from transport_common.model import Configuration, Scenario


@dataclass(frozen=True, eq=False)
class Component:
    """One rigid part of the system.

    ``robot``: robot index, or None for the object; ``link``: 0-based link
    index (link ``link+1`` of the format), or None for the object and bases;
    ``shape``: vertices in the component's own frame, m."""

    name: str
    robot: int | None
    link: int | None
    shape: np.ndarray


def object_name() -> str:
    return 'object'


WALL = 'wall'   # the workspace's walls, as the simulator and its contact reports name them


def obstacle_name(i: int) -> str:
    return f'obstacle_{i}'


def geom_name(body: str, i: int) -> str:
    """The simulator's name for convex piece ``i`` of a component or obstacle."""
    return f'{body}/geom_{i}'


def body_of_geom(geom: str) -> str:
    """The component (or ``wall``, ``obstacle_<i>``) a geom_name belongs to."""
    return geom.rsplit('/geom_', 1)[0]


# m²: slivers of a triangulation smaller than this are dropped (far below any
# safety margin; MuJoCo refuses meshes that thin).
MIN_PIECE_AREA = 1e-9


def convex_pieces(shape) -> list[np.ndarray]:
    """Convex pieces (counter-clockwise vertex arrays (k, 2)) covering a
    polygon (vertices, or a shapely Polygon, holes allowed): the polygon
    itself when convex, else its constrained Delaunay triangles. The one
    decomposition of the project: the planner's parts and the simulator's
    collision meshes are the same pieces."""
    poly = shape if isinstance(shape, Polygon) else Polygon(shape)
    poly = shapely.geometry.polygon.orient(poly, 1.0)
    if not poly.interiors and \
            abs(poly.area - poly.convex_hull.area) <= 1e-12 * max(1.0, poly.area):
        return [np.asarray(poly.exterior.coords)[:-1]]
    return [np.asarray(shapely.geometry.polygon.orient(tri, 1.0).exterior.coords)[:-1]
            for tri in shapely.constrained_delaunay_triangles(poly).geoms
            if tri.area > MIN_PIECE_AREA]


def base_name(k: int) -> str:
    return f'robot_{k}/base'


def link_name(k: int, j: int) -> str:
    """Name of link ``j+1`` (0-based ``j``) of robot ``k``."""
    return f'robot_{k}/link_{j + 1}'


def components(scenario: Scenario) -> tuple[Component, ...]:
    """The components in tree order: object, then per robot its links from the
    last to the first, then its base."""
    out = [Component(object_name(), None, None, scenario.object.shape)]
    for k, robot in enumerate(scenario.robots):
        for j in reversed(range(len(robot.arm.links))):
            out.append(Component(link_name(k, j), k, j, robot.arm.links[j].shape))
        out.append(Component(base_name(k), k, None, robot.base.shape))
    return tuple(out)


def joined_pairs(scenario: Scenario) -> frozenset[frozenset[str]]:
    """Pairs of component names allowed to overlap (directly joined)."""
    pairs = set()
    for k, robot in enumerate(scenario.robots):
        n_links = len(robot.arm.links)
        pairs.add(frozenset((object_name(), link_name(k, n_links - 1))))
        pairs.add(frozenset((link_name(k, 0), base_name(k))))
        for j in range(n_links - 1):
            pairs.add(frozenset((link_name(k, j), link_name(k, j + 1))))
    return frozenset(pairs)


def collision_pairs(scenario: Scenario) -> tuple[tuple[int, int], ...]:
    """Index pairs (into :func:`components`) that must not overlap."""
    comps = components(scenario)
    joined = joined_pairs(scenario)
    return tuple((a, b) for a in range(len(comps)) for b in range(a + 1, len(comps))
                 if frozenset((comps[a].name, comps[b].name)) not in joined)


def component_transforms(scenario: Scenario, object_pose, joints) -> list[np.ndarray]:
    """World transforms (``... x 3 x 3``) of every component, aligned with
    :func:`components`. Batch shapes as in :func:`kinematics.system_frames`."""
    frames = system_frames(scenario, object_pose, joints)
    out = [frames.object]
    for rf in frames.robots:
        out.extend(reversed(rf.links))
        out.append(rf.base)
    return out


def placed_polygons(scenario: Scenario, config: Configuration) -> dict[str, Polygon]:
    """Every component's footprint at ``config``, world frame, keyed by name."""
    transforms = component_transforms(scenario, config.object_pose, config.joints)
    return {c.name: Polygon(transform_points(T, c.shape))
            for c, T in zip(components(scenario), transforms)}


@lru_cache(maxsize=32)
def _prepared_workspace(scenario: Scenario):
    free = scenario.workspace.free
    shapely.prepare(free)
    boundary = Polygon(scenario.workspace.boundary)
    shapely.prepare(boundary)
    obstacles = [Polygon(o) for o in scenario.workspace.obstacles]
    return free, boundary, obstacles


def workspace_problem(scenario: Scenario, name: str, polygon: Polygon) -> str | None:
    """Why ``polygon`` (component ``name``) is not strictly inside the free
    workspace, or None when it is."""
    free, boundary, obstacles = _prepared_workspace(scenario)
    if free.contains_properly(polygon):
        return None
    if not boundary.contains_properly(polygon):
        return f'{name} is not strictly inside workspace.boundary'
    for i, obs in enumerate(obstacles):
        if polygon.intersects(obs):
            return f'{name} meets workspace.obstacles[{i}]'
    return f'{name} is not strictly inside the free workspace'


def configuration_problems(scenario: Scenario, config: Configuration) -> list[str]:
    """Every reason why ``config`` is not free (empty list: free)."""
    problems = []
    for k, (robot, qk) in enumerate(zip(scenario.robots, config.joints)):
        for j, (joint, v) in enumerate(zip(robot.arm.joints, qk)):
            if not joint.limits[0] <= v <= joint.limits[1]:
                problems.append(f'robot_{k} joint {j} = {v} outside limits {joint.limits}')
    polys = placed_polygons(scenario, config)
    for name, poly in polys.items():
        why = workspace_problem(scenario, name, poly)
        if why:
            problems.append(why)
    comps = components(scenario)
    for a, b in collision_pairs(scenario):
        pa, pb = polys[comps[a].name], polys[comps[b].name]
        if shapely.relate_pattern(pa, pb, 'T********'):  # interiors meet: positive area
            problems.append(f'{comps[a].name} overlaps {comps[b].name}')
    return problems


def is_free(scenario: Scenario, config: Configuration) -> bool:
    """True when ``config`` satisfies the format's collision rule and joint limits."""
    return not configuration_problems(scenario, config)


def object_pose_problems(scenario: Scenario, pose) -> list[str]:
    """Why the object alone at ``pose`` [x, y, theta] is not free (empty: free)."""
    T = component_transforms(scenario, pose, [np.zeros(r.n_joints) for r in scenario.robots])[0]
    why = workspace_problem(scenario, object_name(),
                            Polygon(transform_points(T, scenario.object.shape)))
    return [why] if why else []
