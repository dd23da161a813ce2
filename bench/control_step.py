"""Benchmark: one robot's control step (the robot agent the node runs: map,
governor, PPC, dynamics) on the warehouse plan, and the one-off cost of
preparing the cells.

    ./transport env -- python bench/control_step.py [--steps 3000]

The plan is the warehouse's (planned first, not timed). The steps are taken
along a real closed-loop run on the MuJoCo simulation (robot 0's agent;
robot 1's runs too, untimed, so the team moves as it would). Prints the
median and 99th percentile of robot 0's step, and the preparation time (one
harmonic map per cell).
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from transport_common.scenario import load_scenario
from transport_planner.decomposition import PlannerConfig, plan_scenario
from transport_robot.agent import MeasuredState, RobotAgent
from transport_sim.physics import Simulation

REPO = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--steps', type=int, default=3000)
    args = parser.parse_args()
    s = load_scenario(REPO / 'config' / 'scenarios' / 'warehouse.yaml')
    plan = plan_scenario(s, PlannerConfig()).plan
    agents = [RobotAgent(s, k) for k in range(s.n_robots)]
    t0 = time.perf_counter()
    for agent in agents:
        agent.consider_plan(plan)
        agent.adopt(agent.prepare(plan))
    prepare = (time.perf_counter() - t0) / s.n_robots
    sim = Simulation(s)
    times = []
    for _ in range(args.steps):
        obj = sim.object_state()
        answers = []
        for k, agent in enumerate(agents):
            rs = sim.robot_state(k)
            state = MeasuredState(sim.time, obj.pose, obj.twist, rs.position, rs.velocity)
            t1 = time.perf_counter()
            answer = agent.answer(state, now=sim.time)
            assert answer is not None   # a prepared plan and a new stamp: always answered
            if k == 0:
                times.append(time.perf_counter() - t1)
            answers.append(answer)
        for k, a in enumerate(answers):
            if a.announce is not None:
                for agent in agents:
                    agent.receive_ready(k, a.announce, sim.time)
        sim.step([a.command.effort for a in answers], 1)
    ms = np.array(times) * 1e3
    print(f'machine: {platform.machine()}, {os.cpu_count()} cores, Python '
          f'{platform.python_version()}; warehouse plan: {len(plan.cells)} cells, '
          f'{args.steps} steps at 1 kHz')
    print(f'control step: median {statistics.median(ms):.3f} ms, 99th percentile '
          f'{np.percentile(ms, 99):.3f} ms')
    print(f'preparing the plan (one harmonic map per cell): {prepare * 1e3:.0f} ms per robot')


if __name__ == '__main__':
    main()
