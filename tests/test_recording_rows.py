"""transport_system/cdr_rows.py: the fields read straight from serialised
states are exactly those of the decoded messages, and anything the readers
do not expect is left to full decoding."""
from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from transport_common.ros.interfaces import odometry_message, stamp_from_seconds
from transport_msgs.msg import Contact, SafetyStatus
from transport_system import cdr_rows
from transport_system.recording import _fast_odom_row, _odom_row

RNG = np.random.default_rng(7)


@pytest.mark.parametrize('frame', ['world', 'w', 'a_longer_frame_name'])   # every padding
def test_odometry_rows_are_the_decoded_pose_and_twist(frame):
    for _ in range(20):
        pose = [*RNG.uniform(-50, 50, 2), RNG.uniform(-math.pi, math.pi)]
        twist = RNG.normal(size=3)
        msg = odometry_message(pose, twist, stamp_from_seconds(RNG.uniform(0, 1e4)), frame,
                               child_frame_id=frame[::-1] + 'x')
        stamp, row = _fast_odom_row(serialize_message(msg))
        assert stamp == msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        assert row == _odom_row(msg)


@pytest.mark.parametrize('n', [0, 1, 4, 7])
def test_joint_positions_are_the_decoded_ones(n):
    names = [f'joint_{i}' * (i + 1) for i in range(n)]
    msg = JointState(name=names, position=list(RNG.normal(size=n)),
                     velocity=list(RNG.normal(size=n)), effort=list(RNG.normal(size=n)))
    msg.header.stamp = stamp_from_seconds(12.345)
    msg.header.frame_id = 'base'
    stamp, positions = cdr_rows.joint_positions(serialize_message(msg))
    assert stamp == 12_345_000_000 and positions == tuple(msg.position)


def test_wrench_rows_are_the_decoded_force_and_torque():
    msg = WrenchStamped()
    msg.header.stamp = stamp_from_seconds(3.001)
    msg.header.frame_id = 'world'
    w = msg.wrench
    w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z = RNG.normal(size=6)
    stamp, row = cdr_rows.wrench_row(serialize_message(msg))
    assert stamp == 3_001_000_000 and row == (w.force.x, w.force.y, w.torque.z)
    assert cdr_rows.header_stamp(serialize_message(msg)) == stamp


def test_a_safety_status_is_read_unless_it_lists_contacts():
    msg = SafetyStatus(collision_count=3, max_grasp_violation=0.00125)
    msg.header.stamp = stamp_from_seconds(9.5)
    msg.header.frame_id = 'world'
    assert cdr_rows.safety_row(serialize_message(msg)) == (9_500_000_000, (3, 0.00125))
    msg.contacts = [Contact(body1='robot_0_base', body2='wall_3')]
    assert cdr_rows.safety_row(serialize_message(msg)) is None   # decoded in full


def test_what_the_readers_do_not_expect_is_left_to_decoding():
    data = bytearray(serialize_message(Odometry()))
    assert _fast_odom_row(bytes(data)) is not None
    data[1] = 0   # big-endian CDR
    assert _fast_odom_row(bytes(data)) is None
    assert cdr_rows.joint_positions(serialize_message(Odometry())[:20]) is None   # cut short


def test_the_decoded_fallback_gives_the_same_rows():
    """A message the fast readers leave is decoded in full (recording._decoded_row):
    the rows are the same either way."""
    from transport_common.ros.interfaces import GRASP_WRENCH, JOINT_STATES, OBJECT_ODOM
    from transport_system.recording import _decoded_row
    odom = odometry_message([1.0, -2.0, 0.3], [0.1, 0.2, -0.4], stamp_from_seconds(4.2), 'world')
    joints = JointState(name=['a', 'b'], position=[0.1, -0.2], velocity=[0.0, 0.0])
    joints.header.stamp = stamp_from_seconds(4.2)
    wrench = WrenchStamped()
    wrench.header.stamp = stamp_from_seconds(4.2)
    wrench.wrench.force.x, wrench.wrench.torque.z = 3.0, -1.5
    for name, msg, fast in [(OBJECT_ODOM, odom, _fast_odom_row),
                            (JOINT_STATES, joints, cdr_rows.joint_positions),
                            (GRASP_WRENCH, wrench, cdr_rows.wrench_row)]:
        assert _decoded_row(name, msg) == fast(serialize_message(msg)), name
