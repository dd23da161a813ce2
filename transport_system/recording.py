"""Reading a run's MCAP recording (written by the ``sim`` node) into arrays.

The recording is the run's ground truth: the simulator's own states, as it
published them, stamped with simulation time. States are aligned by stamp (a
waiting lock-step simulator re-publishes a state; the first copy counts).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
from geometry_msgs.msg import WrenchStamped
from mcap.exceptions import McapError
from mcap.reader import make_reader
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from transport_common.authentication import Authenticator, Verdict
from transport_common.kinematics import quaternion_xyzw_to_yaw
from transport_common.ros.authenticated import check
from transport_common.ros.interfaces import (
    EFFORT_COMMAND,
    GRASP_WRENCH,
    JOINT_STATES,
    OBJECT_ODOM,
    PLAN,
    READY,
    SAFETY,
    odometry_pose_twist,
    robot_topics,
    stamp_ns,
    stamp_seconds,
)
from transport_common.ros.recorder import datatype
from transport_msgs.msg import CellPlan as CellPlanMsg
from transport_msgs.msg import Ready, SafetyStatus
from transport_system import cdr_rows


class RecordingError(ValueError):
    """A recording that is missing or lacks what a run must have recorded."""


@dataclass(frozen=True)
class ReadyRecord:
    """One announcement as recorded: robot, cell it is ready for, its stamp
    (s), when it was received (s, the recorder's clock; nan: unknown), and
    the plan whose cells it counts (Ready.plan_id)."""

    robot_id: int
    cell_index: int
    stamp: float
    received: float = math.nan
    plan_id: int = 0


@dataclass
class RunRecording:
    """A run's states, one row per simulator state (world frame, SI units).

    ``t`` (n,) s; ``pose`` (n, 3) object x, y (m), yaw (rad, in (-pi, pi]);
    ``twist`` (n, 3) object vx, vy (m/s), omega (rad/s), world frame;
    ``joints[k]`` (n, 3 + N_A - 1) robot k's base x, y, yaw then arm joints;
    ``wrench[k]`` (n, 3) the force (N) and torque about the object's centre of
    mass (N m) robot k's grasp applies to the object; ``collisions`` (n,) the
    safety monitor's running count; ``grasp_violation`` (n,) m; ``ready``:
    every announcement; ``plan_msgs``: every plan published, in order (one
    for a run; one per goal, and per brake, when serving goals);
    ``commands[k]`` (m, 2) robot k's effort commands as the simulator received
    them: its simulated time at arrival and the stamp of the state answered (s)."""

    t: np.ndarray
    pose: np.ndarray
    twist: np.ndarray
    joints: list[np.ndarray]
    wrench: list[np.ndarray]
    collisions: np.ndarray
    grasp_violation: np.ndarray
    contacts: list[tuple[float, str, str]] = field(default_factory=list)
    ready: list[ReadyRecord] = field(default_factory=list)
    plan_msgs: list[CellPlanMsg] = field(default_factory=list)
    commands: list[np.ndarray] = field(default_factory=list)

    @property
    def n_robots(self) -> int:
        return len(self.joints)


def _odom_row(msg: Odometry) -> tuple[float, ...]:
    return tuple(np.concatenate(odometry_pose_twist(msg)))


def _fast_odom_row(data: bytes) -> tuple[int, tuple[float, ...]] | None:
    """(stamp ns, (x, y, yaw, vx, vy, wz)) read without decoding (cdr_rows)."""
    row = cdr_rows.odometry_row(data)
    if row is None:
        return None
    stamp, (x, y, _, qx, qy, qz, qw, vx, vy, _, _, _, wz) = row
    return stamp, (x, y, quaternion_xyzw_to_yaw(qx, qy, qz, qw), vx, vy, wz)


def _stamp_only(data: bytes) -> tuple[int, None] | None:
    stamp = cdr_rows.header_stamp(data)
    return None if stamp is None else (stamp, None)


def _decoded_row(topic_kind: str, msg) -> tuple[int, object]:
    """What the fast readers give, from a decoded message (their fallback)."""
    stamp = stamp_ns(msg.header.stamp)
    if topic_kind == OBJECT_ODOM:
        return stamp, _odom_row(msg)
    if topic_kind == JOINT_STATES:
        return stamp, tuple(msg.position)
    if topic_kind == GRASP_WRENCH:
        w = msg.wrench
        return stamp, (w.force.x, w.force.y, w.torque.z)
    return stamp, None   # an effort command: only its stamp is kept


# The high-rate topics' fast readers (by the topic's own name): about six
# thousand messages a simulated second, read without building messages.
_FAST: dict[str, Callable[[bytes], tuple[int, Any] | None]] = {
    OBJECT_ODOM: _fast_odom_row, JOINT_STATES: cdr_rows.joint_positions,
    GRASP_WRENCH: cdr_rows.wrench_row, SAFETY: cdr_rows.safety_row, EFFORT_COMMAND: _stamp_only}


def _messages(path: Path, types: dict):
    """Every message on ``types``' topics (topic -> (ROS type, its own name
    for _FAST)), in the file's order (the order written, chunk by chunk: not
    merged into log-time order, which took half of the reading on a 20 s
    run's 137 000 messages; the caller orders what needs it): (topic, MCAP
    message, row) where a fast reader serves the topic (row: (stamp ns,
    fields)), else (topic, MCAP message, ROS message). RecordingError where
    the file is cut short (removed while written, a full disk) or not MCAP,
    or where a topic's schema is not the type it is read as."""
    try:
        with open(path, 'rb') as stream:
            for schema, channel, message in make_reader(stream).iter_messages(
                    topics=list(types), log_time_order=False):
                kind, name = types[channel.topic]
                if schema is not None and schema.name != datatype(kind):
                    raise RecordingError(f'{path}: topic {channel.topic} holds {schema.name}, '
                                         f'not {datatype(kind)}')
                fast = _FAST.get(name)
                if fast is None:
                    yield channel.topic, message, deserialize_message(message.data, kind)
                    continue
                row: tuple[int, object] | None = fast(message.data)
                if row is None:   # not what the reader expects: decode it all
                    msg = deserialize_message(message.data, kind)
                    if name == SAFETY:
                        yield channel.topic, message, msg
                        continue
                    row = _decoded_row(name, msg)
                yield channel.topic, message, row
    except (McapError, EOFError) as exc:
        raise RecordingError(f'{path}: unreadable recording ({type(exc).__name__}: {exc})'
                             ) from None


