"""The QoS profiles of every topic. Publishers and subscribers import these,
so a mismatch cannot happen silently (see the docs/ros-interface.md's topic table)."""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: /plan and /plan_markers: published once, kept for late joiners (latched).
PLAN_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: /ready, publisher side: each robot's latest announcement is kept for late joiners.
READY_PUB_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                           reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)


#: Announcements a /ready subscriber buffers between two of its callbacks: a
#: flood by another publisher must not push a robot's announcement out of
#: the history before it is read (docs/robustness.md, "Hostile inputs").
READY_BUFFER = 256


def ready_sub_qos(n_robots: int) -> QoSProfile:
    """/ready, subscriber side: depth >= the robot count, so one late join
    receives every robot's latest announcement, and READY_BUFFER more."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=max(1, n_robots) + READY_BUFFER,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


#: Object state, joint states, effort commands, grasp wrenches, /safety:
#: reliable (lock-step mode needs every sample), volatile, only the newest matters.
STATE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)

# An observer of the states (the planner serving goals):
# best effort, depth 1, so that it never slows the simulator down (a reliable
# reader that falls behind would).
OBSERVER_STATE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                                reliability=ReliabilityPolicy.BEST_EFFORT)

# The run's monitor, which looks at every object state for the goal: best
# effort too (a best-effort reader never slows the writer, whatever its
# depth), with room for a second of states at 100 Hz between two takes.
OBSERVER_EVERY_STATE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                                      reliability=ReliabilityPolicy.BEST_EFFORT)
