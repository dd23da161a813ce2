"""The ``sim`` node: the MuJoCo stand-in for the hardware.

Every control period it publishes the step's state (the object's odometry,
each robot's joint states and grasp wrench, the safety report) and then
``/clock`` from simulation time; it takes each robot's effort command on
``/robot_<i>/effort_command`` (sensor_msgs/JointState, ``effort`` field, the
header stamp echoing the state it answers). For RViz it also publishes the
walls (``/workspace_markers``, latched) and the system's footprint
(``/footprint``, every 0.05 s of simulated time). With ``checkpoint`` set it
saves its complete physical state there every ``checkpoint_period`` and, when
restarted, resumes from it: the robots see a pause, then the run goes on.

* lockstep mode: after publishing the state of time t it waits until every
  robot's command stamped t has arrived, then steps. Runs are exactly
  reproducible whatever the machine's load. While waiting it re-publishes the
  state every 0.5 s (wall time), so robots started late still get it.
* realtime mode: waits, as lockstep does, until every robot has answered
  the first state (a robot still preparing must not be dragged by the
  others), then steps on the wall clock; each command takes effect
  ``command_delay`` after the state it answers, or at the next period when
  it comes later, and holds until the next (the robots compute it for that
  instant: their ``command_lead``); a robot whose latest command came more
  than ``command_timeout`` of simulated time ago is braked by its drives
  (``drive_brake_rate``; throttled warning), as a motor driver's watchdog
  would. Simulated, not wall time: when this node itself is starved by a
  busy machine the world stands still, and no robot is late for it.

The odometry's twist is expressed in the world frame (not the child frame),
like its pose.
"""
from __future__ import annotations

import io
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np
import rclpy
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray

from transport_common.exit_codes import INFEASIBLE as EXIT_INFEASIBLE
from transport_common.exit_codes import LIMIT as EXIT_LIMIT
from transport_common.exit_codes import OK as EXIT_OK
from transport_common.goal import at_goal, goal_errors
from transport_common.parameters import ParameterError
from transport_common.plan import write_atomic
from transport_common.resources import resolve_scenario
from transport_common.ros import interfaces as topics
from transport_common.ros.draining import create_draining_subscription, create_ready_subscription
from transport_common.ros.footprint_markers import footprint_markers, workspace_markers
from transport_common.ros.interfaces import (
    label_order,
    odometry_message,
    stamp_from_seconds,
    stamp_seconds,
)
from transport_common.ros.map_topic import wait_for_map
from transport_common.ros.node_params import declare_parameters
from transport_common.ros.qos import PLAN_QOS, STATE_QOS
from transport_common.ros.recorder import McapRecorder
from transport_common.ros.runner import run_node
from transport_common.scenario import Configuration, load_scenario
from transport_common.sources import SourceWatch, publishers_text
from transport_msgs.msg import CellPlan, Contact, SafetyStatus
from transport_sim.mjcf import TIMESTEP
from transport_sim.physics import (
    CommandBuffer,
    ContactReport,
    SafetyMonitor,
    Simulation,
    StateSample,
)

FOOTPRINT_PERIOD = 0.05  # s of simulated time between /footprint marker arrays
# s: control_period 0 means the mode's own (config/parameters.yaml): 100 Hz in
# both, what the nodes sustain in real time on two cores, and in lock-step
# twice real time on the warehouse (0.4x at 1 kHz; docs/benchmarks.md). The
# physics stays at 1 ms, every step checked and recorded.
MODE_PERIOD = {'lockstep': 0.01, 'realtime': 0.01}


class _CheckedState(NamedTuple):
    """A simulated state, its forbidden contacts and the collision count then."""

    sample: StateSample
    contacts: list[ContactReport]
    collision_count: int


class _StateMessages(NamedTuple):
    """One state as the messages published and recorded."""

    odom: Odometry
    joints: list[JointState]
    wrenches: list[WrenchStamped]
    safety: SafetyStatus


