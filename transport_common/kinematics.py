"""Planar kinematics of the object and the rigidly grasping mobile manipulators.

Exactly the kinematics of the scenario format (docs/scenario-format.md, "Scenario format"):

* link ``j+1`` in link ``j``: ``T(length_j, 0, q_j)`` (revolute) or
  ``T(length_j + q_j, 0, 0)`` (prismatic);
* end-effector contact frame in link ``N_A``: ``T(length_{N_A}, 0, 0)``;
* ``T_world_base = T_world_object * grasp * (mount * prod_j T_j * T_ee)^-1``
  (the rigid grasp fixes every base pose given the object pose and the joints).

Transforms are 3x3 homogeneous matrices, vectorised: every function accepts a
leading batch shape (``...``) so that the planner can place thousands of
sampled configurations at once. Positions in m, angles in rad, world frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from transport_common.model import Robot, Scenario

#: Joint names of a robot's base, in the order of its JointState messages.
BASE_JOINTS = ('base_x', 'base_y', 'base_yaw')


def joint_labels(n_arm_joints: int) -> list[str]:
    """The names of one robot's joints on the wire (``joint_states``,
    ``effort_command``): base x, y, yaw, then ``joint_1`` ... of its arm."""
    return list(BASE_JOINTS) + [f'joint_{j + 1}' for j in range(n_arm_joints)]


def rotation(theta: float) -> np.ndarray:
    """The 2 x 2 rotation matrix R(theta) (scalar, for control loops)."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def yaw_to_quaternion_xyzw(yaw: float) -> tuple[float, float, float, float]:
    """The ROS (x, y, z, w) quaternion of a rotation by ``yaw`` about z (REP 103).
    MuJoCo orders quaternions w, x, y, z; this project converts only here."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def quaternion_xyzw_to_yaw(x: float, y: float, z: float, w: float) -> float:
    """The yaw (rad, in (-pi, pi]) of a ROS (x, y, z, w) quaternion of a planar pose."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def se2(x, y, a) -> np.ndarray:
    """Homogeneous transform T(x, y, a), shape ``broadcast(x, y, a).shape + (3, 3)``."""
    x, y, a = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float),
                                  np.asarray(a, float))
    c, s = np.cos(a), np.sin(a)
    T = np.zeros(x.shape + (3, 3))
    T[..., 0, 0] = c
    T[..., 0, 1] = -s
    T[..., 1, 0] = s
    T[..., 1, 1] = c
    T[..., 0, 2] = x
    T[..., 1, 2] = y
    T[..., 2, 2] = 1.0
    return T


def se2_inv(T: np.ndarray) -> np.ndarray:
    """Inverse of homogeneous planar transforms (batch)."""
    R = T[..., :2, :2]
    Rt = np.swapaxes(R, -1, -2)
    out = np.zeros_like(T)
    out[..., :2, :2] = Rt
    out[..., :2, 2] = -np.einsum('...ij,...j->...i', Rt, T[..., :2, 2])
    out[..., 2, 2] = 1.0
    return out


def pose_of(T: np.ndarray) -> np.ndarray:
    """[x, y, yaw] of transforms, shape ``... + (3,)``; yaw in (-pi, pi]."""
    return np.stack([T[..., 0, 2], T[..., 1, 2], np.arctan2(T[..., 1, 0], T[..., 0, 0])],
                    axis=-1)


