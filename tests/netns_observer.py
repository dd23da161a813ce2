"""Run inside a network namespace by test_multi_host.py: the RunMonitor
observer, printing one JSON line of what it sees every 0.1 s (wall):
simulated time, whether the object is at the goal, the plan's cell count
and the ready announcements seen."""
import json
import sys
import time

import rclpy
from rclpy.context import Context

from transport_common.scenario import load_scenario
from transport_system.metrics import at_goal
from transport_system.monitor import RunMonitor


def main() -> None:
    scenario = load_scenario(sys.argv[1])
    context = Context()
    rclpy.init(context=context)
    monitor = RunMonitor(context, scenario.n_robots)
    last = 0.0
    try:
        while True:
            monitor.spin_for(0.02)
            if time.monotonic() - last >= 0.1:
                last = time.monotonic()
                goal = monitor.t is not None and bool(
                    at_goal(monitor.pose, monitor.twist, scenario.goal_object)[0])
                print(json.dumps({'t': monitor.t, 'goal': goal,
                                  'cells': len(monitor.plan.cells) if monitor.plan else None,
                                  'ready': len(monitor.ready)}), flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        monitor.destroy_node()
        rclpy.try_shutdown(context=context)


if __name__ == '__main__':
    main()
