"""The ``planner`` node: plans the scenario once and publishes the cell plan on
the latched ``/plan`` topic, with RViz markers of the cells on
``/plan_markers``; then stays alive so that late subscribers still get both.

With ``serve`` it goes on serving goals (docs/usage.md, "Goals as actions"): the
action server ``/transport_object`` (transport_msgs/action/TransportObject)
queues goals, plans each from the system's current state (``/object/odom``
and every robot's ``joint_states``), publishes the plan once on ``/plan`` with
the next ``plan_id``, and reports feedback and the result; the scenario's
goal is the first. What happens to a goal is transport_planner/serving.py's.

The search runs in a worker thread so that the node keeps spinning (and stops
on Ctrl-C) while it works; it logs its progress every few seconds.
"""
from __future__ import annotations

import math
import sys
import threading
import time
from dataclasses import replace

from nav_msgs.msg import Odometry
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.task import Future
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray

from transport_common.footprint import object_pose_problems
from transport_common.kinematics import joint_labels
from transport_common.parameters import node_schema
from transport_common.plan import CellPlan, PlanStatus, Task
from transport_common.resources import resolve_scenario
from transport_common.ros import interfaces as topics
from transport_common.ros.authenticated import MessageGate, authenticator_from_parameter, sign
from transport_common.ros.draining import create_ready_subscription
from transport_common.ros.interfaces import joints_by_name, odometry_pose_twist, stamp_seconds
from transport_common.ros.map_topic import wait_for_map
from transport_common.ros.node_params import declare_parameters
from transport_common.ros.plan_markers import plan_markers
from transport_common.ros.plan_msgs import plan_to_msg
from transport_common.ros.qos import OBSERVER_STATE_QOS, PLAN_QOS
from transport_common.ros.runner import run_node
from transport_common.scenario import Scenario, load_scenario
from transport_msgs.action import TransportObject
from transport_msgs.msg import CellPlan as CellPlanMsg
from transport_msgs.msg import Ready
from transport_planner.cli import limits_text, planner_config, progress_text
from transport_planner.decomposition import plan_scenario
from transport_planner.serving import Goal, GoalService, Outcome, Result

SERVE_PERIOD = 0.1   # s of wall time between the goal service's updates (feedback rate)


class PlannerNode(Node):
    """Plans once, publishes the plan and its markers (latched); with
    ``serve``, serves goals after it."""

    def __init__(self):
        super().__init__('planner')
        self.params = declare_parameters(self, 'planner')
        self.scenario = load_scenario(resolve_scenario(self.params['scenario']))
        if self.params['map_topic']:
            self.scenario = wait_for_map(self, self.scenario, self.params['map_topic'],
                                         self.params['map_timeout'])
        self.authenticator = authenticator_from_parameter(self, self.params['key_file'])
        self.plan_pub = self.create_publisher(CellPlanMsg, topics.PLAN, PLAN_QOS)
        self.marker_pub = self.create_publisher(MarkerArray, topics.PLAN_MARKERS, PLAN_QOS)
        self._last_log = 0.0
        self.get_logger().info(
            f'planning scenario {self.scenario.name!r}: {self.scenario.n_robots} robots, '
            f'joints {list(self.scenario.joint_counts)}, limits: {limits_text(self.params)}, '
            f'safety margin {self.params["safety_margin"]} m')
        self.server = GoalServer(self) if self.params['serve'] else None
        if self.server is None:
            threading.Thread(target=self._plan_once, daemon=True).start()

    def progress(self, iteration, dec, elapsed) -> None:
        if elapsed - self._last_log >= 2.0:
            self._last_log = elapsed
            self.get_logger().info(f'planning: {progress_text(iteration, dec, elapsed)}')

    def plan(self, scenario: Scenario) -> CellPlan:
        """The plan for ``scenario`` (its start and goal), logged."""
        t0 = time.monotonic()
        self._last_log = 0.0
        result = plan_scenario(scenario, planner_config(self.params), self.progress)
        plan = result.plan
        for note in result.notes(self.params['safety_margin']):
            self.get_logger().info(note)
        s = plan.stats
        summary = (f'plan {plan.status}: {len(plan.cells)} cells, {s.slices} slices, '
                   f'{s.iterations} iterations, {time.monotonic() - t0:.1f} s')
        if plan.status == PlanStatus.FOUND:
            self.get_logger().info(summary)
        else:
            self.get_logger().warning(f'{summary}; reason: {plan.reason}')
        return plan

    def publish_plan(self, plan: CellPlan) -> None:
        """Publish ``plan`` (its start and goal: its task's, else the scenario's)."""
        t = plan.task
        scenario = self.scenario if t is None else \
            self.scenario.with_task(t.start_object, t.start_joints, t.goal_object)
        msg = plan_to_msg(plan, scenario, self.params['frame_id'])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.plan_pub.publish(sign(msg, self.authenticator))
        self.marker_pub.publish(plan_markers(plan, scenario, self.params['frame_id']))
        self.get_logger().info(f'plan {plan.plan_id} ({plan.status}, {len(plan.cells)} cells) '
                               'published on /plan and /plan_markers (latched)')

    def _plan_once(self) -> None:
        self.publish_plan(self.plan(self.scenario))


