"""The N robot agents (transport_robot/agent.py, the nodes' own behaviour) on
the full dynamics in one process (MuJoCo, rigid grasps as welds), without
ROS: the closed-loop check of the controller, and the harness of the
robustness benchmark.

Each robot sees only the object's state and its own, through a measurement
channel that can be faulty (``MeasurementFaults``): every measurement late by
a fixed delay, lost with a probability (the robot then holds its last
command, as a real-time simulator or a motor driver would), or noisy. A
robot can also be stopped for a while (``Freeze``: a SIGSTOPped node, its
drives braked by the simulator's watchdog). The robots' ready announcements
reach the others at once (they are rare and reliable).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from transport_common.parameters import node_defaults
from transport_common.plan import CellPlan
from transport_common.scenario import Scenario
from transport_robot.agent import MeasuredState, Reason, RobotAgent
from transport_robot.controller import ROBOT_PARAMETERS, ControlGains
from transport_sim.mjcf import TIMESTEP
from transport_sim.physics import CommandBuffer, SafetyMonitor, Simulation
from transport_system.metrics import at_goal, internal_force

DIVERGED = 1e4  # N of internal force: the run has blown up, stop it
SIM_PARAMETERS = node_defaults('sim')
# The simulator node's watchdog (config/parameters.yaml, sim): a robot whose
# last command is older than COMMAND_TIMEOUT s has its drives braked at
# DRIVE_BRAKE_RATE 1/s until its next command arrives.
COMMAND_TIMEOUT: float = SIM_PARAMETERS['command_timeout']
DRIVE_BRAKE_RATE: float = SIM_PARAMETERS['drive_brake_rate']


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
    robot's cell and joints; the physics steps (every one, as the simulator
    node checks them) where the true state left the cell all robots
    executed, as (t, cell, pose, joints); the announcements (t, robot, cell); the team brakes'
    starts (t, robot: the first of a run of brakes for the object's mismatch,
    docs/method.md "Team brake"); the largest weld violation (m) and internal
    force (N); the first time at the goal (s)."""

    t: list = field(default_factory=list)
    pose: list = field(default_factory=list)
    twist: list = field(default_factory=list)
    internal: list = field(default_factory=list)   # N, at the end of each control period
    cells: list = field(default_factory=list)
    joints: list = field(default_factory=list)
    violations: list = field(default_factory=list)
    announcements: list = field(default_factory=list)
    team_brakes: list = field(default_factory=list)
    max_grasp_violation: float = 0.0
    max_internal_force: float = 0.0
    goal_time: float | None = None
    outside_funnel: int = 0          # controller steps that found the state outside its funnel
    brakes: int = 0                  # commands that were a brake, not the law
    collisions: int = 0              # contact onsets (the simulator's safety monitor)
    diverged: bool = False           # the physics blew up (internal force beyond DIVERGED)


@dataclass
class _Measurement:
    t: float
    pose: np.ndarray
    twist: np.ndarray
    z: list
    dz: list


def _check_between(cell, index: int, states: list[_Measurement], n: int,
                   trace: Trace) -> None:
    """Record the states (physics steps between two control steps) that lie
    outside ``cell`` (plan cell ``index``, the one every robot executes): the
    control steps' own states are checked as they are taken, so with a
    control period of several physics steps every step is still checked, as
    the simulator node does."""
    if not states:
        return
    poses = np.array([m.pose for m in states])
    joints = {k: np.array([m.z[k][3:] for m in states]) for k in range(n)}
    for m, inside in zip(states, cell.contains_states(poses, joints)):
        if not inside:
            trace.violations.append((m.t, index, tuple(m.pose),
                                     tuple(tuple(m.z[k][3:]) for k in range(n))))


def measure(sim: Simulation, n: int) -> _Measurement:
    """The simulated state now: the object's, and the n robots' joints."""
    obj = sim.object_state()
    states = [sim.robot_state(k) for k in range(n)]
    return _Measurement(sim.time, obj.pose.copy(), obj.twist.copy(),
                        [s.position.copy() for s in states], [s.velocity.copy() for s in states])


def _internal_force(sim: Simulation, n: int) -> float:
    return float(internal_force(np.array([w[:2] for w in sim.grasp_wrenches()])).max())


def make_agents(scenario: Scenario, plan: CellPlan, gains: ControlGains,
            max_state_age: float) -> list[RobotAgent]:
    """The scenario's robot agents, each executing ``plan`` from its start."""
    agents = []
    for k in range(scenario.n_robots):
        agent = RobotAgent(scenario, k, gains, max_state_age)
        agent.consider_plan(plan)
        agent.adopt(agent.prepare(plan))
        agents.append(agent)
    return agents


def _restarted(scenario, plan, k, gains, max_state_age, announcements, t) -> RobotAgent:
    """A fresh agent for robot k, knowing the plan and the others' latest
    announcements (long since in effect), as a rebooted node would."""
    agent = RobotAgent(scenario, k, gains, max_state_age)
    agent.consider_plan(plan)
    for _, j, cell in announcements:
        if j != k:
            agent.receive_ready(j, cell, t - 1.0)
    agent.adopt(agent.prepare(plan))
    return agent


@dataclass(frozen=True)
class Freeze:
    """Robot ``robot`` gets no state and sends no command for ``duration`` s
    from ``start`` s (a SIGSTOPped node); its last command is held for
    COMMAND_TIMEOUT s, then its drives brake until its first command after
    the stop, as the simulator node's watchdog does."""

    start: float
    duration: float
    robot: int

    def frozen(self, t: float) -> bool:
        return self.start <= t < self.start + self.duration


