"""The ``robot`` node: one per mobile manipulator, in namespace ``robot_<id>``.

Subscribes the plan (latched), the object's state (``/object/odom``), its own
joint states (``/robot_<id>/joint_states``) and the ready announcements
(``/ready``); publishes its effort command (``/robot_<id>/effort_command``,
stamped with the state it answers) and its ready announcements. It reads no
other robot's state.

The behaviour is the robot agent's (transport_robot/agent.py: plan
acceptance, preparation, resume, staleness, NaN, age, outside-funnel handling,
braking); this node only translates messages and logs what the agent decided.
It answers each state once both its parts (object and own joints, same
stamp) have arrived, and only once the plan has been accepted and prepared
(so a lock-step simulation waits for it). A plan with status infeasible or
limit means: hold still. Stale inputs (no state for ``state_timeout`` of wall
time), NaN in them, or (under use_sim_time) a state older than
``max_state_age`` on the simulator's clock mean a brake and a throttled
warning; a malformed plan is rejected with an error and nothing moves. The
same plan published again (a restarted planner) changes nothing; a later
plan (a served goal: docs/usage.md, "Goals as actions") replaces it only by the
agent's rule (higher plan_id, starting where the robot is).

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

from transport_common.kinematics import joint_labels
from transport_common.parameters import ParameterError
from transport_common.plan import PlanError
from transport_common.resources import resolve_scenario
from transport_common.ros import interfaces as topics
from transport_common.ros.authenticated import MessageGate, authenticator_from_parameter, sign
from transport_common.ros.draining import create_ready_subscription
from transport_common.ros.interfaces import (
    joints_by_name,
    odometry_pose_twist,
    stamp_ns,
    stamp_seconds,
)
from transport_common.ros.node_params import checked_override, declare_parameters
from transport_common.ros.plan_msgs import plan_from_msg
from transport_common.ros.qos import PLAN_QOS, READY_PUB_QOS, STATE_QOS
from transport_common.ros.runner import run_node
from transport_common.scenario import load_scenario
from transport_common.sources import SourceWatch, publishers_text
from transport_common.way_room import thin_way_note, way_rooms
from transport_msgs.msg import CellPlan as CellPlanMsg
from transport_msgs.msg import Ready
from transport_robot.agent import Answer, Command, MeasuredState, PlanVerdict, Reason, RobotAgent
from transport_robot.controller import ControlGains

ANNOUNCEMENT_SETTLE = 0.5  # s of wall time for latched announcements to arrive after matching


def measured_state(odom: Odometry, joints: JointState) -> MeasuredState:
    """The agent's input from the object's odometry (twist in the world
    frame) and this robot's joint states (in this robot's joint order: see
    joints_by_name), of the joint states' stamp."""
    pose, twist = odometry_pose_twist(odom)
    return MeasuredState(stamp_seconds(joints.header.stamp), pose, twist,
                         np.array(joints.position, float), np.array(joints.velocity, float))


WATCHDOG_PERIOD = 0.1   # s of wall time between the watchdog's looks at the states
STARVED = 3.0           # a look this many periods late: the node itself was starved


class StatePairs:
    """The object's odometry and this robot's joint states received, paired
    by stamp: a state is complete when both of one stamp have come."""

    KEPT = 8   # per topic: 80 ms at 100 Hz

    def __init__(self):
        self.odom: dict[int, Odometry] = {}
        self.joints: dict[int, JointState] = {}

    def add(self, kept: dict, msg) -> None:
        ns = stamp_ns(msg.header.stamp)
        if kept and ns < max(kept):
            kept.clear()   # the world's clock went back (a simulator resumed from its checkpoint)
        kept[ns] = msg
        while len(kept) > self.KEPT:
            del kept[min(kept)]

    def due(self, answered: float | None, now: float | None,
            lead: float) -> list[tuple[Odometry, JointState]]:
        """The complete states stamped after ``answered`` (s), oldest first;
        of those, the ones older than ``lead`` at ``now`` (s) only if newest.
        Where every one is older than ``answered`` the world's clock went
        back (a simulator resumed from its checkpoint): its newest is news."""
        complete = sorted(self.odom.keys() & self.joints.keys())
        if answered is not None and complete and complete[-1] * 1e-9 < answered - 1e-12:
            return [(self.odom[complete[-1]], self.joints[complete[-1]])]
        stamps = [ns for ns in complete if answered is None or ns * 1e-9 > answered + 1e-12]
        if not stamps:   # the latest again (a re-published state, a late plan)
            return []
        newest = stamps[-1]
        keep = [ns for ns in stamps if ns == newest or now is None or now - ns * 1e-9 <= lead]
        return [(self.odom[ns], self.joints[ns]) for ns in keep]


