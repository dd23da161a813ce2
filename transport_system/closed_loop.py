"""The N independent controllers on the full dynamics in one process (MuJoCo,
rigid grasps as welds), without ROS: the closed-loop check of the controller,
and the harness of the robustness benchmark.

Each robot sees only the object's state and its own, through a measurement
channel that can be faulty (``MeasurementFaults``): every measurement late by
a fixed delay, lost with a probability (the robot then holds its last
command, as a real-time simulator or a motor driver would), or noisy. The
robots' ready announcements reach the others at once (they are rare and
reliable).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from transport_common.plan import CellPlan
from transport_common.scenario import Scenario
from transport_robot.controller import RobotController
from transport_robot.ppc import OutsideFunnel
from transport_sim.mjcf import TIMESTEP
from transport_sim.physics import SafetyMonitor, Simulation
from transport_system.metrics import at_goal, internal_force


DIVERGED = 1e4  # N of internal force: the run has blown up, stop it


@dataclass(frozen=True)
class MeasurementFaults:
    """``delay`` s of every measurement; ``drop``: probability that a robot
    gets no new measurement at a control step; ``noise``: standard deviation
    of Gaussian noise on positions (m) and angles (rad), ten times that on
    velocities (m/s, rad/s); ``seed`` of the random generator."""

    delay: float = 0.0
    drop: float = 0.0
    noise: float = 0.0
    seed: int = 0


@dataclass
class Trace:
    """What happened: per control step the time, the object pose, every
    robot's cell and joints; the steps where the true state left the cell all
    robots executed; the announcements (t, robot, cell); the largest weld
    violation (m) and internal force (N); the first time at the goal (s)."""

    t: list = field(default_factory=list)
    pose: list = field(default_factory=list)
    cells: list = field(default_factory=list)
    joints: list = field(default_factory=list)
    violations: list = field(default_factory=list)
    announcements: list = field(default_factory=list)
    max_grasp_violation: float = 0.0
    max_internal_force: float = 0.0
    goal_time: float | None = None
    outside_funnel: int = 0          # controller steps that found the state outside its funnel
    collisions: int = 0              # contact onsets (the simulator's safety monitor)
    diverged: bool = False           # the physics blew up (internal force beyond DIVERGED)


@dataclass
class _Measurement:
    t: float
    pose: np.ndarray
    twist: np.ndarray
    z: list
    dz: list


def _measure(sim: Simulation, n: int) -> _Measurement:
    obj = sim.object_state()
    states = [sim.robot_state(k) for k in range(n)]
    return _Measurement(sim.time, obj.pose.copy(), obj.twist.copy(),
                        [s.position.copy() for s in states], [s.velocity.copy() for s in states])


def _internal_force(sim: Simulation, n: int) -> float:
    return float(internal_force([sim.grasp_wrench(k)[:2] for k in range(n)]).max())


def run(scenario: Scenario, plan: CellPlan, duration: float, period: float = 0.001,
        clock_offsets=None, start=None, restart=None,
        faults: MeasurementFaults = MeasurementFaults(), stop_at_goal: bool = False
        ) -> tuple[Trace, list[RobotController], Simulation]:
    """Simulate ``duration`` s with a control step every ``period`` s.
    ``clock_offsets``: each robot's clock offset (s); ``start``: a start
    Configuration; ``restart=(t, k)``: at time t robot k's controller is
    replaced by a fresh one knowing only the plan and the others' latest
    announcements (a rebooted node); ``stop_at_goal``: end at the first state
    at the goal."""
    sim = Simulation(scenario)
    if start is not None:
        sim.reset(start)
    n = scenario.n_robots
    ctrls = [RobotController(scenario, plan, k) for k in range(n)]
    offsets = clock_offsets or [0.0] * n
    steps = int(round(period / TIMESTEP))
    lag = int(round(faults.delay / period))
    rng = np.random.default_rng(faults.seed)
    history: list[_Measurement] = []
    efforts = [np.zeros(3 + r.n_joints) for r in scenario.robots]
    trace = Trace()
    monitor = SafetyMonitor()
    while sim.time < duration - 1e-9:
        t = sim.time
        if restart is not None and t >= restart[0]:
            k = restart[1]
            ctrls[k] = RobotController(scenario, plan, k)
            for _, j, cell in trace.announcements:
                if j != k:
                    ctrls[k].receive_ready(j, cell, t - 1.0)  # long since in effect
            restart = None
        history.append(_measure(sim, n))
        del history[:-(lag + 1)]
        seen = history[0]                       # what the robots see: lag steps old
        cells = []
        for k, c in enumerate(ctrls):
            if faults.drop and rng.random() < faults.drop:
                cells.append(c.cell)
                continue                        # lost: the last command is held
            pose, twist, z, dz = seen.pose, seen.twist, seen.z[k], seen.dz[k]
            if faults.noise:
                s = faults.noise
                pose = pose + rng.normal(0.0, s, 3)
                twist = twist + rng.normal(0.0, 10 * s, 3)
                z = z + rng.normal(0.0, s, z.shape)
                dz = dz + rng.normal(0.0, 10 * s, dz.shape)
            try:
                out = c.step(seen.t + offsets[k], pose, twist, z, dz, stamp=seen.t)
            except OutsideFunnel:
                trace.outside_funnel += 1       # as the node: zero effort
                efforts[k] = np.zeros_like(efforts[k])
                cells.append(c.cell)
                continue
            efforts[k] = out.effort
            cells.append(out.cell)
            if out.announce is not None:
                trace.announcements.append((seen.t, k, out.announce))
                for other in ctrls:
                    other.receive_ready(k, out.announce, seen.t)
        now = history[-1]
        joints = tuple(tuple(now.z[k][3:]) for k in range(n))
        if len(set(cells)) == 1 and not plan.cells[cells[0]].contains(*now.pose, joints):
            trace.violations.append((t, cells[0], tuple(now.pose), joints))
        trace.t.append(t)
        trace.pose.append(now.pose)
        trace.cells.append(cells)
        trace.joints.append(joints)
        if trace.goal_time is None and cells == [len(plan.cells) - 1] * n \
                and at_goal(now.pose, now.twist, scenario.goal_object)[0]:
            trace.goal_time = t
            if stop_at_goal:
                break
        sim.step(efforts, steps)
        trace.max_grasp_violation = max(trace.max_grasp_violation, sim.grasp_violation())
        internal = _internal_force(sim, n)
        trace.max_internal_force = max(trace.max_internal_force, internal)
        monitor.update(sim.contacts())
        trace.collisions = monitor.count
        if not internal < DIVERGED:
            trace.diverged = True
            break
    return trace, ctrls, sim
