"""Benchmark: the wire attacks of docs/robustness.md ("Hostile inputs")
against whole runs, with the figures of each.

    ./transport env -- python bench/attacks.py [--scenario open_room] [--rows ROW ...]

Each row runs ``./transport run SCENARIO --domain-id D`` (lock-step) and
starts an attacker node in that domain, a separate rclpy participant in this
process, as soon as the run's nodes are up (the run refuses a domain that
already has participants). The attacker acts on every object state it hears
between ``--start`` and ``--start + --duration`` s of simulated time (so the
attack is tied to the run's steps, not to this machine's speed); then the
run's ``metrics.json`` gives the row: outcome, collisions, invariance
violations, the largest internal force and the simulated time. Prints a
markdown table; ``none`` is the run without an attacker. ``ready_whole_run``
attacks from the first state to the last: the plausible flood and exact
replays of the robots' own (authenticated) announcements.
"""
from __future__ import annotations

import argparse
import copy
import json
import math
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
ROWS = ('none', 'effort_flood', 'odom_teleport', 'joints_permuted', 'joints_wrong_length',
        'ready_flood', 'ready_plausible', 'ready_whole_run', 'second_plan', 'later_plan')
WHOLE_RUN = ('ready_whole_run',)   # rows that attack from the first state to the last


class Attacker:
    """One attack: ``on_state`` is called for every object state in the window."""

    def __init__(self, node, row: str):
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import JointState

        from transport_common.ros.qos import PLAN_QOS, READY_PUB_QOS, STATE_QOS
        from transport_msgs.msg import CellPlan, Ready
        self.node, self.row = node, row
        self.rng = random.Random(7)
        self.plan = None
        self.joints = None
        self.heard: list = []   # the robots' own announcements (signed), for replays
        self.done = False
        node.create_subscription(CellPlan, '/plan', self._keep_plan, PLAN_QOS)
        node.create_subscription(Ready, '/ready', lambda m: self.heard.append(m) if m.auth
                                 else None, READY_PUB_QOS)
        node.create_subscription(JointState, '/robot_0/joint_states',
                                 lambda m: setattr(self, 'joints', m), STATE_QOS)
        self.effort_pub = node.create_publisher(JointState, '/robot_0/effort_command', STATE_QOS)
        self.odom_pub = node.create_publisher(Odometry, '/object/odom', STATE_QOS)
        self.joints_pub = node.create_publisher(JointState, '/robot_0/joint_states', STATE_QOS)
        self.ready_pub = node.create_publisher(Ready, '/ready', READY_PUB_QOS)
        self.plan_pub = node.create_publisher(CellPlan, '/plan', PLAN_QOS)

    def _keep_plan(self, msg) -> None:
        if self.plan is None:
            self.plan = msg

    def on_state(self, odom) -> None:
        getattr(self, f'_{self.row}')(odom)

    def _none(self, odom) -> None:
        pass

    def _effort_flood(self, odom) -> None:
        from sensor_msgs.msg import JointState
        cmd = JointState(name=['base_x', 'base_y', 'base_yaw', 'joint_1'], effort=[1e6] * 4)
        cmd.header.stamp = odom.header.stamp
        self.effort_pub.publish(cmd)

    def _odom_teleport(self, odom) -> None:
        for _ in range(2):   # 200 Hz against the simulator's 100
            forged = copy.deepcopy(odom)
            forged.pose.pose.position.x += 1.0
            self.odom_pub.publish(forged)

    def _joints_permuted(self, odom) -> None:
        if self.joints is not None:
            js = copy.deepcopy(self.joints)
            js.name = list(reversed(js.name))
            self.joints_pub.publish(js)

    def _joints_wrong_length(self, odom) -> None:
        if self.joints is not None:
            js = copy.deepcopy(self.joints)
            js.position = list(js.position)[:-1]
            self.joints_pub.publish(js)

    def _ready_flood(self, odom, plausible: bool = False) -> None:
        """1 kHz of random announcements: robots 0-3, cells 0-8, stamps far
        ahead of the states or before the plan (``plausible``: stamps in the
        past of the run, which no rule can tell from a robot's own)."""
        from transport_common.ros.interfaces import stamp_from_seconds, stamp_seconds
        from transport_msgs.msg import Ready
        now = stamp_seconds(odom.header.stamp)
        for _ in range(10):
            if plausible:
                stamp = self.rng.uniform(0.0, now)
            else:
                stamp = now + self.rng.uniform(2.0, 100.0) if self.rng.random() < 0.5 \
                    else -self.rng.uniform(1.0, 100.0)
            msg = Ready(plan_id=0, robot_id=self.rng.randrange(0, 4),
                        cell_index=self.rng.randrange(0, 9))
            if stamp >= 0.0:
                msg.stamp = stamp_from_seconds(stamp)
            else:   # before the plan (Time.sec is signed)
                msg.stamp.sec = int(math.floor(stamp))
            self.ready_pub.publish(msg)

    def _ready_plausible(self, odom) -> None:
        self._ready_flood(odom, plausible=True)

    def _ready_whole_run(self, odom) -> None:
        """Through the whole transport: the plausible flood, and exact copies
        (authenticator and all) of the robots' latest announcements."""
        self._ready_flood(odom, plausible=True)
        for msg in self.heard[-4:]:
            self.ready_pub.publish(msg)

    def _second_plan(self, odom, plan_id: int = 0) -> None:
        if self.done or self.plan is None:
            return
        forged = copy.deepcopy(self.plan)
        forged.plan_id = plan_id
        for poly in forged.cells[0].region:
            poly.outer.x = [v + 1.0 for v in poly.outer.x]
        self.plan_pub.publish(forged)
        self.done = True

    def _later_plan(self, odom) -> None:
        self._second_plan(odom, plan_id=1)


