"""The ``robot`` node: one per mobile manipulator, in namespace ``robot_<id>``.

Built so far: parameters, the scenario, the latched plan (received, checked,
logged) and the ready announcements of the team. The control law (harmonic
maps, reference governor, prescribed performance) is not built yet: this node
publishes no effort command, so no robot moves.
"""
from __future__ import annotations

import sys

from rclpy.node import Node
from transport_msgs.msg import CellPlan as CellPlanMsg, Ready

from transport_common.parameters import ParameterError
from transport_common.plan import PlanError, plan_problems
from transport_common.resources import resolve_scenario
from transport_common.ros.node_params import checked_override, declare_parameters
from transport_common.ros.plan_msgs import plan_from_msg
from transport_common.ros.qos import PLAN_QOS, ready_sub_qos
from transport_common.ros.runner import run_node
from transport_common.scenario import load_scenario


class RobotNode(Node):
    """Receives the plan and the team's ready announcements for one robot."""

    def __init__(self, robot_id: int):
        super().__init__('robot', namespace=f'robot_{robot_id}')
        params = declare_parameters(self, 'robot')
        self.robot_id = params['robot_id']
        self.scenario = load_scenario(resolve_scenario(params['scenario']))
        if self.robot_id >= self.scenario.n_robots:
            raise ParameterError(f'parameter robot_id: {self.robot_id} but scenario '
                                 f'{self.scenario.name!r} has {self.scenario.n_robots} robots '
                                 f'(0..{self.scenario.n_robots - 1})')
        self.plan = None
        self.latest_ready: dict[int, int] = {}
        self.create_subscription(CellPlanMsg, '/plan', self._on_plan, PLAN_QOS)
        self.create_subscription(Ready, '/ready', self._on_ready,
                                 ready_sub_qos(self.scenario.n_robots))
        self.get_logger().info(
            f'robot_{self.robot_id} of scenario {self.scenario.name!r} '
            f'({self.scenario.robots[self.robot_id].n_joints} joints) waiting for the plan '
            'on /plan; the controller is not built yet, so no effort is published')

    def _on_plan(self, msg: CellPlanMsg) -> None:
        try:
            plan = plan_from_msg(msg)
        except PlanError as exc:
            self.get_logger().error(f'rejected malformed plan: {exc}')
            return
        problems = plan_problems(plan, self.scenario.joint_counts)
        if problems:
            self.get_logger().error(f'rejected plan: {problems[0]}')
            return
        self.plan = plan
        self.get_logger().info(f'received plan: status {plan.status}, {len(plan.cells)} cells'
                               + (f' ({plan.reason})' if plan.reason else ''))

    def _on_ready(self, msg: Ready) -> None:
        # Idempotent: only the highest announced cell per robot matters.
        previous = self.latest_ready.get(msg.robot_id, -1)
        if msg.cell_index > previous:
            self.latest_ready[msg.robot_id] = msg.cell_index
            self.get_logger().info(f'robot_{msg.robot_id} is ready for cell {msg.cell_index}')


def main(args=None) -> None:
    # The namespace robot_<id> depends on a parameter, read before the node exists.
    sys.exit(run_node('robot', lambda: RobotNode(checked_override('robot', 'robot_id')),
                      args=args))


if __name__ == '__main__':
    main()
