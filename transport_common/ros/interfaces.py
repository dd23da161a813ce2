"""The system's ROS interface in one place: every topic name, and the
conversions between messages and arrays that more than one node needs.

Topic names are the public contract of the docs/ros-interface.md's "Topics" table. A
robot's own topics are relative names (``joint_states``) resolved in its
namespace ``robot_<i>``; the simulator, the observer and the recording use
the absolute names from the ``robot_*`` functions, which are the same topics.

Units: SI; poses and twists in the world frame (the odometry's twist too).
"""
from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time as TimeMsg
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from transport_common.kinematics import quaternion_xyzw_to_yaw, yaw_to_quaternion_xyzw

PLAN = '/plan'
PLAN_MARKERS = '/plan_markers'
READY = '/ready'
OBJECT_ODOM = '/object/odom'
SAFETY = '/safety'
CLOCK = '/clock'
FOOTPRINT = '/footprint'
WORKSPACE_MARKERS = '/workspace_markers'
TRANSPORT_OBJECT = '/transport_object'   # the action (transport_msgs/action/TransportObject)

# A robot's own topics, relative to its namespace robot_<i>.
JOINT_STATES = 'joint_states'
EFFORT_COMMAND = 'effort_command'
GRASP_WRENCH = 'grasp_wrench'


def robot_namespace(k: int) -> str:
    return f'robot_{k}'


def robot_topic(k: int, name: str) -> str:
    """The absolute name of robot k's topic ``name`` (JOINT_STATES, ...)."""
    return f'/{robot_namespace(k)}/{name}'


def robot_topics(n_robots: int) -> dict[str, tuple[int, str]]:
    """Every robot topic of a team: absolute name -> (robot index, own name).
    How a recording tells which robot a topic belongs to, without parsing it."""
    return {robot_topic(k, name): (k, name) for k in range(n_robots)
            for name in (JOINT_STATES, EFFORT_COMMAND, GRASP_WRENCH)}


# --------------------------------------------------------------- stamps

def stamp_ns(stamp: TimeMsg) -> int:
    """A builtin_interfaces/Time as integer nanoseconds (exact)."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def stamp_seconds(stamp: TimeMsg) -> float:
    return stamp_ns(stamp) * 1e-9


def stamp_from_seconds(t: float) -> TimeMsg:
    """Seconds (>= 0) as a builtin_interfaces/Time, rounded to the nanosecond."""
    ns = int(round(t * 1e9))
    return TimeMsg(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


# --------------------------------------------------------------- odometry

def odometry_pose_twist(msg: Odometry) -> tuple[np.ndarray, np.ndarray]:
    """([x, y, yaw], [vx, vy, wz]) of an odometry message, world frame."""
    p, q, v = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
    return (np.array([p.x, p.y, quaternion_xyzw_to_yaw(q.x, q.y, q.z, q.w)]),
            np.array([v.linear.x, v.linear.y, v.angular.z]))


def odometry_message(pose, twist, stamp: TimeMsg, frame_id: str,
                     child_frame_id: str = 'object') -> Odometry:
    """The odometry of a planar pose and twist (both in ``frame_id``)."""
    odom = Odometry()
    odom.header.stamp = stamp
    odom.header.frame_id = frame_id
    odom.child_frame_id = child_frame_id
    odom.pose.pose.position.x, odom.pose.pose.position.y = float(pose[0]), float(pose[1])
    o = odom.pose.pose.orientation
    o.x, o.y, o.z, o.w = yaw_to_quaternion_xyzw(float(pose[2]))
    odom.twist.twist.linear.x, odom.twist.twist.linear.y = float(twist[0]), float(twist[1])
    odom.twist.twist.angular.z = float(twist[2])
    return odom


def label_order(names, labels: list[str]) -> list[int] | None:
    """Where each of ``labels`` (a robot's joints:
    transport_common.kinematics.joint_labels) is in a message's ``names``:
    the one rule by which states and commands are read by name, not by
    position. None when ``names`` are empty (a command by position);
    ValueError when they are not exactly these joints."""
    names = list(names)
    if not names:
        return None
    if sorted(names) != sorted(labels):
        raise ValueError(f'joint names {names} are not this robot\'s {labels}')
    return [names.index(label) for label in labels]


def joints_by_name(msg: JointState, labels: list[str]) -> JointState:
    """``msg`` with its joints in the order of ``labels``, read by name
    (label_order); ValueError saying what does not fit (names, lengths)."""
    index = label_order(msg.name, labels)
    if index is None:
        raise ValueError(f'no joint names: this robot\'s are {labels}')
    n = len(labels)
    if len(msg.position) != n or len(msg.velocity) != n:
        raise ValueError(f'{len(msg.position)} positions and {len(msg.velocity)} velocities '
                         f'for {n} joints')
    if index == list(range(n)):
        return msg
    out = JointState(header=msg.header, name=list(labels),
                     position=[msg.position[i] for i in index],
                     velocity=[msg.velocity[i] for i in index])
    if len(msg.effort) == n:
        out.effort = [msg.effort[i] for i in index]
    return out
