"""The ``robot`` node: one per mobile manipulator, in namespace ``robot_<id>``.

Subscribes the plan (latched), the object's state (``/object/odom``), its own
joint states (``/robot_<id>/joint_states``) and the ready announcements
(``/ready``); publishes its effort command (``/robot_<id>/effort_command``,
stamped with the state it answers) and its ready announcements. It reads no
other robot's state.

It answers each state once both its parts (object and own joints, same
stamp) have arrived, and only once the plan has been accepted and prepared
(so a lock-step simulation waits for it). A plan with status infeasible or
limit means: hold still (zero effort). Stale inputs (no state for
``state_timeout`` of wall time) or NaN in them mean zero effort and a
throttled warning; a malformed plan is rejected with an error and nothing
moves. The same plan published again (a restarted planner) changes nothing.
Under use_sim_time a state older than ``max_state_age`` on the simulator's
clock is not acted on either (zero effort): the laws cannot take delay.

A robot (re)started while the others execute waits for their latest
announcements (transient local) before its first step, and starts in the
cell they show (RobotController.resume_cell).
"""
from __future__ import annotations

import sys
import threading

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState
from transport_msgs.msg import CellPlan as CellPlanMsg, Ready

from transport_common.kinematics import quaternion_xyzw_to_yaw
from transport_common.parameters import ParameterError
from transport_common.plan import PlanError, plan_problems
from transport_common.resources import resolve_scenario
from transport_common.ros.node_params import checked_override, declare_parameters
from transport_common.ros.plan_msgs import plan_from_msg
from transport_common.ros.qos import PLAN_QOS, READY_PUB_QOS, STATE_QOS, ready_sub_qos
from transport_common.ros.runner import run_node
from transport_common.scenario import load_scenario
from transport_robot.controller import RobotController
from transport_robot.ppc import OutsideFunnel


ANNOUNCEMENT_SETTLE = 0.5  # s of wall time for latched announcements to arrive after matching


def _xyzw(q) -> tuple[float, float, float, float]:
    return q.x, q.y, q.z, q.w


def _stamp_ns(stamp) -> int:
    return Time.from_msg(stamp).nanoseconds