def read_recording(path: str | Path, n_robots: int,
                   authenticator: Authenticator | None = None) -> RunRecording:
    """The states of the run recorded at ``path``, for ``n_robots`` robots;
    with the run's ``authenticator``, only its authentic plans and
    announcements (in the order recorded, so a replay is one)."""
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f'{path}: no recording (the simulator did not write it)')
    own = robot_topics(n_robots)
    own_types = {JOINT_STATES: JointState, GRASP_WRENCH: WrenchStamped,
                 EFFORT_COMMAND: JointState}
    types = {OBJECT_ODOM: (Odometry, OBJECT_ODOM), SAFETY: (SafetyStatus, SAFETY),
             READY: (Ready, READY), PLAN: (CellPlanMsg, PLAN),
             **{topic: (own_types[name], name) for topic, (_, name) in own.items()}}
    odom: dict[int, tuple] = {}
    safety: dict[int, tuple[int, float]] = {}
    joints: list[dict[int, tuple]] = [dict() for _ in range(n_robots)]
    wrench: list[dict[int, tuple]] = [dict() for _ in range(n_robots)]
    ready: list[ReadyRecord] = []
    contacts: list[tuple[float, str, str]] = []
    plan_msgs: list[tuple[int, CellPlanMsg]] = []
    commands: list[list[tuple[float, float]]] = [[] for _ in range(n_robots)]
    for topic, message, item in _messages(path, types):
        if topic == OBJECT_ODOM:
            odom.setdefault(*item)
        elif topic == SAFETY:
            if isinstance(item, SafetyStatus):    # it lists contacts: decoded
                ns = stamp_ns(item.header.stamp)
                if ns not in safety:
                    contacts += [(ns * 1e-9, c.body1, c.body2) for c in item.contacts]
                item = (ns, (item.collision_count, item.max_grasp_violation))
            safety.setdefault(*item)
        elif topic in (READY, PLAN) and check(
                item, authenticator, 'the planner' if topic == PLAN else f'robot_{item.robot_id}'
        ) is not Verdict.AUTHENTIC:
            continue   # forged, unsigned or replayed: not the run's
        elif topic == READY:
            ready.append(ReadyRecord(item.robot_id, item.cell_index, stamp_seconds(item.stamp),
                                     message.log_time * 1e-9, item.plan_id))
        elif topic == PLAN:
            plan_msgs.append((message.log_time, item))
        else:
            k, name = own[topic]
            ns, row = item
            if name == EFFORT_COMMAND:
                commands[k].append((message.log_time * 1e-9, ns * 1e-9))
            elif name == JOINT_STATES:
                joints[k].setdefault(ns, row)
            else:
                wrench[k].setdefault(ns, row)
    stamps = sorted(s for s in odom if s in safety and all(s in j and s in w for j, w in
                                                              zip(joints, wrench)))
    if not stamps:
        raise RecordingError(f'{path}: no complete simulator state recorded')
    rows = np.array([odom[s] for s in stamps])
    return RunRecording(
        t=np.array(stamps, dtype=np.int64) * 1e-9, pose=rows[:, :3], twist=rows[:, 3:],
        joints=[np.array([j[s] for s in stamps]) for j in joints],
        wrench=[np.array([w[s] for s in stamps]) for w in wrench],
        collisions=np.array([safety[s][0] for s in stamps]),
        grasp_violation=np.array([safety[s][1] for s in stamps]),
        contacts=sorted(contacts),
        ready=sorted(ready, key=lambda r: (r.stamp, r.robot_id, r.received)),
        plan_msgs=[m for _, m in sorted(plan_msgs, key=lambda p: p[0])],
        commands=[np.array(sorted(c), float).reshape(-1, 2) for c in commands])
