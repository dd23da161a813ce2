"""Benchmark: real-time factor of the headless simulation, 2 and 4 robots.

    ./transport env -- python bench/sim_speed.py [--seconds 10]

For each scenario (open_room: 2 robots, four_robots: 4 robots), in one run:

* physics alone: MuJoCo steps (1 ms) with constant efforts, and the same with
  the safety monitor's contact scan and the grasp diagnostics every control
  period (``--period``, default 1 ms, the paper's 1 kHz; the node's default is
  10 ms) as the node does them;
* with the ROS 2 node: the real ``sim`` executable in lock-step mode, every
  state answered by this script's effort commands over DDS (an isolated
  domain on localhost), so the figure includes the full message round trip.

Real-time factor = simulated seconds / wall seconds (higher is faster).
"""
from __future__ import annotations

import argparse
import functools
import os
import platform
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / 'tests'))


def physics_alone(name: str, seconds: float, period: float, with_diagnostics: bool) -> float:
    from transport_common.scenario import load_scenario
    from transport_sim.physics import SafetyMonitor, Simulation
    s = load_scenario(REPO / 'config' / 'scenarios' / f'{name}.yaml')
    sim = Simulation(s)
    monitor = SafetyMonitor()
    efforts = [np.full(3 + r.n_joints, 0.5) for r in s.robots]
    per = max(1, int(round(period / 0.001)))
    steps = int(seconds / (per * 0.001))
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(efforts, per)
        if with_diagnostics:
            monitor.update(sim.contacts())
            sim.grasp_violation()
            sim.grasp_wrenches()
    return sim.time / (time.perf_counter() - t0)


def with_node(name: str, seconds: float, period: float) -> float:
    import rclpy
    from domain_coordinator import domain_id
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    from ros_harness import executable
    from transport_common.ros.qos import STATE_QOS
    from transport_common.scenario import load_scenario
    s = load_scenario(REPO / 'config' / 'scenarios' / f'{name}.yaml')
    with domain_id() as did:
        env = dict(os.environ, ROS_DOMAIN_ID=str(did), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        proc = subprocess.Popen([executable('sim'), '--ros-args', '-p', f'scenario:={name}', '-p',
                                 'mode:=lockstep', '-p', f'control_period:={period}',
                                 '--log-level', 'warn'], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        ctx = Context()
        rclpy.init(context=ctx, domain_id=did)
        node = Node('sim_speed_driver', context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        pubs = [node.create_publisher(JointState, f'/robot_{k}/effort_command', STATE_QOS)
                for k in range(s.n_robots)]
        latest: dict[str, Any] = {'t': 0.0, 'wall0': None, 't0': None}

        def answer(k, msg):
            t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
            if latest['wall0'] is None:
                latest['wall0'], latest['t0'] = time.perf_counter(), t
            latest['t'] = t
            cmd = JointState(name=list(msg.name), effort=[0.5] * len(msg.name))
            cmd.header.stamp = msg.header.stamp
            pubs[k].publish(cmd)

        for k in range(s.n_robots):
            node.create_subscription(JointState, f'/robot_{k}/joint_states',
                                     functools.partial(answer, k), STATE_QOS)
        deadline = time.monotonic() + 60 + 20 * seconds
        while (latest['t0'] is None or latest['t'] - latest['t0'] < seconds) and \
                time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.01)
        wall = time.perf_counter() - latest['wall0']
        rtf = (latest['t'] - latest['t0']) / wall
        proc.terminate()
        proc.wait(timeout=20)
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        return rtf


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--seconds', type=float, default=10.0, help='simulated time per case')
    parser.add_argument('--period', type=float, default=0.001, help='control period, s')
    args = parser.parse_args()
    print(f'machine: {platform.machine()}, {os.cpu_count()} cores, Python '
          f'{platform.python_version()}; {args.seconds} s simulated per case, a state every '
          f'{args.period * 1000:.0f} ms')
    print('| scenario | robots | physics alone | physics + monitor '
          '| sim node, lock-step over DDS |')
    print('|---|---|---|---|---|')
    for name, n in (('open_room', 2), ('four_robots', 4)):
        a = physics_alone(name, args.seconds, args.period, False)
        b = physics_alone(name, args.seconds, args.period, True)
        c = with_node(name, min(args.seconds, 5.0), args.period)
        print(f'| {name} | {n} | {a:.1f}x | {b:.1f}x | {c:.2f}x |', flush=True)


if __name__ == '__main__':
    main()
