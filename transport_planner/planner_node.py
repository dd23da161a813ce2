"""The ``planner`` node: plans the scenario once and publishes the cell plan on
the latched ``/plan`` topic, with RViz markers of the cells on
``/plan_markers``; then stays alive so that late subscribers still get both.

The search runs in a worker thread so that the node keeps spinning (and stops
on Ctrl-C) while it works; it logs its progress every few seconds.
"""
from __future__ import annotations

import sys
import threading
import time

from rclpy.node import Node
from visualization_msgs.msg import MarkerArray

from transport_common.plan import PlanStatus
from transport_common.resources import resolve_scenario
from transport_common.ros import interfaces as topics
from transport_common.ros.node_params import declare_parameters
from transport_common.ros.plan_markers import plan_markers
from transport_common.ros.plan_msgs import plan_to_msg
from transport_common.ros.qos import PLAN_QOS
from transport_common.ros.runner import run_node
from transport_common.scenario import load_scenario
from transport_msgs.msg import CellPlan as CellPlanMsg
from transport_planner.cli import limits_text, planner_config, progress_text
from transport_planner.decomposition import plan_scenario


class PlannerNode(Node):
    """Plans once, publishes the plan and its markers (latched)."""

    def __init__(self):
        super().__init__('planner')
        self.params = declare_parameters(self, 'planner')
        self.scenario = load_scenario(resolve_scenario(self.params['scenario']))
        self.plan_pub = self.create_publisher(CellPlanMsg, topics.PLAN, PLAN_QOS)
        self.marker_pub = self.create_publisher(MarkerArray, topics.PLAN_MARKERS, PLAN_QOS)
        self._last_log = 0.0
        self.get_logger().info(
            f'planning scenario {self.scenario.name!r}: {self.scenario.n_robots} robots, '
            f'joints {list(self.scenario.joint_counts)}, limits: {limits_text(self.params)}, '
            f'safety margin {self.params["safety_margin"]} m')
        self._worker = threading.Thread(target=self._plan, daemon=True)
        self._worker.start()

    def _progress(self, iteration, dec, elapsed) -> None:
        if elapsed - self._last_log >= 2.0:
            self._last_log = elapsed
            self.get_logger().info(f'planning: {progress_text(iteration, dec, elapsed)}')

    def _plan(self) -> None:
        t0 = time.monotonic()
        plan = plan_scenario(self.scenario, planner_config(self.params), self._progress).plan
        msg = plan_to_msg(plan, self.scenario, self.params['frame_id'])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.plan_pub.publish(msg)
        self.marker_pub.publish(plan_markers(plan, self.scenario, self.params['frame_id']))
        s = plan.stats
        summary = (f'plan {plan.status}: {len(plan.cells)} cells, {s.slices} slices, '
                   f'{s.iterations} iterations, {time.monotonic() - t0:.1f} s; published on '
                   '/plan and /plan_markers (latched)')
        if plan.status == PlanStatus.FOUND:
            self.get_logger().info(summary)
        else:
            self.get_logger().warning(f'{summary}; reason: {plan.reason}')


def main(args=None) -> None:
    sys.exit(run_node('planner', PlannerNode, args=args))


if __name__ == '__main__':
    main()