class SimNode(Node):
    """Steps the simulation and translates its state to messages."""

    def __init__(self):
        super().__init__('sim')
        p = declare_parameters(self, 'sim')
        self.frame_id = p['frame_id']
        self.mode = p['mode']
        self.scenario = load_scenario(resolve_scenario(p['scenario']))
        if p['map_topic']:   # the walls of the map a map_server serves, as the planner's
            self.scenario = wait_for_map(self, self.scenario, p['map_topic'], p['map_timeout'])
        self.sim = Simulation(self.scenario)
        if 0.0 < p['control_period'] < TIMESTEP:
            raise ParameterError(f"parameter control_period: {p['control_period']!r} is outside "
                                 f'the range [{TIMESTEP}, 0.1] (0 is the mode\'s own period)')
        period = p['control_period'] or MODE_PERIOD[self.mode]
        self.steps_per_period = max(1, int(round(period / TIMESTEP)))
        self.drive_brake_rate = p['drive_brake_rate']
        self.effort_limit = p['effort_limit']
        n = self.scenario.n_robots
        self.joint_labels = [[name.split('/', 1)[1] for name in self.sim.joint_names[k]]
                             for k in range(n)]
        # One publisher per command topic, or an alarm (transport_common/sources.py).
        self.sources = [SourceWatch() for _ in range(n)]
        self.commands = CommandBuffer([len(x) for x in self.joint_labels], p['command_timeout'],
                                      p['command_delay'] if self.mode == 'realtime' else 0.0)
        self.monitor = SafetyMonitor()
        self.checkpoint = Path(p['checkpoint']) if p['checkpoint'] else None
        self.checkpoint_period = p['checkpoint_period']
        self._next_checkpoint = 0.0
        if self.checkpoint is not None and self.checkpoint.exists():
            self._resume(self.checkpoint)
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)

        self.odom_pub = self.create_publisher(Odometry, topics.OBJECT_ODOM, STATE_QOS)
        self.clock_pub = self.create_publisher(ClockMsg, topics.CLOCK, 10)
        self.safety_pub = self.create_publisher(SafetyStatus, topics.SAFETY, STATE_QOS)
        self.joint_pubs, self.wrench_pubs = [], []
        for k in range(n):
            self.joint_pubs.append(self.create_publisher(
                JointState, topics.robot_topic(k, topics.JOINT_STATES), STATE_QOS))
            self.wrench_pubs.append(self.create_publisher(
                WrenchStamped, topics.robot_topic(k, topics.GRASP_WRENCH), STATE_QOS))
            # Drained: in real time the newest command must reach the next step
            # however slowly this node's loop turns (docs/robustness.md, "Real time").
            create_draining_subscription(self, JointState,
                                         topics.robot_topic(k, topics.EFFORT_COMMAND),
                                         self._command_callback(k), STATE_QOS, STATE_QOS.depth)
        # For RViz: the walls once (latched), the footprint at 20 Hz of simulated time.
        self.footprint_pub = self.create_publisher(MarkerArray, topics.FOOTPRINT, STATE_QOS)
        walls = workspace_markers(self.scenario, self.frame_id)
        self.create_publisher(MarkerArray, topics.WORKSPACE_MARKERS, PLAN_QOS).publish(walls)
        self._next_footprint = 0.0
        self.recorder = McapRecorder(p['record']) if p['record'] else None
        # The recording holds what the shipped Foxglove layout and RViz config
        # draw: the walls (once), the plan's markers (once each) and the footprint.
        self._record(topics.WORKSPACE_MARKERS, walls)
        self.end_after_result = p['end_after_result']
        self.exit_code = EXIT_OK   # what run_node returns once the node ends itself
        self._goal = self.scenario.goal_object   # the latest plan's, once one came
        self._goal_said = False
        if self.recorder is not None or self.end_after_result:
            # Everything else the system says, for the recording (and the plan's status).
            self.create_subscription(CellPlan, topics.PLAN, self._on_plan, PLAN_QOS)
        if self.recorder is not None:
            create_ready_subscription(self, lambda m: self._record(topics.READY, m), n)
            self.create_subscription(MarkerArray, topics.PLAN_MARKERS,
                                     lambda m: self._record(topics.PLAN_MARKERS, m), PLAN_QOS)
        self._last_publish = -1.0
        # Real time starts once every robot has answered the first state: a robot
        # still preparing its plan must not be dragged by the others.
        self.running = self.mode == 'lockstep'
        self.create_timer(0.5, self._waiting_heartbeat, clock=self.wall)
        if self.mode == 'realtime':
            self.create_timer(self.steps_per_period * TIMESTEP, self._realtime_tick,
                              clock=self.wall)
        self.get_logger().info(
            f'scenario {self.scenario.name!r}: {n} robots, {self.sim.model.nbody - 1} bodies, '
            f'{self.sim.model.neq} grasp welds; {self.mode} mode, physics step {TIMESTEP} s, '
            f'state every {self.steps_per_period * TIMESTEP:.3f} s')
        self._publish_state()

    # ------------------------------------------------------------ checkpoints

    def _resume(self, path: Path) -> None:
        """Continue the run saved in ``path`` (a restarted simulator must not
        reset the world the robots are in the middle of)."""
        try:
            with np.load(path) as saved:
                scenario, state, count = str(saved['scenario']), saved['state'], saved['collisions']
            if scenario != self.scenario.name:
                raise ValueError(f'it is of scenario {scenario!r}')
            self.sim.restore(state)
        except (OSError, KeyError, ValueError) as exc:
            raise ParameterError(f'parameter checkpoint: cannot resume from {path}: {exc}') \
                from None
        self.monitor.count = int(count)
        self._next_checkpoint = self.sim.time + self.checkpoint_period
        self.get_logger().warning(f'resumed from checkpoint {path} at t = {self.sim.time:.3f} s')

    def _save_checkpoint(self) -> None:
        buf = io.BytesIO()
        np.savez(buf, scenario=self.scenario.name, state=self.sim.snapshot(),
                 collisions=self.monitor.count)
        write_atomic(self.checkpoint, buf.getvalue())

    # ------------------------------------------------------------ commands

    def _record(self, topic: str, msg, t: float | None = None) -> None:
        """Record ``msg`` at simulated time ``t`` (s; default now)."""
        if self.recorder is not None:
            at = self.sim.time if t is None else t
            self.recorder.write(topic, msg, int(round(at * 1e9)))

    def destroy_node(self):
        if self.recorder is not None:
            self.recorder.close()
            # Not a ROS logger: at Ctrl-C the context (and /rosout) is already gone.
            print(f'[sim] recording written to {self.recorder.path} '
                  f'({self.recorder.count} messages)', flush=True)
        return super().destroy_node()

    def _on_plan(self, msg: CellPlan) -> None:
        self._record(topics.PLAN, msg)
        # One INFO line for each result, whether or not the run ends on it.
        self._goal = (msg.goal.x, msg.goal.y, msg.goal.theta)
        self._goal_said = False
        if msg.status != CellPlan.STATUS_FOUND:
            result = f'the plan is not found (status {msg.status}: {msg.reason or "-"})'
            if self.end_after_result:
                code = EXIT_INFEASIBLE if msg.status == CellPlan.STATUS_INFEASIBLE else EXIT_LIMIT
                self._end(result, code)
            else:
                self.get_logger().info(f'result: {result}; nothing moves')

    def _at_goal(self, t: float, obj) -> None:
        """Say once per plan when the object rests at its goal (and end there
        with end_after_result)."""
        if self._goal_said or t <= 0.0:
            return
        if not at_goal(obj.pose, obj.twist, self._goal)[0]:
            return
        pos, ori = (float(e[0]) for e in goal_errors(obj.pose, self._goal))
        self._goal_said = True
        result = (f'the object rests at the goal at t = {t:.3f} s (position error '
                  f'{pos:.4f} m, orientation error {ori:.4f} rad)')
        if self.end_after_result:
            self._end(result)
        else:
            self.get_logger().info(f'result: {result}')

    def _end(self, result: str, code: int = EXIT_OK) -> None:
        """end_after_result: stop at the first result, as Ctrl-C would; exit
        ``code`` (0 at the goal; 3 infeasible, 4 limit, as ./transport run and
        plan say them)."""
        self.get_logger().info(f'result: {result}; ending (end_after_result, exit {code})')
        self.exit_code = code
        rclpy.try_shutdown()

    def _command_callback(self, k: int):
        def on_command(msg: JointState, info) -> None:
            self.sources[k].sample(info.get('publication_sequence_number'),
                                   self._wall_seconds())
            self._on_command(k, msg)
        return on_command

    def _alarm(self) -> str:
        """Which robot's command topic has two publishers ('' none): then
        every robot's drives brake (the command cannot be trusted, and a team
        must stop together: one robot braking alone would pull at the grasps)."""
        now = self._wall_seconds()
        for k, watch in enumerate(self.sources):
            if watch.alarm(now):
                topic = topics.robot_topic(k, topics.EFFORT_COMMAND)
                who = publishers_text(self.get_publishers_info_by_topic(topic))
                return f'{topic} has more than one publisher ({who})'
        return ''

    def _on_command(self, k: int, msg: JointState) -> None:
        self._record(topics.robot_topic(k, topics.EFFORT_COMMAND), msg)
        effort = list(msg.effort)
        try:   # by name, as the robots read their states (a command by position: no names)
            index = label_order(msg.name, self.joint_labels[k])
            if index is not None and len(effort) != len(index):
                raise ValueError(f'{len(effort)} efforts for {len(index)} joints')
        except ValueError as exc:
            self.get_logger().error(f'robot_{k}: effort command ignored: {exc}',
                                    throttle_duration_sec=2.0)
            return
        if index is not None:
            effort = [effort[i] for i in index]
        effort = self._limited(k, effort)
        stamp = stamp_seconds(msg.header.stamp)
        if (self.mode == 'lockstep' or not self.running) and self.commands.answered_by(k, stamp):
            return  # the first answer to a state counts (a robot's later stop command must
            # not change a step that another robot is still answering: reproducibility;
            # in real time, while the world waits for a teammate: a robot's watchdog stop
            # then was the only command in force at the start, against its teammates' laws)
        # Arrival on the simulated clock: the watchdog below judges a robot's
        # silence against the world's time, which stands still while this
        # node itself is starved (a busy machine), as the robots' answers do.
        if not self.commands.put(k, np.array(effort, float), stamp, self.sim.time):
            self.get_logger().error(f'robot_{k}: malformed effort command (size or NaN); '
                                    'ignored', throttle_duration_sec=2.0)
            return
        if self.mode == 'lockstep' and self.commands.answered(self.sim.time):
            # Every command answers this very state: no wall-clock timeout applies (a
            # robot slower than command_timeout to answer must not zero another's effort).
            self._advance([self.commands.answer(i) for i in range(self.scenario.n_robots)])
        elif not self.running and self.commands.answered(self.sim.time):
            self.running = True
            self.get_logger().info(f'every robot answered the state of t = {self.sim.time:.3f} s:'
                                   ' running in real time')

    def _limited(self, k: int, effort: list[float]) -> list[float]:
        """The effort each drive can apply: clipped to ±effort_limit (a rogue
        or broken command must not put kN through the grasps)."""
        values = np.asarray(effort, float)
        if self.effort_limit <= 0.0 or not np.all(np.isfinite(values)):
            return effort   # (a non-finite command is refused whole, by CommandBuffer.put)
        limited = np.clip(values, -self.effort_limit, self.effort_limit)
        if np.any(np.abs(values) > self.effort_limit):
            self.get_logger().warning(
                f'robot_{k}: effort command beyond effort_limit {self.effort_limit:g}: clipped',
                throttle_duration_sec=2.0)
        return limited.tolist()

    # ------------------------------------------------------------ stepping

    def _advance(self, efforts) -> None:
        """One control period: the physics step by step, each state checked by
        the safety monitor; the last one published to the robots at once, then
        every one recorded (metrics.json sees each 1 ms state whatever the
        control period). Publishing before recording lets the robots compute
        their answers while this node records: in real time the recording
        took most of the period and the answers came a period or two late."""
        alarm = self._alarm()
        if alarm:
            self.get_logger().error(f'{alarm}: every robot\'s drives brake',
                                    throttle_duration_sec=2.0)
            efforts = [self.sim.drive_brake(k, self.drive_brake_rate)
                       for k in range(self.scenario.n_robots)]
        steps = []
        for i in range(self.steps_per_period):
            self.sim.step(efforts, 1)
            if self.recorder is not None or i == self.steps_per_period - 1:
                steps.append(self._checked_state())
            else:
                self._check_safety()   # nothing records it: no sample to take
        self._emit(steps)

    def _realtime_tick(self) -> None:
        if not self.running:
            return  # the world starts once every robot is there (as drives are enabled)
        now = self.sim.time   # the period that starts now, on the simulated clock
        stale = self.commands.stale(now)
        if stale:
            self.get_logger().warning(
                'stale or missing effort command from ' + ', '.join(f'robot_{k}' for k in stale)
                + ': its drives brake', throttle_duration_sec=2.0)
        # The efforts in force over the period that starts now (simulated time).
        efforts = [self.commands.effort(k, now, now) for k in range(self.scenario.n_robots)]
        self._advance([self.sim.drive_brake(k, self.drive_brake_rate) if e is None else e
                       for k, e in enumerate(efforts)])

    def _wall_seconds(self) -> float:
        """The node's one wall clock (steady), s: timers, timeouts, heartbeat."""
        return self.wall.now().nanoseconds * 1e-9

    def _waiting_heartbeat(self) -> None:
        """While the world waits for answers (lock-step, or real time before its
        start), re-publish the state every 0.5 s and say whom it waits for."""
        if self._wall_seconds() - self._last_publish < 0.5 or \
                (self.mode == 'realtime' and self.running):
            return
        missing = self.commands.missing(self.sim.time)
        text = (f'{self.mode}: waiting at t = {self.sim.time:.3f} s for the effort command of '
                + ', '.join(f'robot_{k}' for k in missing))
        # Robots that never sent one are preparing the plan's cells (tens of
        # seconds on a large floor): expected, not a fault. One call site per
        # severity (rclpy refuses one site at two).
        if set(missing) <= set(self.commands.never_sent()):
            self.get_logger().info(text + ' (preparing)', throttle_duration_sec=5.0)
        else:
            self.get_logger().warning(text, throttle_duration_sec=5.0)
        self._publish_state()

    # ------------------------------------------------------------ publishing

    def _publish_state(self) -> None:
        """The current state, checked, published and recorded (the first one,
        and the heartbeat's repeats while the world waits)."""
        self._emit([self._checked_state()])

    def _checked_state(self) -> _CheckedState:
        """The current state with the safety monitor's verdict on it."""
        contacts = self._check_safety()
        return _CheckedState(self.sim.sample(), contacts, self.monitor.count)

    def _emit(self, steps: list[_CheckedState]) -> None:
        """Publish the last of ``steps`` (then /clock), then record them all in
        order; what else a published state triggers (footprint, checkpoint,
        the end at the goal)."""
        last = steps[-1]
        t = last.sample.time
        stamp = stamp_from_seconds(t)
        published = self._state_messages(last)
        self.odom_pub.publish(published.odom)
        for k in range(self.scenario.n_robots):
            self.joint_pubs[k].publish(published.joints[k])
            self.wrench_pubs[k].publish(published.wrenches[k])
        self.safety_pub.publish(published.safety)
        clock = ClockMsg(clock=stamp)
        self.clock_pub.publish(clock)  # state first, then the clock tick
        self._last_publish = self._wall_seconds()
        if self.recorder is not None:
            for step in steps[:-1]:
                self._record_state(self._state_messages(step), step.sample.time)
            self._record_state(published, t)
            self._record(topics.CLOCK, clock)
        obj = last.sample.object
        if t >= self._next_footprint - 1e-9:
            self._next_footprint = t + FOOTPRINT_PERIOD
            joints = tuple(tuple(r.position[3:]) for r in last.sample.robots)
            footprint = footprint_markers(self.scenario, Configuration.at(obj.pose, joints),
                                          self.frame_id, stamp)
            self.footprint_pub.publish(footprint)
            self._record(topics.FOOTPRINT, footprint, t)
        if self.checkpoint is not None and t >= self._next_checkpoint - 1e-9:
            self._next_checkpoint = t + self.checkpoint_period
            self._save_checkpoint()
        self._at_goal(t, obj)

    def _state_messages(self, step: _CheckedState) -> _StateMessages:
        sample = step.sample
        stamp = stamp_from_seconds(sample.time)
        joints, wrenches = [], []
        for k, (robot, effort, w) in enumerate(zip(sample.robots, sample.efforts,
                                                   sample.wrenches)):
            js = JointState(name=self.joint_labels[k], position=robot.position.tolist(),
                            velocity=robot.velocity.tolist(), effort=effort.tolist())
            js.header.stamp = stamp
            joints.append(js)
            ws = WrenchStamped()
            ws.header.stamp = stamp
            ws.header.frame_id = self.frame_id
            ws.wrench.force.x, ws.wrench.force.y, ws.wrench.torque.z = (float(v) for v in w)
            wrenches.append(ws)
        safety = SafetyStatus(collision_count=step.collision_count,
                              max_grasp_violation=sample.grasp_violation)
        safety.header.stamp = stamp
        safety.header.frame_id = self.frame_id
        for c in step.contacts:
            m = Contact(body1=c.body1, body2=c.body2, distance=c.distance)
            m.position.x, m.position.y, m.position.z = c.position
            safety.contacts.append(m)
        odom = odometry_message(sample.object.pose, sample.object.twist, stamp, self.frame_id)
        return _StateMessages(odom, joints, wrenches, safety)

    def _record_state(self, msgs: _StateMessages, t: float) -> None:
        self._record(topics.OBJECT_ODOM, msgs.odom, t)
        for k in range(self.scenario.n_robots):
            self._record(topics.robot_topic(k, topics.JOINT_STATES), msgs.joints[k], t)
            self._record(topics.robot_topic(k, topics.GRASP_WRENCH), msgs.wrenches[k], t)
        self._record(topics.SAFETY, msgs.safety, t)

    def _check_safety(self) -> list:
        """The safety monitor on the current state; a new contact is logged."""
        before = self.monitor.count
        contacts = self.monitor.update(self.sim.contacts())
        if self.monitor.count > before:
            self.get_logger().error(
                f'collision at t = {self.sim.time:.3f} s: ' + '; '.join(
                    f'{c.body1} with {c.body2} ({c.distance * 1000:.1f} mm)' for c in contacts)
                + f' (total {self.monitor.count})')
        return contacts


def main(args=None) -> None:
    sys.exit(run_node('sim', SimNode, args=args))


if __name__ == '__main__':
    main()
