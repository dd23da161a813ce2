"""The N independent control laws on the full dynamics (MuJoCo, rigid grasps
as welds), without ROS: the closed-loop check of the controller."""
from __future__ import annotations

from dataclasses import dataclass, field


from transport_common.plan import CellPlan
from transport_common.scenario import Scenario
from transport_robot.controller import RobotController
from transport_sim.physics import Simulation


@dataclass
class Trace:
    """What happened: per control step the time, the object pose, every
    robot's cell, and the steps where the state left the active cell."""

    t: list = field(default_factory=list)
    pose: list = field(default_factory=list)
    cells: list = field(default_factory=list)
    joints: list = field(default_factory=list)
    violations: list = field(default_factory=list)
    announcements: list = field(default_factory=list)
    max_grasp_violation: float = 0.0


def run(scenario: Scenario, plan: CellPlan, duration: float, period: float = 0.005,
        clock_offsets=None, start=None, restart=None
        ) -> tuple[Trace, list[RobotController], Simulation]:
    """Simulate ``duration`` s; each robot sees only the object's state and its own.
    ``restart=(t, k)``: at time t robot k's controller is replaced by a fresh one
    that knows only the plan and the others' latest announcements (a rebooted node)."""
    sim = Simulation(scenario)
    if start is not None:
        sim.reset(start)
    ctrls = [RobotController(scenario, plan, k) for k in range(scenario.n_robots)]
    offsets = clock_offsets or [0.0] * scenario.n_robots
    steps = int(round(period / 0.001))
    trace = Trace()
    while sim.time < duration:
        t = sim.time
        if restart is not None and t >= restart[0]:
            k = restart[1]
            ctrls[k] = RobotController(scenario, plan, k)
            for _, j, cell in trace.announcements:
                if j != k:
                    ctrls[k].receive_ready(j, cell, t - 1.0)  # long since in effect
            restart = None
        obj = sim.object_state()
        outs = []
        for k, c in enumerate(ctrls):
            rs = sim.robot_state(k)
            outs.append(c.step(t + offsets[k], obj.pose, obj.twist, rs.position, rs.velocity,
                               stamp=t))
        for k, o in enumerate(outs):
            if o.announce is not None:
                trace.announcements.append((t, k, o.announce))
                for c in ctrls:
                    c.receive_ready(k, o.announce, t)
        cells = [o.cell for o in outs]
        joints = tuple(tuple(sim.robot_state(k).position[3:]) for k in range(scenario.n_robots))
        if len(set(cells)) == 1 and not plan.cells[cells[0]].contains(*obj.pose, joints):
            trace.violations.append((t, cells[0], tuple(obj.pose), joints))
        trace.t.append(t)
        trace.pose.append(obj.pose.copy())
        trace.cells.append(cells)
        trace.joints.append(joints)
        sim.step([o.effort for o in outs], steps)
        trace.max_grasp_violation = max(trace.max_grasp_violation, sim.grasp_violation())
    return trace, ctrls, sim
