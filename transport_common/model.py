"""The scenario's data model: the system and its world as validated data.

Plain frozen data classes and nothing else, so that every module that
computes with a scenario (kinematics, footprints, dynamics) imports this one
and the loader (transport_common/scenario.py) imports them: no module here
imports a module that imports it. SI units, world frame z up, yaw
counter-clockwise (REP 103).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import shapely


@dataclass(frozen=True, eq=False)
class Body:
    """A rigid planar body: the object or a base.

    ``shape``: (n, 2) polygon vertices in the body frame, m; ``mass`` kg;
    ``inertia`` kg m^2 about the frame origin (the centre of mass for the
    object, the centre of rotation for a base).
    """

    shape: np.ndarray
    mass: float
    inertia: float


@dataclass(frozen=True, eq=False)
class Link:
    """One arm link: ``length`` (m) along its x axis to the next joint (or, for
    the last link, to the end-effector contact point); ``shape`` in the link
    frame; ``mass`` kg; ``inertia`` kg m^2 about the link frame origin."""

    length: float
    shape: np.ndarray
    mass: float
    inertia: float


@dataclass(frozen=True)
class Joint:
    """Joint ``j`` joins link ``j`` to link ``j+1`` at the end of link ``j``.

    ``limits`` are rad (revolute) or m (prismatic)."""

    type: str
    limits: tuple[float, float]

    @property
    def revolute(self) -> bool:
        return self.type == 'revolute'


@dataclass(frozen=True, eq=False)
class Arm:
    """``mount``: frame of link 1 in the base frame, [x, y, yaw]."""

    mount: tuple[float, float, float]
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]


@dataclass(frozen=True, eq=False)
class Robot:
    """A mobile manipulator. ``grasp``: the end-effector contact frame in the
    object frame, [x, y, yaw]."""

    grasp: tuple[float, float, float]
    base: Body
    arm: Arm

    @property
    def n_joints(self) -> int:
        return len(self.arm.joints)


@dataclass(frozen=True)
class MapInfo:
    """Where a workspace read from a map came from: the map file, its
    blocked (occupied or unknown) cells, the obstacles made of them and the
    bound on how far an obstacle reaches beyond its cells (m)."""

    source: str
    cells: int
    obstacles: int
    growth: float


@dataclass(frozen=True, eq=False)
class Workspace:
    """``boundary``: outer boundary polygon; ``obstacles``: inner static
    obstacles (may overlap, touch or cross the boundary). World frame, m.
    ``map_info``: set when they were made from an occupancy map."""

    boundary: np.ndarray
    obstacles: tuple[np.ndarray, ...]
    free: shapely.Geometry  # boundary minus the union of obstacles (closed set)
    map_info: MapInfo | None = None


@dataclass(frozen=True)
class Configuration:
    """A configuration of the whole system (the format's ``(x, y, theta, q...)``).

    ``x``, ``y``: object centre of mass in the world frame, m; ``theta``: object
    orientation, rad; ``joints``: per robot, its N_A - 1 joint values."""

    x: float
    y: float
    theta: float
    joints: tuple[tuple[float, ...], ...]

    @property
    def object_pose(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.theta)

    @classmethod
    def at(cls, pose, joints) -> 'Configuration':
        """The configuration with the object at ``pose`` = (x, y, theta), any
        sequence or array of three numbers."""
        x, y, theta = (float(v) for v in pose)
        return cls(x, y, theta, tuple(tuple(float(v) for v in qk) for qk in joints))


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario. ``start_object`` and ``goal_object`` are
    [x, y, theta] of the object frame in the world frame; ``start_joints`` has
    one tuple of N_A - 1 joint values per robot. ``goal_joints`` is None
    (the format's goal: any joints) except where the planner must end at
    given joints (a goal inside the safety margin: transport_planner/start_margin.py)."""

    name: str
    source: str
    workspace: Workspace
    object: Body
    robots: tuple[Robot, ...]
    start_object: tuple[float, float, float]
    start_joints: tuple[tuple[float, ...], ...]
    goal_object: tuple[float, float, float]
    goal_joints: tuple[tuple[float, ...], ...] | None = None

    @property
    def joint_counts(self) -> tuple[int, ...]:
        return tuple(r.n_joints for r in self.robots)

    @property
    def n_robots(self) -> int:
        return len(self.robots)

    def with_task(self, start_object, start_joints, goal_object,
                  goal_joints=None) -> 'Scenario':
        """This scenario from another start (the object's pose, every robot's
        joints) to another goal pose (with ``goal_joints``, to that whole
        configuration): a goal served from the system's current state
        (docs/usage.md, "Goals as actions"). Not validated here: see
        configuration_problems and object_pose_problems."""
        return replace(
            self, start_object=_pose3(start_object), start_joints=_joint_tuples(start_joints),
            goal_object=_pose3(goal_object),
            goal_joints=None if goal_joints is None else _joint_tuples(goal_joints))


def _joint_tuples(joints) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(float(v) for v in qk) for qk in joints)


def _pose3(values) -> tuple[float, float, float]:
    x, y, theta = (float(v) for v in values)
    return (x, y, theta)


# ---------------------------------------------------------------------------
# Reading with field paths
