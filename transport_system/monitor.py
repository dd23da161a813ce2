"""The run's observer node (``./transport run``): it listens to the plan, the
ready announcements and the object's state, and translates them to plain
data for progress and for deciding when the run is over. It publishes
nothing, so it changes nothing in the run it watches.

The object's state is taken best effort: the observer must never slow the
simulator down (a reliable reader that falls behind would). Every state it
receives is kept until it is taken (``take_states``), so that the goal is
judged on each of them, not on the one that happens to be the latest when
the run looks: in real time the object rings about the 1 cm/s of "at rest"
as it arrives, and a run that looked only at the latest state missed the
goal and ended stalled.
"""
from __future__ import annotations

import time
from collections import deque
from typing import Callable

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from transport_common.announcements import Announcements
from transport_common.authentication import Authenticator, DropCount, Verdict
from transport_common.plan import CellPlan, PlanError
from transport_common.ros import interfaces as topics
from transport_common.ros.authenticated import check
from transport_common.ros.draining import create_ready_subscription
from transport_common.ros.interfaces import odometry_pose_twist, stamp_seconds
from transport_common.ros.plan_msgs import plan_from_msg
from transport_common.ros.qos import OBSERVER_EVERY_STATE_QOS, PLAN_QOS
from transport_common.ros.runner import spin_once
from transport_msgs.msg import CellPlan as CellPlanMsg
from transport_msgs.msg import Ready
from transport_system.recording import ReadyRecord


class RunMonitor(Node):
    """``plan`` (CellPlan or None), ``plan_error`` (str), ``ready`` (every
    announcement seen, with the state time it arrived at), ``t``/``pose``/
    ``twist`` (the latest object state: s, [x, y, yaw] m/rad, [vx, vy,
    omega] world frame); ``take_states`` every state received since the
    last take (at most KEPT_STATES)."""

    KEPT_STATES = 1000     # 10 s at 100 Hz: the oldest are dropped beyond it

    def __init__(self, context: Context, n_robots: int, ready_delay: float = 0.0,
                 follow_plans: bool = False, authenticator: Authenticator | None = None):
        self.n_robots, self.ready_delay = n_robots, ready_delay
        # With the run's key, what is not authentic is counted, not taken (authentication.py).
        self.authenticator = authenticator
        self.dropped = DropCount()
        self.follow_plans = follow_plans   # serving goals: each later plan_id is the current plan
        self._counted: Announcements | None = None
        self._offered = 0
        super().__init__('transport_run_monitor', context=context)
        self.plan: CellPlan | None = None
        self.plan_error = ''
        self.ignored_plans = 0     # plans published after the run's
        self.ready: list[ReadyRecord] = []
        self.t: float | None = None
        self.pose = np.zeros(3)
        self.twist = np.zeros(3)
        self._states: deque[tuple[float, np.ndarray, np.ndarray]] = deque(maxlen=self.KEPT_STATES)
        self.create_subscription(CellPlanMsg, topics.PLAN, self._on_plan, PLAN_QOS)
        create_ready_subscription(self, self._on_ready, n_robots)
        self.create_subscription(Odometry, topics.OBJECT_ODOM, self._on_odom,
                                 OBSERVER_EVERY_STATE_QOS)
        self.executor_ = SingleThreadedExecutor(context=context)
        self.executor_.add_node(self)

    def other_nodes(self, wait: float, stopped: Callable[[], bool] = lambda: False) -> list[str]:
        """The other nodes of this domain seen within ``wait`` s of wall time
        (full names), waiting the whole time only when there are none and
        not ``stopped()``."""
        deadline = time.monotonic() + wait
        while True:
            names = sorted(f'{ns.rstrip("/")}/{name}' for name, ns in
                           self.get_node_names_and_namespaces()
                           if name != self.get_name())
            if names or time.monotonic() >= deadline or stopped():
                return names
            self.spin_for(0.05)

    def spin_for(self, seconds: float) -> None:
        spin_once(self.executor_, self, timeout_sec=seconds)

    def _authentic(self, msg, sender: str) -> bool:
        verdict = check(msg, self.authenticator, sender)
        if verdict is not Verdict.AUTHENTIC:
            self.dropped.add(sender, verdict)
        return verdict is Verdict.AUTHENTIC

    def _on_plan(self, msg: CellPlanMsg) -> None:
        if not self._authentic(msg, 'the planner'):
            return
        # The first plan is the run's: the robots keep executing it whatever is
        # published later (a restarted planner's copy, or anybody's forgery), so
        # a later plan, malformed or not, changes nothing here either. Serving
        # goals, a plan with a higher plan_id replaces it, as on the robots.
        later = self.follow_plans and self.plan is not None and msg.plan_id > self.plan.plan_id
        if self.plan is not None and not later:
            self.ignored_plans += 1
            return
        try:
            plan = plan_from_msg(msg)
        except PlanError as exc:
            self.plan_error = str(exc)
            return
        self.plan, self.plan_error = plan, ''
        self._counted, self._offered = None, 0

    def _on_ready(self, msg: Ready) -> None:
        if not self._authentic(msg, f'robot_{msg.robot_id}'):
            return
        stamp = stamp_seconds(msg.stamp)
        self.ready.append(ReadyRecord(msg.robot_id, msg.cell_index, stamp,
                                      stamp if self.t is None else self.t, msg.plan_id))

    def counted(self) -> Announcements | None:
        """The announcements that count (transport_common.announcements) for
        the run's plan, brought up to date; None before the plan."""
        if self.plan is None:
            return None
        if self._counted is None:
            self._counted = Announcements(self.n_robots, len(self.plan.cells), self.ready_delay)
        for r in self.ready[self._offered:]:
            if r.plan_id == self.plan.plan_id:
                self._counted.offer(r, r.received)
        self._offered = len(self.ready)
        return self._counted

    def take_states(self) -> list[tuple[float, np.ndarray, np.ndarray]]:
        """The object states (t, pose, twist) received since the last take, oldest first."""
        states = list(self._states)
        self._states.clear()
        return states

    def _on_odom(self, msg: Odometry) -> None:
        self.t = stamp_seconds(msg.header.stamp)
        self.pose, self.twist = odometry_pose_twist(msg)
        self._states.append((self.t, self.pose, self.twist))
