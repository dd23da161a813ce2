"""The MuJoCo simulation of the scenario: state in and out, efforts in,
contacts and grasp diagnostics out. No ROS here.

Frames and units: world frame (REP 103: z up, yaw counter-clockwise), m, rad,
N, N m, s. MuJoCo quaternions are w-x-y-z; this module deals in planar poses
[x, y, yaw] only, so no quaternion leaves it (messages get x-y-z-w ones from
``transport_common.kinematics.yaw_to_quaternion_xyzw``).
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import mujoco
import numpy as np

from transport_common.footprint import body_of_geom, joined_pairs
from transport_common.kinematics import base_pose
from transport_common.scenario import Configuration, Scenario
from transport_sim.mjcf import generate_mjcf, joint_names


@dataclass(frozen=True)
class ObjectState:
    """Object pose [x, y, yaw] (m, rad) and twist [vx, vy, wz] (m/s, rad/s), world frame."""

    pose: np.ndarray
    twist: np.ndarray


@dataclass(frozen=True)
class RobotState:
    """One robot's joints: base x, y, yaw, then its arm joints (m or rad), and
    their velocities."""

    names: tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray


@dataclass(frozen=True)
class ContactReport:
    """A forbidden contact: two bodies (component names, ``wall`` or
    ``obstacle_<i>``), signed distance (m, negative = penetration), point."""

    body1: str
    body2: str
    distance: float
    position: tuple[float, float, float]


@dataclass(frozen=True)
class StateSample:
    """The simulated state at ``time`` (s): the object's, each robot's joints
    and applied efforts, each grasp's wrench on the object ([fx, fy] N world
    frame, tz N m about its centre of mass), the largest grasp residual (m)."""

    time: float
    object: ObjectState
    robots: list[RobotState]
    efforts: list[np.ndarray]
    wrenches: list[np.ndarray]
    grasp_violation: float


class Simulation:
    """The scenario's world in MuJoCo, started at the scenario's start."""

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.model = mujoco.MjModel.from_xml_string(generate_mjcf(scenario))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._obj_q = [m.joint(f'object/{a}').qposadr[0] for a in ('x', 'y', 'yaw')]
        self._obj_v = [m.joint(f'object/{a}').dofadr[0] for a in ('x', 'y', 'yaw')]
        self.joint_names = [tuple(joint_names(scenario, k)) for k in range(scenario.n_robots)]
        self._robot_q = [np.array([m.joint(n).qposadr[0] for n in names])
                         for names in self.joint_names]
        self._robot_v = [np.array([m.joint(n).dofadr[0] for n in names])
                         for names in self.joint_names]
        self._robot_u = [np.array([m.actuator(f'{n}/effort').id for n in names])
                         for names in self.joint_names]
        self._ee_site = [m.site(f'robot_{k}/ee').id for k in range(scenario.n_robots)]
        self._weld = [m.equality(f'robot_{k}/grasp').id for k in range(scenario.n_robots)]
        self._grasps = [tuple(robot.grasp) for robot in scenario.robots]
        self._geom_body = [body_of_geom(m.geom(i).name) for i in range(m.ngeom)]
        joined = joined_pairs(scenario)
        self._allowed = {frozenset(p) for p in joined}
        self.reset(Configuration(*scenario.start_object, joints=scenario.start_joints))

    # ------------------------------------------------------------------ state

    @property
    def time(self) -> float:
        return float(self.data.time)

    def reset(self, config: Configuration) -> None:
        """Place the system at ``config`` at rest, time 0; bases follow from the grasp."""
        mujoco.mj_resetData(self.model, self.data)
        q = self.data.qpos
        q[self._obj_q] = config.object_pose
        for k, robot in enumerate(self.scenario.robots):
            qk = np.asarray(config.joints[k], float)
            bx, by, byaw = base_pose(robot, config.object_pose, qk)
            q[self._robot_q[k]] = np.concatenate([[bx, by, byaw], qk])
        mujoco.mj_forward(self.model, self.data)

    _STATE = mujoco.mjtState.mjSTATE_INTEGRATION

    def snapshot(self) -> np.ndarray:
        """The complete physical state (time, positions, velocities, controls,
        solver warm start): restoring it continues the run exactly."""
        state = np.empty(mujoco.mj_stateSize(self.model, self._STATE))
        mujoco.mj_getState(self.model, self.data, state, self._STATE)
        return state

    def restore(self, state: np.ndarray) -> None:
        """Continue from a ``snapshot()`` of this scenario's simulation."""
        state = np.asarray(state, float)
        if state.shape != (mujoco.mj_stateSize(self.model, self._STATE),):
            raise ValueError(f'a state of {state.size} values, this model needs '
                             f'{mujoco.mj_stateSize(self.model, self._STATE)}')
        mujoco.mj_setState(self.model, self.data, state, self._STATE)
        mujoco.mj_forward(self.model, self.data)

    def step(self, efforts: list[np.ndarray], n_steps: int = 1) -> None:
        """Apply each robot's joint efforts (N, N m; base x, y, yaw, then arm
        joints) for ``n_steps`` physics steps."""
        for k, u in enumerate(efforts):
            self.data.ctrl[self._robot_u[k]] = u
        for _ in range(n_steps):
            mujoco.mj_step(self.model, self.data)

    def object_state(self) -> ObjectState:
        return ObjectState(pose=self.data.qpos[self._obj_q].copy(),
                           twist=self.data.qvel[self._obj_v].copy())

    def robot_state(self, k: int) -> RobotState:
        return RobotState(names=self.joint_names[k],
                          position=self.data.qpos[self._robot_q[k]].copy(),
                          velocity=self.data.qvel[self._robot_v[k]].copy())

    def drive_brake(self, k: int, rate: float) -> np.ndarray:
        """The effort with which robot k's drives brake on their own, without a
        command (a motor driver's watchdog): each joint's velocity damped at
        ``rate`` (1/s) given that joint's own inertia (the mass matrix's
        diagonal, which includes what the joint carries). N or N m."""
        v = self._robot_v[k]
        full = np.zeros((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, self.data, full)
        return -rate * full[v, v] * self.data.qvel[v]

    def applied_effort(self, k: int) -> np.ndarray:
        return self.data.ctrl[self._robot_u[k]].copy()

    # ------------------------------------------------------------ diagnostics

    def grasp_violation(self) -> float:
        """Largest distance (m) between an end effector's contact point and its
        grasp point on the object (the weld's position residual)."""
        x, y, yaw = self.data.qpos[self._obj_q]
        c, s = math.cos(yaw), math.sin(yaw)
        worst = 0.0
        # Scalar arithmetic: this runs at every 1 ms physics step, and numpy's
        # 3x3 products cost 70 us here for two robots against 5 us.
        for site, (gx, gy, _) in zip(self._ee_site, self._grasps):
            hx, hy = self.data.site_xpos[site][:2]
            worst = max(worst, math.hypot(hx - (x + c * gx - s * gy), hy - (y + s * gx + c * gy)))
        return worst

    def grasp_wrenches(self) -> list[np.ndarray]:
        """Each robot's [fx, fy, tz]: the force (N, world frame) and torque
        about the object's centre of mass (N m) its grasp applies to the object."""
        d = self.data
        n = d.nefc
        # The welds' generalized forces J^T f, read on the object's x, y, yaw dofs.
        J = d.efc_J[:n * self.model.nv].reshape(n, self.model.nv)[:, self._obj_v]
        weld_rows = d.efc_type[:n] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        ids = d.efc_id[:n]
        force = d.efc_force[:n]
        return [J[rows].T @ force[rows] for rows in (weld_rows & (ids == w) for w in self._weld)]

    def sample(self) -> StateSample:
        """The state now, as numbers: what the node publishes and records."""
        return StateSample(time=self.time, object=self.object_state(),
                           robots=[self.robot_state(k) for k in range(len(self._weld))],
                           efforts=[self.applied_effort(k) for k in range(len(self._weld))],
                           wrenches=self.grasp_wrenches(),
                           grasp_violation=self.grasp_violation())

    def contacts(self) -> list[ContactReport]:
        """Contacts between the system and walls or obstacles, and between
        parts that must not overlap (touching counts: distance <= 0)."""
        out = []
        d = self.data
        for i in range(d.ncon):
            c = d.contact[i]
            if c.dist > 0.0:
                continue  # within the detection margin, not touching
            a, b = self._geom_body[c.geom1], self._geom_body[c.geom2]
            if frozenset((a, b)) in self._allowed or a == b:
                continue
            x, y, z = (float(v) for v in c.pos)
            out.append(ContactReport(a, b, float(c.dist), (x, y, z)))
        return out


class SafetyMonitor:
    """Counts forbidden contacts: a pair of bodies in contact counts once per
    onset (the step it starts touching), however long it persists."""

    def __init__(self):
        self.count = 0
        self._active: set[frozenset[str]] = set()

    def update(self, contacts: list[ContactReport]) -> list[ContactReport]:
        now = {frozenset((c.body1, c.body2)) for c in contacts}
        self.count += len(now - self._active)
        self._active = now
        return contacts


class CommandBuffer:
    """Each robot's effort commands with their arrival times. A command
    answering the state of time ``stamp`` takes effect at ``stamp + delay``
    (simulated time; ``effort``), as a drive with a synchronous cycle applies
    it at a fixed instant whatever its transport took: the robots compute it
    for that instant (their ``command_lead``), so their commands for one
    instant take effect together. One that comes later takes effect at
    once. If the latest command arrived more than ``timeout`` s ago (on the
    clock ``put`` and ``effort`` are given: the simulator's), or none has,
    the robot is stale: ``effort`` returns None for it (the
    simulator then brakes that robot's drives)."""

    #: commands held per robot until their instant (a flood cannot grow it)
    HELD = 16

    def __init__(self, sizes: list[int], timeout: float, delay: float = 0.0):
        self.timeout = timeout
        self.delay = delay
        self._effort: list[np.ndarray] = [np.zeros(n) for n in sizes]   # the latest
        self._stamp: list[float | None] = [None] * len(sizes)   # state time it answers
        self._arrival = [-math.inf] * len(sizes)
        self._held: list[deque] = [deque(maxlen=self.HELD) for _ in sizes]   # (stamp, effort)
        self._in_force: list[np.ndarray | None] = [None] * len(sizes)
        self._in_force_stamp = [-math.inf] * len(sizes)

    def put(self, k: int, effort: np.ndarray, stamp: float, now: float) -> bool:
        """Store robot k's command (answering the state of time ``stamp``).
        False (and ignored) if it has the wrong size or is not finite."""
        effort = np.asarray(effort, float)
        if effort.shape != self._effort[k].shape or not np.all(np.isfinite(effort)):
            return False
        self._effort[k] = effort
        self._stamp[k] = stamp
        self._arrival[k] = now
        held = self._held[k]
        if held and stamp <= held[-1][0]:   # a second answer (a stop) replaces the first
            while held and stamp <= held[-1][0]:
                held.pop()
        if stamp <= self._in_force_stamp[k]:
            self._in_force[k], self._in_force_stamp[k] = effort, stamp   # its instant is past
        else:
            held.append((stamp, effort))
        return True

    def effort(self, k: int, now: float, t: float = math.inf) -> np.ndarray | None:
        """Robot k's effort in force at simulated time ``t`` (s; default: its
        latest command) given the wall time ``now``; None if stale."""
        if now - self._arrival[k] > self.timeout:
            return None
        held = self._held[k]
        while held and (held[0][0] + self.delay <= t + 1e-9 or self._in_force[k] is None):
            # (The first command takes effect at once: nothing was in force before it.)
            self._in_force_stamp[k], self._in_force[k] = held.popleft()
        effort = self._in_force[k]
        assert effort is not None   # a command arrived (not stale), so one is in force
        return effort.copy()

    def answer(self, k: int) -> np.ndarray:
        """Robot k's latest command, whatever its age (lock-step stepping)."""
        return self._effort[k].copy()

    def stale(self, now: float) -> list[int]:
        return [k for k in range(len(self._effort)) if now - self._arrival[k] > self.timeout]

    def answered_by(self, k: int, stamp: float) -> bool:
        """Whether robot k has already sent its command for the state at ``stamp``."""
        answered = self._stamp[k]
        return answered is not None and abs(answered - stamp) < 1e-9

    def answered(self, stamp: float) -> bool:
        """Whether every robot has sent its command for the state at ``stamp``."""
        return all(s is not None and abs(s - stamp) < 1e-9 for s in self._stamp)

    def missing(self, stamp: float) -> list[int]:
        return [k for k, s in enumerate(self._stamp) if s is None or abs(s - stamp) >= 1e-9]

    def never_sent(self) -> list[int]:
        """The robots no command has come from yet (still preparing the plan)."""
        return [k for k, s in enumerate(self._stamp) if s is None]