class RobotNode(Node):
    """Runs one robot's agent on the object's state and its own."""

    def __init__(self, robot_id: int):
        super().__init__('robot', namespace=topics.robot_namespace(robot_id))
        params = declare_parameters(self, 'robot')
        self.robot_id = params['robot_id']
        self.state_timeout = params['state_timeout']
        self.scenario = load_scenario(resolve_scenario(params['scenario']))
        if self.robot_id >= self.scenario.n_robots:
            raise ParameterError(f'parameter robot_id: {self.robot_id} but scenario '
                                 f'{self.scenario.name!r} has {self.scenario.n_robots} robots '
                                 f'(0..{self.scenario.n_robots - 1})')
        self.joint_labels = joint_labels(self.scenario.robots[self.robot_id].n_joints)
        self.robot = self.scenario.robots[self.robot_id]
        self.agent = RobotAgent(self.scenario, self.robot_id, ControlGains.from_parameters(params),
                                params['max_state_age'], params['command_lead'])
        self.use_sim_time = bool(self.get_parameter('use_sim_time').value)
        self.odom: Odometry | None = None
        self.joints: JointState | None = None
        self._pairs = StatePairs()   # states not yet answered, by stamp
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.last_state_wall: Time | None = None
        self._answering = threading.RLock()
        self._way_rooms: tuple = (None, [])   # (plan, each cell's WayRoom)

        self.authenticator = authenticator_from_parameter(self, params['key_file'])
        self.gate = MessageGate(self, self.authenticator)   # /plan and /ready
        self.create_subscription(CellPlanMsg, topics.PLAN, self._on_plan, PLAN_QOS)
        self.ready_sub = create_ready_subscription(self, self._on_ready, self.scenario.n_robots)
        # (count, wall time it last changed)
        self._ready_publishers: tuple[int, Time] = (-1, self.wall.now())
        # (Two-argument callbacks: rclpy passes the message info, for SourceWatch.)
        self.create_subscription(Odometry, topics.OBJECT_ODOM, self._on_odom,  # type: ignore[arg-type]
                                 STATE_QOS)
        self.joints_sub = self.create_subscription(
            JointState, topics.JOINT_STATES, self._on_joints, STATE_QOS)  # type: ignore[arg-type]
        # One publisher each, or an alarm (transport_common/sources.py).
        self.sources = {topics.OBJECT_ODOM: SourceWatch(),
                        self.joints_sub.topic_name: SourceWatch()}
        self.effort_pub = self.create_publisher(JointState, topics.EFFORT_COMMAND, STATE_QOS)
        self.ready_pub = self.create_publisher(Ready, topics.READY, READY_PUB_QOS)
        self._last_watchdog: Time | None = None
        self.create_timer(WATCHDOG_PERIOD, self._watchdog, clock=self.wall)
        self.get_logger().info(
            f'robot_{self.robot_id} of scenario {self.scenario.name!r} '
            f'({self.robot.n_joints} arm joints): waiting for the plan on /plan')

    # ------------------------------------------------------------ plan

    def _on_plan(self, msg: CellPlanMsg) -> None:
        if not self.gate.passes(msg, topics.PLAN, 'the planner'):
            return
        try:
            plan = plan_from_msg(msg)
        except PlanError as exc:
            self.get_logger().error(f'rejected malformed plan: {exc}; not moving')
            return
        verdict, text = self.agent.consider_plan(plan)
        # One call site per severity: rclpy refuses a call site that logs at
        # two severities (a second plan used to kill the robot that way).
        if verdict in (PlanVerdict.PREPARE, PlanVerdict.SAME):
            self.get_logger().info(text)
        elif verdict is PlanVerdict.REJECTED:
            self.get_logger().error(text)
        else:
            self.get_logger().warning(text)
        if verdict is PlanVerdict.PREPARE:
            # One harmonic map per cell takes a moment: not in the callback.
            threading.Thread(target=self._prepare, args=(plan,), daemon=True).start()
        elif verdict is PlanVerdict.HOLD:
            self._try_answer()

    def _prepare(self, plan) -> None:
        try:
            controller = self.agent.prepare(plan)
        except Exception as exc:  # a plan the controller cannot use: stay still, say why
            self.get_logger().error(f'cannot prepare the plan: {exc}; not moving')
            return
        scenario = self.agent.scenario_of(plan)
        self._way_rooms = (plan, way_rooms(plan.cells, scenario.start_object,
                                           scenario.goal_object))
        if self.agent.adopt(controller):
            self.get_logger().info(f'controller ready for plan {plan.plan_id}: '
                                   f'{len(plan.cells)} cells')
        else:
            self.get_logger().info(f'plan {plan.plan_id} was replaced while it was prepared')
        self._try_answer()

    # ------------------------------------------------------------ inputs

    def _on_ready(self, msg: Ready) -> None:
        if not self.gate.passes(msg, topics.READY, f'robot_{msg.robot_id}'):
            return
        stamp = stamp_seconds(msg.stamp)
        news = self.agent.receive_ready(msg.robot_id, msg.cell_index, stamp, msg.plan_id)
        if news.refused:
            self.get_logger().warning(f'ignored an announcement "robot_{msg.robot_id} ready for '
                                      f'cell {msg.cell_index}": {news.refused}',
                                      throttle_duration_sec=2.0)
        if news.new:
            self.get_logger().info(f'robot_{msg.robot_id} is ready for cell '
                                   f'{msg.cell_index} (announced at t = {stamp:.3f} s)')
        if news.late:
            self.get_logger().warning(
                f'the announcement of robot_{msg.robot_id} for cell {msg.cell_index} '
                'arrived after it should have taken effect: switching late '
                '(a lock-step run is then not exactly reproducible)')

    def _on_odom(self, msg: Odometry, info) -> None:
        self._sampled(topics.OBJECT_ODOM, info)
        pose, _ = odometry_pose_twist(msg)
        if self._implausible(topics.OBJECT_ODOM, self.agent.odom_guard, msg.header.stamp, pose):
            return
        self.odom = msg
        self._pairs.add(self._pairs.odom, msg)
        self._state_arrived()

    def _implausible(self, topic: str, guard, stamp, values) -> bool:
        """A measurement that jumps further than physics allows is dropped,
        not followed (transport_robot/plausibility.py), with a warning."""
        why = guard.check(stamp_seconds(stamp), values)
        if why:
            self.get_logger().warning(f'dropped a message on {topic}: {why}',
                                      throttle_duration_sec=2.0)
        return bool(why)

    def _sampled(self, topic: str, info) -> None:
        self.sources[topic].sample(info.get('publication_sequence_number'), self._wall_seconds())

    def _wall_seconds(self) -> float:
        return self.wall.now().nanoseconds * 1e-9

    def _alarm(self) -> str:
        """Whether /object/odom has two publishers now, and who they are ('' none):
        every robot hears it, so the whole team brakes together. A second
        publisher on this robot's own joint states is said, not braked on:
        they are read by name and checked for jumps, and this robot braking
        alone would pull against a team that does not."""
        now = self._wall_seconds()
        for topic, watch in self.sources.items():
            if watch.alarm(now):
                who = publishers_text(self.get_publishers_info_by_topic(topic))
                text = f'{topic} has more than one publisher ({who})'
                if topic == topics.OBJECT_ODOM:
                    return text
                self.get_logger().warning(f'{text}: its messages are checked by name and '
                                          'for jumps', throttle_duration_sec=2.0)
        return ''

    def _on_joints(self, msg: JointState, info) -> None:
        self._sampled(self.joints_sub.topic_name, info)
        try:
            joints = joints_by_name(msg, self.joint_labels)
        except ValueError as exc:
            # Not this robot's joints: not a state at all, so the watchdog
            # brakes as for a stale state if no good one follows.
            self.get_logger().warning(f'refused a joint state: {exc}',
                                      throttle_duration_sec=2.0)
            return
        if self._implausible(self.joints_sub.topic_name, self.agent.joints_guard,
                             msg.header.stamp, joints.position):
            return
        self.joints = joints
        self._pairs.add(self._pairs.joints, joints)
        self._state_arrived()

    def _complete_state(self) -> tuple[Odometry, JointState] | None:
        odom, joints = self.odom, self.joints
        if odom is None or joints is None or \
                stamp_ns(odom.header.stamp) != stamp_ns(joints.header.stamp):
            return None
        return odom, joints

    def _state_arrived(self) -> None:
        # A complete state, even a repeated one (a waiting lock-step simulator
        # re-publishes it), shows the simulator is alive: the watchdog holds off.
        if self._complete_state() is not None:
            self.last_state_wall = self.wall.now()
        self._try_answer()

    # ------------------------------------------------------------ control

    def _publish(self, command: Command, stamp) -> None:
        cmd = JointState(name=list(self.joint_labels), effort=[float(e) for e in command.effort])
        cmd.header.stamp = stamp
        self.effort_pub.publish(cmd)

    def _try_answer(self) -> None:
        # The executor and the preparation thread both answer: one at a time,
        # so that what is published for a state is what was decided first
        # (a lock-step simulator takes the first command for each state).
        with self._answering:
            self._answer_state()

    def _answer_state(self) -> None:
        """Answer every complete state not answered yet, oldest first, while its
        command can still take effect at its instant (command_lead); a robot
        that fell behind then answers each state instead of skipping to the
        newest, which would leave its drives on an older command meanwhile."""
        answered = self.agent.answered
        now = self._now()
        for odom, joints in self._pairs.due(answered, now, self.agent.command_lead):
            self._answer(odom, joints)

    def _answer(self, odom: Odometry, joints: JointState) -> None:
        alarm = self._alarm()
        answer = self.agent.answer(measured_state(odom, joints), now=self._now(),
                                   announcements_settled=self._announcements_settled(),
                                   alarm=alarm)
        if answer is None:
            if self.agent.waiting_reason:
                self.get_logger().warning(self.agent.waiting_reason, throttle_duration_sec=2.0)
            return
        self.last_state_wall = self.wall.now()   # answered now: not stale, however long it waited
        self._report(answer)
        if answer.announce is not None:
            plan_id = self.agent.plan.plan_id if self.agent.plan is not None else 0
            self.ready_pub.publish(sign(Ready(plan_id=plan_id, robot_id=self.robot_id,
                                              cell_index=answer.announce,
                                              stamp=joints.header.stamp), self.authenticator))
            what = f'to start plan {plan_id}' if answer.announce == 0 else \
                f'for cell {answer.announce}'
            self.get_logger().info(f'ready {what} at t = '
                                   f'{stamp_seconds(joints.header.stamp):.3f} s')
        self._publish(answer.command, joints.header.stamp)

    def _report(self, answer: Answer) -> None:
        command = answer.command
        if command.reason is Reason.OUTSIDE:
            self.get_logger().error(f'state left the cell ({command.detail}): braking',
                                    throttle_duration_sec=2.0)
        elif command.reason is Reason.TOO_OLD:
            self.get_logger().warning(f'state {command.detail}: braking',
                                      throttle_duration_sec=2.0)
        elif command.reason is Reason.INVALID:
            self.get_logger().warning('state with NaN or wrong size: braking',
                                      throttle_duration_sec=2.0)
        elif command.reason is Reason.TEAM_START:
            self.get_logger().info(f'holding: {command.reason.value} ({command.detail})',
                                   throttle_duration_sec=2.0)
        elif command.reason is Reason.ALARM:
            self.get_logger().error(f'{command.detail}: braking', throttle_duration_sec=2.0)
        elif command.reason is Reason.MISMATCH:
            self.get_logger().warning(f'{command.reason.value}: {command.detail}',
                                      throttle_duration_sec=2.0)
        if answer.cell_changed and self.agent.plan is not None:
            n = len(self.agent.plan.cells)
            if answer.resumed:
                self.get_logger().warning(
                    f'resuming in cell {answer.cell + 1} of {n} (from the others\' '
                    'announcements and this robot\'s state)')
            note = self._thin_way(answer.cell)
            self.get_logger().info(f'executing cell {answer.cell + 1} of {n}'
                                   + (f'; {note}' if note else ''))

    def _thin_way(self, cell: int) -> str | None:
        """Where the executing cell's region is thin along the object's way
        (way_room.py, measured while the plan is prepared), for the log;
        None where it is not."""
        plan, rooms = self._way_rooms
        if plan is not self.agent.plan or not 0 <= cell < len(rooms):
            return None
        governor = self.agent.gains.governor
        return thin_way_note(self._way_rooms[1][cell], governor.free_clearance,
                             governor.max_speed)

    def _now(self) -> float | None:
        """The simulator's time, s (None without use_sim_time or before the
        first /clock: wall time and simulated time cannot be compared)."""
        if not self.use_sim_time:
            return None
        now = self.get_clock().now().nanoseconds
        return None if now == 0 else now * 1e-9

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
        stable = (now - self._ready_publishers[1]).nanoseconds * 1e-9
        return self.agent.others_heard >= self.scenario.n_robots - 1 or \
            stable >= ANNOUNCEMENT_SETTLE

    def _watchdog(self) -> None:
        self._try_answer()  # a state held back while the announcements settled
        now = self.wall.now()
        starved = self._last_watchdog is not None and \
            (now - self._last_watchdog).nanoseconds * 1e-9 > STARVED * WATCHDOG_PERIOD
        self._last_watchdog = now
        if starved:
            # This process itself did not run (a busy machine): the states may
            # wait in its queues. Judge them once the executor has taken them.
            return
        with self._answering:
            if self.last_state_wall is None or self.joints is None:
                return
            if stamp_seconds(self.joints.header.stamp) != self.agent.answered:
                return  # the latest state is not answered yet: a stop now would be its answer
            age = (self.wall.now() - self.last_state_wall).nanoseconds * 1e-9
            if age > self.state_timeout:
                text = f'no state for {age:.1f} s: stopping (braking)'
                # The simulator's clock not past the latest state: the world
                # itself waits (lock-step, for a robot still preparing; or it
                # has ended), nothing is lost. One call site per severity.
                if self._world_waits():
                    self.get_logger().info(
                        text + '; the simulated clock has not moved since (a lock-step '
                        'world waiting for a robot, or the simulator stopped)',
                        throttle_duration_sec=5.0)
                else:
                    self.get_logger().warning(text, throttle_duration_sec=5.0)
                self._publish(self.agent.stale(f'no state for {age:.1f} s'),
                              self.joints.header.stamp)

    def _world_waits(self) -> bool:
        """Whether the simulator's clock (use_sim_time) has not gone past the
        latest joint state: no state is missing, the world has not moved."""
        now = self._now()
        if now is None:   # the simulated clock still at 0: nothing has moved yet
            return True
        return self.joints is not None and now <= stamp_seconds(self.joints.header.stamp) + 1e-9


def main(args=None) -> None:
    # The namespace robot_<id> depends on a parameter, read before the node exists.
    sys.exit(run_node('robot', lambda: RobotNode(checked_override('robot', 'robot_id')),
                      args=args))


if __name__ == '__main__':
    main()
