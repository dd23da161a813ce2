"""Rigid-body dynamics of one mobile manipulator, from Pinocchio.

The model is built from the scenario's robot description, never from
hand-derived matrices: a planar holonomic base (prismatic x, prismatic y,
revolute z from the world), link 1 rigid on the base at the mount, then one
revolute-z or prismatic-x joint per arm joint at the end of the previous
link, as the scenario format's kinematics say. Masses and inertias are placed
as in ``transport_common.bodies`` (the simulator uses the same), so that the
controller's model is the simulated robot (the paper's Assumption 1).

Coordinates: ``z = [x_base, y_base, yaw_base, q_1, ...]`` (m, rad), world
frame; gravity is zero (the motion is horizontal, so gravity does no work).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from transport_common.bodies import link_inertia, origin_inertia, spatial_inertia_diag
from transport_common.scenario import Robot


def _se3(x: float, y: float, yaw: float) -> pin.SE3:
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return pin.SE3(R, np.array([x, y, 0.0]))


def _inertia(mass: float, com, izz: float) -> pin.Inertia:
    return pin.Inertia(mass, np.array([com[0], com[1], 0.0]), np.diag(spatial_inertia_diag(izz)))


@dataclass
class RobotDynamics:
    """M(z), C(z, ż) ż + G(z) and the end-effector Jacobian of one robot."""

    model: pin.Model
    data: pin.Data
    ee_frame: int

    def mass_matrix(self, z: np.ndarray) -> np.ndarray:
        """Joint-space inertia M(z), (3+n) x (3+n)."""
        M = pin.crba(self.model, self.data, np.asarray(z, float))
        return np.triu(M) + np.triu(M, 1).T

    def bias(self, z: np.ndarray, dz: np.ndarray) -> np.ndarray:
        """C(z, ż) ż + G(z) (G = 0 here)."""
        return pin.nonLinearEffects(self.model, self.data, np.asarray(z, float),
                                    np.asarray(dz, float)).copy()

    def ee_jacobian(self, z: np.ndarray) -> np.ndarray:
        """3 x (3+n) Jacobian of the end effector's [vx, vy, wz] (world frame,
        velocity of the contact point)."""
        z = np.asarray(z, float)
        pin.computeJointJacobians(self.model, self.data, z)
        pin.updateFramePlacements(self.model, self.data)
        J = pin.getFrameJacobian(self.model, self.data, self.ee_frame,
                                 pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return J[[0, 1, 5], :].copy()

    def ee_pose(self, z: np.ndarray) -> np.ndarray:
        """[x, y, yaw] of the end-effector contact frame in the world."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(z, float))
        T = self.data.oMf[self.ee_frame]
        return np.array([T.translation[0], T.translation[1],
                         np.arctan2(T.rotation[1, 0], T.rotation[0, 0])])


def robot_dynamics(robot: Robot) -> RobotDynamics:
    """The Pinocchio model of ``robot`` (see the module docstring)."""
    model = pin.Model()
    model.gravity = pin.Motion.Zero()
    j = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), 'base_x')
    j = model.addJoint(j, pin.JointModelPY(), pin.SE3.Identity(), 'base_y')
    j = model.addJoint(j, pin.JointModelRZ(), pin.SE3.Identity(), 'base_yaw')
    bi = origin_inertia(robot.base.mass, robot.base.inertia)
    model.appendBodyToJoint(j, _inertia(bi.mass, bi.com, bi.izz), pin.SE3.Identity())
    link_frame = _se3(*robot.arm.mount)  # link 1 in the frame of the current joint
    for i, link in enumerate(robot.arm.links):
        if i > 0:
            joint = robot.arm.joints[i - 1]
            kind = pin.JointModelRZ() if joint.revolute else pin.JointModelPX()
            j = model.addJoint(j, kind, link_frame, f'joint_{i}')
            link_frame = pin.SE3.Identity()
        li = link_inertia(link)
        model.appendBodyToJoint(j, _inertia(li.mass, li.com, li.izz), link_frame)
        if i < len(robot.arm.links) - 1:
            link_frame = link_frame * _se3(link.length, 0.0, 0.0)
    ee = link_frame * _se3(robot.arm.links[-1].length, 0.0, 0.0)
    frame = model.addFrame(pin.Frame('ee', j, ee, pin.FrameType.OP_FRAME))
    return RobotDynamics(model=model, data=model.createData(), ee_frame=frame)
