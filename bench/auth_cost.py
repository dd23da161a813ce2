"""What authenticating a message costs (docs/robustness.md, "Authentication").

    ./transport env -- python bench/auth_cost.py [--repeat 2000]

Times ``sign`` and ``check`` (transport_common/ros/authenticated.py: the
canonical encoding, an HMAC-SHA256, the round trip through rclpy's
serialisation that signing makes) on a ``Ready`` announcement, the
warehouse's plan (its 26 cells) and, for comparison, messages the size of
one robot's 100 Hz traffic (its joint states and the object's odometry),
which are not authenticated. Prints a markdown table of microseconds per
call (median of ``--repeat``).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent


def _time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)) * 1e6


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--repeat', type=int, default=2000)
    args = parser.parse_args(argv)
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState

    from transport_common.authentication import Authenticator
    from transport_common.ros.authenticated import check, payload, sign
    from transport_common.ros.plan_msgs import plan_to_msg
    from transport_common.scenario import load_scenario
    from transport_msgs.msg import Ready
    from transport_planner.decomposition import plan_scenario
    scenario = load_scenario(REPO / 'config' / 'scenarios' / 'warehouse.yaml')
    plan = plan_scenario(scenario).plan
    key = bytes(range(32))
    messages = {
        'Ready': Ready(plan_id=0, robot_id=1, cell_index=5),
        f'CellPlan (warehouse, {len(plan.cells)} cells)': plan_to_msg(plan, scenario, 'map'),
    }
    print('| message | sign [µs] | check [µs] |')
    print('|---|---|---|')
    for name, msg in messages.items():
        repeat = max(10, args.repeat // (100 if 'Plan' in name else 1))
        sender = Authenticator(key)
        signed = sign(msg, sender)
        t_sign = _time(lambda: sign(msg, sender), repeat)

        def check_fresh() -> None:
            # A receiver new to the sender each time: a stamp seen before is a replay.
            check(signed, Authenticator(key), 's')
        t_check = _time(check_fresh, repeat)
        print(f'| {name} | {t_sign:.0f} | {t_check:.0f} |')
    joints = JointState(name=['base_x', 'base_y', 'base_yaw', 'joint_1'], position=[0.0] * 4,
                        velocity=[0.0] * 4, effort=[0.0] * 4)
    for name, msg in (('JointState (not authenticated; its encoding only)', joints),
                      ('Odometry (not authenticated; its encoding only)', Odometry())):
        t = _time(lambda: Authenticator(key).tag(payload(msg)), args.repeat)
        print(f'| {name} | {t:.0f} | - |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