class GoalServer:
    """The ``/transport_object`` action of a serving planner node: translates
    goals, cancels, announcements and states into GoalService calls, and its
    results and feedback back into the action's messages."""

    def __init__(self, node: PlannerNode):
        self.node = node
        sc = node.scenario
        robot = node_schema('robot')
        # The robots' defaults: only feedback's cell and the goal's end depend on them.
        self.service = GoalService(sc.n_robots, robot['ready_delay'].default,
                                   node.params['no_progress_time'], robot['rest_speed'].default)
        self.labels = [joint_labels(r.n_joints) for r in sc.robots]
        self.odom: Odometry | None = None
        self.joints: list[JointState | None] = [None] * sc.n_robots
        self.futures: dict[int, Future] = {}        # id(goal) -> its result's future
        self.goals: dict[bytes, Goal] = {}           # action goal id -> goal
        self._planned: tuple[Goal, CellPlan] | None = None   # from the planning thread
        self._planning = False
        self._count = 0
        node.create_subscription(Odometry, topics.OBJECT_ODOM, self._on_odom, OBSERVER_STATE_QOS)
        for k in range(sc.n_robots):
            node.create_subscription(JointState, topics.robot_topic(k, topics.JOINT_STATES),
                                     self._joints_callback(k), OBSERVER_STATE_QOS)
        self.gate = MessageGate(node, node.authenticator)
        create_ready_subscription(node, self._on_ready, sc.n_robots)
        self.action = ActionServer(node, TransportObject, topics.TRANSPORT_OBJECT,
                                   execute_callback=self._execute,
                                   goal_callback=self._on_goal,
                                   handle_accepted_callback=self._on_accepted,
                                   cancel_callback=self._on_cancel)
        # Wall time: the simulator's clock stands still while a lock-step run waits.
        node.create_timer(SERVE_PERIOD, self._tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        # The scenario's goal first, from the scenario's start (no client waits for it).
        first = self.service.submit(None, sc.goal_object, 'goal 0 (the scenario\'s)')
        self.futures[id(first)] = Future()
        node.get_logger().info(f'serving goals on {topics.TRANSPORT_OBJECT} '
                               '(transport_msgs/action/TransportObject); the scenario\'s first')

    # ------------------------------------------------------------ action callbacks

    def _on_goal(self, request) -> GoalResponse:
        pose = (request.x, request.y, request.theta)
        problems = ['not finite'] if not all(math.isfinite(v) for v in pose) else \
            object_pose_problems(self.node.scenario, pose)
        if problems:
            self.node.get_logger().error(f'rejected goal ({pose[0]}, {pose[1]}, {pose[2]}): '
                                         f'{problems[0]}')
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _on_accepted(self, handle) -> None:
        self._count += 1
        r = handle.request
        goal = self.service.submit(handle, (r.x, r.y, r.theta), f'goal {self._count}')
        self.goals[bytes(handle.goal_id.uuid)] = goal
        self.futures[id(goal)] = Future()
        waiting = len(self.service.queue) - 1 + (self.service.current is not None)
        self.node.get_logger().info(
            f'accepted {goal.label}: the object to ({r.x:.3f}, {r.y:.3f}, {r.theta:.3f})'
            + (f'; queued behind {waiting}' if waiting else ''))
        handle.execute()

    def _on_cancel(self, handle) -> CancelResponse:
        goal = self.goals.get(bytes(handle.goal_id.uuid))
        if goal is None or goal.result is not None:
            return CancelResponse.REJECT
        self.service.cancel(goal)
        self.node.get_logger().info(f'{goal.label}: cancel requested ({goal.phase})')
        return CancelResponse.ACCEPT

    async def _execute(self, handle):
        goal = self.goals[bytes(handle.goal_id.uuid)]
        result: Result = await self.futures[id(goal)]
        if result.outcome is Outcome.GOAL:
            handle.succeed()
        elif result.outcome is Outcome.CANCELED and handle.is_cancel_requested:
            handle.canceled()
        else:
            handle.abort()
        return TransportObject.Result(outcome=str(result.outcome),
                                      position_error=result.position_error,
                                      orientation_error=result.orientation_error,
                                      detail=result.detail)

    # ------------------------------------------------------------ the system's news

    def _on_odom(self, msg: Odometry) -> None:
        self.odom = msg

    def _joints_callback(self, k: int):
        def on_joints(msg: JointState) -> None:
            try:
                self.joints[k] = joints_by_name(msg, self.labels[k])
            except ValueError as exc:
                self.node.get_logger().warning(f'refused a joint state of robot_{k}: {exc}',
                                               throttle_duration_sec=2.0)
        return on_joints

    def _on_ready(self, msg: Ready) -> None:
        if not self.gate.passes(msg, topics.READY, f'robot_{msg.robot_id}'):
            return
        self.service.ready(msg.robot_id, msg.cell_index, stamp_seconds(msg.stamp), msg.plan_id)

    def _current(self) -> tuple[tuple, tuple] | None:
        """The system's configuration now: the object's pose and every
        robot's arm joints, all of one stamp (None until there is one)."""
        joints = [j for j in self.joints if j is not None]
        if self.odom is None or len(joints) != len(self.joints):
            return None
        stamp = self.odom.header.stamp
        if any(j.header.stamp != stamp for j in joints):
            return None
        pose, _ = odometry_pose_twist(self.odom)
        return tuple(pose), tuple(tuple(j.position[3:]) for j in joints)

    # ------------------------------------------------------------ serving

    def _tick(self) -> None:
        if self._planned is not None:
            goal, plan = self._planned
            self._planned = None
            self._planning = False
            self._resolve(goal, self.service.planned(goal, plan))
        if not self._planning:
            self._start_next()
        if self.odom is not None:
            pose, twist = odometry_pose_twist(self.odom)
            served = self.service.current
            feedback, result = self.service.update(stamp_seconds(self.odom.header.stamp),
                                                   pose, twist)
            news = self.service.queued()
            if served is not None and feedback is not None:
                news.append((served, feedback))
            for goal, fb in news:
                if goal.handle is not None:
                    goal.handle.publish_feedback(TransportObject.Feedback(
                        phase=str(fb.phase), cell=fb.cell, cells=fb.cells,
                        distance_to_goal=fb.distance))
            if served is not None:
                self._resolve(served, result)

    def _start_next(self) -> None:
        first = self.service.next_plan_id == 0
        current = self._current()
        if not first and current is None:
            return   # no state yet to plan from
        goal, ended = self.service.next_to_plan()
        for g in ended:
            self._resolve(g, g.result)
        if goal is None:
            return
        if first or current is None:
            scenario = self.node.scenario   # the first goal goes from the scenario's start
        else:
            pose, joints = current
            scenario = self.node.scenario.with_task(pose, joints, goal.pose)
        self._planning = True
        self.node.get_logger().info(f'{goal.label}: planning from ({scenario.start_object[0]:.3f},'
                                    f' {scenario.start_object[1]:.3f}, '
                                    f'{scenario.start_object[2]:.3f})')
        threading.Thread(target=self._plan, args=(goal, scenario), daemon=True).start()

    def _plan(self, goal: Goal, scenario: Scenario) -> None:
        plan = self.node.plan(scenario)
        if scenario is not self.node.scenario:
            plan = replace(plan, task=Task(scenario.start_object, scenario.start_joints,
                                           scenario.goal_object))
        self._planned = (goal, plan)

    def _resolve(self, goal: Goal, result: Result | None) -> None:
        """Publish what the service queued for /plan; end ``goal`` with
        ``result`` (when given): log it, hand it to the action."""
        for plan in self.service.publish:
            self.node.publish_plan(plan)
        self.service.publish.clear()
        if result is None:
            return
        text = (f'result: {goal.label}: {result.outcome} ({result.detail}); position error '
                f'{result.position_error:.4f} m, orientation error '
                f'{result.orientation_error:.4f} rad')
        if result.outcome in (Outcome.GOAL, Outcome.CANCELED):   # as asked: nothing wrong
            self.node.get_logger().info(text)
        else:
            self.node.get_logger().warning(text)
        future = self.futures.pop(id(goal), None)
        if future is not None:
            future.set_result(result)


def main(args=None) -> None:
    sys.exit(run_node('planner', PlannerNode, args=args))


if __name__ == '__main__':
    main()