def transform_points(T: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Apply transforms ``T`` (``... x 3 x 3``) to points ``pts`` (n x 2): ``... x n x 2``."""
    return np.einsum('...ij,nj->...ni', T[..., :2, :2], pts) + T[..., None, :2, 2]


def link_step(robot: Robot, j: int, q_j) -> np.ndarray:
    """Frame of link ``j+2`` in link ``j+1`` (0-based joint index ``j``)."""
    length = robot.arm.links[j].length
    if robot.arm.joints[j].revolute:
        return se2(length, 0.0, q_j)
    return se2(length + np.asarray(q_j, float), 0.0, 0.0)


@dataclass(frozen=True)
class ArmFrames:
    """Frames of one robot, relative to its base (batch ``...``).

    ``links[j]``: frame of link ``j+1`` in the base frame; ``ee``: end-effector
    contact frame in the base frame."""

    links: tuple[np.ndarray, ...]
    ee: np.ndarray


def arm_frames(robot: Robot, q: np.ndarray) -> ArmFrames:
    """Forward kinematics of the arm in the base frame. ``q``: ``... x (N_A - 1)``."""
    q = np.asarray(q, float)
    batch = q.shape[:-1]
    T = np.broadcast_to(se2(*robot.arm.mount), batch + (3, 3)).copy()
    links = [T]
    for j in range(robot.n_joints):
        T = T @ link_step(robot, j, q[..., j])
        links.append(T)
    ee = T @ se2(robot.arm.links[-1].length, 0.0, 0.0)
    return ArmFrames(links=tuple(links), ee=ee)


@dataclass(frozen=True)
class RobotFrames:
    """World frames of one robot (batch ``...``): ``base``, ``links[j]`` (link
    ``j+1``) and ``ee`` (end-effector contact frame)."""

    base: np.ndarray
    links: tuple[np.ndarray, ...]
    ee: np.ndarray


def robot_frames(robot: Robot, T_world_object: np.ndarray, q: np.ndarray) -> RobotFrames:
    """World frames of a robot that rigidly grasps the object at ``T_world_object``."""
    arm = arm_frames(robot, q)
    T_world_ee = T_world_object @ se2(*robot.grasp)
    T_world_base = T_world_ee @ se2_inv(arm.ee)
    return RobotFrames(base=T_world_base, links=tuple(T_world_base @ L for L in arm.links),
                       ee=T_world_ee)


def planar_robot_frames(robot: Robot, obj_rotation: np.ndarray | complex,
                        obj_position: np.ndarray | complex, q: np.ndarray
                        ) -> tuple[tuple[np.ndarray, np.ndarray], list]:
    """:func:`robot_frames`' base and link frames with each planar transform
    as a pair of complex numbers (rotation e^{i a}, position x + i y), which
    compose as (r1, t1)(r2, t2) = (r1 r2, t1 + r1 t2): the same kinematics in
    a few array operations, for the witness's collision test (a hot path).
    ``obj_rotation``, ``obj_position``: (...) complex; ``q``: (..., N_A - 1).
    Returns (base, [link 1, link 2, ...]), each (rotation, position)."""
    q = np.asarray(q, float)
    mx, my, ma = robot.arm.mount
    # Constant frames as Python complex scalars (they broadcast); arrays from the joints on.
    r: complex | np.ndarray = complex(math.cos(ma), math.sin(ma))
    t: complex | np.ndarray = complex(mx, my)
    links = [(r, t)]                                   # link frames in the base frame
    for j in range(robot.n_joints):
        length = robot.arm.links[j].length
        if robot.arm.joints[j].revolute:
            t, r = t + r * length, r * np.exp(1j * q[..., j])
        else:
            t = t + r * (length + q[..., j])
        links.append((r, t))
    ee_r, ee_t = r, t + r * robot.arm.links[-1].length  # end effector in the base frame
    gx, gy, ga = robot.grasp
    world_ee_r = obj_rotation * np.exp(1j * ga)
    world_ee_t = obj_position + obj_rotation * complex(gx, gy)
    shape = np.broadcast_shapes(np.shape(obj_rotation), q.shape[:-1])
    base_r = np.broadcast_to(world_ee_r * np.conj(ee_r), shape)   # world_ee * ee^-1
    base_t = np.broadcast_to(world_ee_t - base_r * ee_t, shape)
    return (base_r, base_t), [(base_r * lr, base_t + base_r * lt) for lr, lt in links]


@dataclass(frozen=True)
class SystemFrames:
    """World frames of the whole system: the object and every robot."""

    object: np.ndarray
    robots: tuple[RobotFrames, ...]


def system_frames(scenario: Scenario, object_pose, joints) -> SystemFrames:
    """Frames of the system at configuration (object pose, joints).

    ``object_pose``: ``... x 3`` [x, y, theta]; ``joints``: one ``... x (N_A-1)``
    array per robot."""
    object_pose = np.asarray(object_pose, float)
    T_obj = se2(object_pose[..., 0], object_pose[..., 1], object_pose[..., 2])
    robots = tuple(robot_frames(r, T_obj, np.asarray(q, float))
                   for r, q in zip(scenario.robots, joints))
    return SystemFrames(object=T_obj, robots=robots)


def base_pose(robot: Robot, object_pose, q) -> np.ndarray:
    """[x, y, yaw] of the robot's base in the world, given the object pose and its joints."""
    object_pose = np.asarray(object_pose, float)
    T_obj = se2(object_pose[..., 0], object_pose[..., 1], object_pose[..., 2])
    return pose_of(robot_frames(robot, T_obj, q).base)