def run(scenario: Scenario, plan: CellPlan, duration: float, period: float = 0.001,
        clock_offsets=None, start=None, restart=None, freeze: Freeze | None = None,
        faults: MeasurementFaults = MeasurementFaults(), stop_at_goal: bool = False,
        gains: ControlGains | None = None, max_state_age: float | None = None
        ) -> tuple[Trace, list[RobotAgent], Simulation]:
    """Simulate ``duration`` s with a control step every ``period`` s (the
    physics at 1 ms, each command held until the next step).
    ``clock_offsets``: each robot's clock offset (s); ``start``: a start
    Configuration; ``restart=(t, k)``: at time t robot k's agent is replaced
    by a fresh one knowing only the plan and the others' latest announcements
    (a rebooted node); ``freeze``: a robot stopped for a while (``Freeze``);
    ``stop_at_goal``: end at the first state at the goal;
    ``gains`` (default: config/parameters.yaml's) and ``max_state_age`` (s)
    as the robot node's parameters."""
    gains = gains or ControlGains.from_parameters()
    if max_state_age is None:
        max_state_age = ROBOT_PARAMETERS['max_state_age']
    sim = Simulation(scenario)
    if start is not None:
        sim.reset(start)
    n = scenario.n_robots
    agents = make_agents(scenario, plan, gains, max_state_age)
    offsets = clock_offsets or [0.0] * n
    steps = int(round(period / TIMESTEP))
    lag = int(round(faults.delay / TIMESTEP))
    rng = np.random.default_rng(faults.seed)
    history: list[_Measurement] = []        # the last lag + 1 physics steps' states
    # Every effort goes through the simulator node's own watchdog: a stopped
    # robot's drives brake from COMMAND_TIMEOUT after its last command until
    # its next one, not until the stop's nominal end (which applied its
    # 300 ms old command for the rest of that control period).
    team_braking = [False] * n
    drives = CommandBuffer([3 + r.n_joints for r in scenario.robots], COMMAND_TIMEOUT)
    trace = Trace()
    monitor = SafetyMonitor()
    while sim.time < duration - 1e-9:
        t = sim.time
        if restart is not None and t >= restart[0]:
            k = restart[1]
            agents[k] = _restarted(scenario, plan, k, gains, max_state_age,
                                   trace.announcements, t)
            restart = None
        if not history:
            history.append(measure(sim, n))
        seen = history[0]                       # what the robots see: delay s old
        for k, agent in enumerate(agents):
            if freeze is not None and freeze.robot == k and freeze.frozen(t):
                continue                        # stopped: it sees nothing, sends nothing
            if faults.drop and rng.random() < faults.drop:
                continue                        # lost: the last command is held
            pose, twist, z, dz = seen.pose, seen.twist, seen.z[k], seen.dz[k]
            if faults.noise:
                s = faults.noise
                pose = pose + rng.normal(0.0, s, 3)
                twist = twist + rng.normal(0.0, 10 * s, 3)
                z = z + rng.normal(0.0, s, z.shape)
                dz = dz + rng.normal(0.0, 10 * s, dz.shape)
            answer = agent.answer(MeasuredState(seen.t, pose, twist, z, dz), now=t,
                                  t=seen.t + offsets[k])
            if answer is None:
                continue
            drives.put(k, answer.command.effort, seen.t, t)
            if answer.command.reason is Reason.OUTSIDE:
                trace.outside_funnel += 1
            if not answer.command.is_control:
                trace.brakes += 1
            mismatch = answer.command.reason is Reason.MISMATCH
            if mismatch and not team_braking[k]:
                trace.team_brakes.append((t, k))
            team_braking[k] = mismatch
            if answer.announce is not None:
                trace.announcements.append((seen.t, k, answer.announce))
                for other in agents:
                    other.receive_ready(k, answer.announce, seen.t)
        cells = [a.cell for a in agents]
        now = history[-1]
        joints = tuple(tuple(now.z[k][3:]) for k in range(n))
        x, y, theta = now.pose
        if len(set(cells)) == 1 and not plan.cells[cells[0]].contains(x, y, theta, joints):
            trace.violations.append((t, cells[0], tuple(now.pose), joints))
        trace.t.append(t)
        trace.pose.append(now.pose)
        trace.twist.append(now.twist)
        trace.cells.append(cells)
        trace.joints.append(joints)
        if trace.goal_time is None and cells == [len(plan.cells) - 1] * n \
                and at_goal(now.pose, now.twist, scenario.goal_object)[0]:
            trace.goal_time = t
            if stop_at_goal:
                break
        between: list[_Measurement] = []        # this period's states before the next step's
        for i in range(steps):
            efforts = [drives.effort(k, sim.time) for k in range(n)]
            sim.step([sim.drive_brake(k, DRIVE_BRAKE_RATE) if e is None else e
                      for k, e in enumerate(efforts)], 1)
            trace.max_grasp_violation = max(trace.max_grasp_violation, sim.grasp_violation())
            internal = _internal_force(sim, n)
            trace.max_internal_force = max(trace.max_internal_force, internal)
            monitor.update(sim.contacts())
            history.append(measure(sim, n))    # every physics step: delays in ms
            if i < steps - 1:
                between.append(history[-1])
        if len(set(cells)) == 1:
            _check_between(plan.cells[cells[0]], cells[0], between, n, trace)
        del history[:-(lag + 1)]
        trace.internal.append(internal)
        trace.collisions = monitor.count
        if not internal < DIVERGED:
            trace.diverged = True
            break
    return trace, agents, sim