class RobotNode(Node):
    """Runs one robot's controller on the object's state and its own."""

    def __init__(self, robot_id: int):
        super().__init__('robot', namespace=f'robot_{robot_id}')
        params = declare_parameters(self, 'robot')
        self.robot_id = params['robot_id']
        self.state_timeout = params['state_timeout']
        self.max_state_age = params['max_state_age']
        self.scenario = load_scenario(resolve_scenario(params['scenario']))
        if self.robot_id >= self.scenario.n_robots:
            raise ParameterError(f'parameter robot_id: {self.robot_id} but scenario '
                                 f'{self.scenario.name!r} has {self.scenario.n_robots} robots '
                                 f'(0..{self.scenario.n_robots - 1})')
        self.robot = self.scenario.robots[self.robot_id]
        self.plan = None
        self.controller: RobotController | None = None
        self.hold_still = False
        self.latest_ready: dict[int, tuple[int, float]] = {}   # robot -> (cell, stamp s)
        self.odom: Odometry | None = None
        self.joints: JointState | None = None
        self.answered_ns = -1
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.last_state_wall = None
        self.cell = -1
        self.lock = threading.Lock()

        self.create_subscription(CellPlanMsg, '/plan', self._on_plan, PLAN_QOS)
        self.ready_sub = self.create_subscription(Ready, '/ready', self._on_ready,
                                                  ready_sub_qos(self.scenario.n_robots))
        self._ready_publishers = (-1, None)   # (count, wall time it last changed)
        self.create_subscription(Odometry, '/object/odom', self._on_odom, STATE_QOS)
        self.create_subscription(JointState, 'joint_states', self._on_joints, STATE_QOS)
        self.effort_pub = self.create_publisher(JointState, 'effort_command', STATE_QOS)
        self.ready_pub = self.create_publisher(Ready, '/ready', READY_PUB_QOS)
        self.create_timer(0.1, self._watchdog, clock=self.wall)
        self.get_logger().info(
            f'robot_{self.robot_id} of scenario {self.scenario.name!r} '
            f'({self.robot.n_joints} arm joints): waiting for the plan on /plan')

    # ------------------------------------------------------------ plan

    def _on_plan(self, msg: CellPlanMsg) -> None:
        try:
            plan = plan_from_msg(msg)
        except PlanError as exc:
            self.get_logger().error(f'rejected malformed plan: {exc}; not moving')
            return
        if self.plan is not None and self.plan.status == 'found':
            # A restarted planner publishes again; the execution must not restart.
            if plan.same_route(self.plan):
                self.get_logger().info('the same plan again (planner restarted?): '
                                       'continuing the current execution')
            else:
                self.get_logger().warning('a different plan arrived while executing one: '
                                          'ignored (restart the robots to adopt it)')
            return
        if plan.status != 'found':
            self.plan, self.hold_still = plan, True
            self.get_logger().warning(f'plan status {plan.status}: holding still'
                                      + (f' ({plan.reason})' if plan.reason else ''))
            return
        problems = plan_problems(plan, self.scenario.joint_counts)
        if problems:
            self.get_logger().error(f'rejected plan: {problems[0]}; not moving')
            return
        self.plan = plan
        self.get_logger().info(f'received plan: status found, {len(plan.cells)} cells; '
                               'preparing the harmonic maps')
        # Preparing the cells (one harmonic map each) takes a moment: not in the callback.
        threading.Thread(target=self._prepare, args=(plan,), daemon=True).start()

    def _prepare(self, plan) -> None:
        try:
            controller = RobotController(self.scenario, plan, self.robot_id)
        except Exception as exc:  # a plan the controller cannot use: stay still, say why
            self.get_logger().error(f'cannot prepare the plan: {exc}; not moving')
            return
        with self.lock:
            for k, (cell, stamp) in self.latest_ready.items():
                controller.receive_ready(k, cell, stamp)
            self.controller = controller
        self.get_logger().info(f'controller ready for {len(plan.cells)} cells')
        self._try_answer()

    # ------------------------------------------------------------ inputs

    def _on_ready(self, msg: Ready) -> None:
        stamp = _stamp_ns(msg.stamp) * 1e-9
        with self.lock:
            if msg.cell_index > self.latest_ready.get(msg.robot_id, (-1, 0.0))[0]:
                self.latest_ready[msg.robot_id] = (msg.cell_index, stamp)
                self.get_logger().info(f'robot_{msg.robot_id} is ready for cell '
                                       f'{msg.cell_index} (announced at t = {stamp:.3f} s)')
            if self.controller is not None and \
                    not self.controller.receive_ready(msg.robot_id, msg.cell_index, stamp):
                self.get_logger().warning(
                    f'the announcement of robot_{msg.robot_id} for cell {msg.cell_index} '
                    'arrived after it should have taken effect: switching late '
                    '(a lock-step run is then not exactly reproducible)')

    def _on_odom(self, msg: Odometry) -> None:
        self.odom = msg
        self._state_arrived()

    def _on_joints(self, msg: JointState) -> None:
        self.joints = msg
        self._state_arrived()

    def _state_arrived(self) -> None:
        # A complete state, even a repeated one (a waiting lock-step simulator
        # re-publishes it), shows the simulator is alive: the watchdog holds off.
        if self.odom is not None and self.joints is not None and \
                _stamp_ns(self.odom.header.stamp) == _stamp_ns(self.joints.header.stamp):
            self.last_state_wall = self.wall.now()
        self._try_answer()

    # ------------------------------------------------------------ control

    def _publish_effort(self, effort, stamp) -> None:
        cmd = JointState(name=list(self.joints.name) if self.joints else [],
                         effort=[float(e) for e in effort])
        cmd.header.stamp = stamp
        self.effort_pub.publish(cmd)

    def _try_answer(self) -> None:
        odom, joints = self.odom, self.joints
        if odom is None or joints is None:
            return
        stamp_ns = _stamp_ns(joints.header.stamp)
        if _stamp_ns(odom.header.stamp) != stamp_ns:
            return
        if not (self.hold_still or self.controller is not None):
            return  # no usable plan yet: let a lock-step simulation wait
        if self.controller is not None and not self.controller.started \
                and not self._announcements_settled():
            return  # the first step decides the cell: it needs the others' announcements
        if stamp_ns == self.answered_ns:
            return
        n = 3 + self.robot.n_joints
        pose = np.array([odom.pose.pose.position.x, odom.pose.pose.position.y,
                         quaternion_xyzw_to_yaw(*_xyzw(odom.pose.pose.orientation))])
        twist = np.array([odom.twist.twist.linear.x, odom.twist.twist.linear.y,
                          odom.twist.twist.angular.z])
        z, dz = np.array(joints.position, float), np.array(joints.velocity, float)
        self.answered_ns = stamp_ns
        if self.hold_still:
            self._publish_effort(np.zeros(n), joints.header.stamp)
            return
        age = self._state_age(stamp_ns)
        if age > self.max_state_age:
            self.get_logger().warning(
                f'state {age * 1000:.1f} ms old (more than max_state_age '
                f'{self.max_state_age * 1000:.1f} ms): zero effort', throttle_duration_sec=2.0)
            self._publish_effort(np.zeros(n), joints.header.stamp)
            return
        values = np.concatenate([pose, twist, z, dz])
        if len(z) != n or len(dz) != n or not np.all(np.isfinite(values)):
            self.get_logger().warning('state with NaN or wrong size: zero effort',
                                      throttle_duration_sec=2.0)
            self._publish_effort(np.zeros(n), joints.header.stamp)
            return
        with self.lock:
            try:
                out = self.controller.step(stamp_ns * 1e-9, pose, twist, z, dz)
            except OutsideFunnel as exc:
                self.get_logger().error(f'state left the cell ({exc}): zero effort',
                                        throttle_duration_sec=2.0)
                self._publish_effort(np.zeros(n), joints.header.stamp)
                return
        if out.announce is not None:
            msg = Ready(robot_id=self.robot_id, cell_index=out.announce, stamp=joints.header.stamp)
            self.ready_pub.publish(msg)
            self.get_logger().info(f'ready for cell {out.announce} at t = {stamp_ns * 1e-9:.3f} s')
        if out.cell != self.cell:
            if self.cell == -1 and out.cell > 0:
                self.get_logger().warning(
                    f'resuming in cell {out.cell + 1} of {len(self.plan.cells)} (from the '
                    'others\' announcements and this robot\'s state)')
            self.cell = out.cell
            self.get_logger().info(f'executing cell {out.cell + 1} of {len(self.plan.cells)}')
        self._publish_effort(out.effort, joints.header.stamp)

    def _state_age(self, stamp_ns: int) -> float:
        """How old a state stamped ``stamp_ns`` is on the simulator's clock, s
        (0 without use_sim_time or before the first /clock: wall time and
        simulated time cannot be compared)."""
        if not self.get_parameter('use_sim_time').value:
            return 0.0
        now = self.get_clock().now().nanoseconds
        return 0.0 if now == 0 else max(0.0, (now - stamp_ns) * 1e-9)

    def _announcements_settled(self) -> bool:
        """Whether the others' latest announcements (transient local) are in:
        one from every other robot, or no new /ready publisher matched for
        ANNOUNCEMENT_SETTLE s (those matched had none to send, or have sent it:
        latched samples follow a match within milliseconds). A restarted robot
        must know them to work out the current cell."""
        count = self.ready_sub.get_publisher_count()
        now = self.wall.now()
        if count != self._ready_publishers[0]:
            self._ready_publishers = (count, now)
        heard = sum(1 for k in self.latest_ready if k != self.robot_id)
        stable = (now - self._ready_publishers[1]).nanoseconds * 1e-9
        return heard >= self.scenario.n_robots - 1 or stable >= ANNOUNCEMENT_SETTLE

    def _watchdog(self) -> None:
        self._try_answer()  # a state held back while the announcements settled
        if self.last_state_wall is None or self.joints is None:
            return
        if _stamp_ns(self.joints.header.stamp) != self.answered_ns:
            return  # the latest state is not answered yet: a stop now would be its answer
        age = (self.wall.now() - self.last_state_wall).nanoseconds * 1e-9
        if age > self.state_timeout:
            self.get_logger().warning(f'no state for {age:.1f} s: stopping (zero effort)',
                                      throttle_duration_sec=5.0)
            self._publish_effort(np.zeros(3 + self.robot.n_joints), self.joints.header.stamp)


def main(args=None) -> None:
    # The namespace robot_<id> depends on a parameter, read before the node exists.
    sys.exit(run_node('robot', lambda: RobotNode(checked_override('robot', 'robot_id')),
                      args=args))


if __name__ == '__main__':
    main()