def run_row(scenario: Path, row: str, start: float, duration: float, out: Path) -> dict:
    import rclpy
    from domain_coordinator import domain_id
    from nav_msgs.msg import Odometry
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    from transport_common.ros.interfaces import stamp_seconds
    from transport_common.ros.qos import OBSERVER_STATE_QOS
    with domain_id() as did:
        proc = subprocess.Popen([str(REPO / 'transport'), 'run', str(scenario), '--out',
                                 str(out), '--domain-id', str(did), '--quiet'],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        assert proc.stderr is not None
        for line in proc.stderr:   # the run holds the domain: the attacker may join
            if 'ROS domain' in line:
                break
        context = Context()
        rclpy.init(context=context, domain_id=did)
        node = rclpy.create_node('attacker', context=context)
        attacker = Attacker(node, row)

        begin, end = (0.0, math.inf) if row in WHOLE_RUN else (start, start + duration)

        def on_odom(msg) -> None:
            if begin <= stamp_seconds(msg.header.stamp) < end:
                attacker.on_state(msg)
        node.create_subscription(Odometry, '/object/odom', on_odom, OBSERVER_STATE_QOS)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        while proc.poll() is None:
            executor.spin_once(timeout_sec=0.01)
        proc.stderr.read()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    metrics = json.loads((out / 'metrics.json').read_text())
    metrics['exit'] = proc.returncode
    return metrics


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--scenario', default='open_room')
    parser.add_argument('--rows', nargs='+', choices=ROWS, default=list(ROWS))
    parser.add_argument('--start', type=float, default=2.0, help='s of simulated time')
    parser.add_argument('--duration', type=float, default=2.0, help='s of simulated time')
    args = parser.parse_args(argv)
    scenario = REPO / 'config' / 'scenarios' / f'{args.scenario}.yaml'
    print(f'{args.scenario}, lock-step; attack from t = {args.start} s for {args.duration} s '
          'of simulated time\n')
    print('| attack | outcome | exit | collisions | invariance violations | '
          'ready messages / cells | dropped messages | max internal force (N) | sim time (s) '
          '| wall (s) |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    with tempfile.TemporaryDirectory() as tmp:
        for row in args.rows:
            t0 = time.monotonic()
            m = run_row(scenario, row, args.start, args.duration, Path(tmp) / row)
            print(f'| {row} | {m["outcome"]} | {m["exit"]} | {m["collisions"]} | '
                  f'{m["invariance_violations"]} | {m["ready_messages"]} / {m["cells"]} | '
                  f'{m.get("dropped_messages", 0)} | {m["max_internal_force"]:.2f} | '
                  f'{m["sim_time"]:.2f} | {time.monotonic() - t0:.0f} |', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
