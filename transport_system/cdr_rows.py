"""The few fields a run's metrics need, read straight from the serialised
states of a recording, without building ROS messages.

A recording holds about six thousand states a simulated second (odometry,
every robot's joint states and grasp wrench, the safety status, at 1 kHz);
rclpy's deserialisation builds every nested message object of each, which
was two thirds of reading a recording (17 of 25 s on a 10 s run). These
readers walk the CDR encoding (little-endian XCDR1, as rmw_fastrtps writes
it: a 4-byte encapsulation header, then every primitive aligned to its size
from the end of that header) only as far as the fields kept.

Each returns None for anything it does not expect (another encapsulation, a
safety status that lists contacts), and the caller decodes that message in
full instead: the result is the same either way (tests/test_recording_rows.py).
"""
from __future__ import annotations

import struct

_LITTLE_ENDIAN_CDR = b'\x00\x01'
_ORIGIN = 4     # the encapsulation header's length: alignment counts from here


class _Cursor:
    """A position in a serialised message (bytes from the buffer's start)."""

    def __init__(self, data: bytes):
        self.data = data
        self.at = _ORIGIN

    def align(self, size: int) -> None:
        self.at += -(self.at - _ORIGIN) % size

    def unpack(self, fmt: str, size: int) -> tuple:
        """``fmt``'s values (all of one ``size``), aligned to ``size``."""
        self.align(size)
        values = struct.unpack_from('<' + fmt, self.data, self.at)
        self.at += struct.calcsize('<' + fmt)
        return values

    def skip_string(self) -> None:
        (length,) = self.unpack('I', 4)   # the characters and the terminating NUL
        self.at += length

    def header_stamp(self) -> int:
        """A std_msgs/Header's stamp in integer nanoseconds (its frame_id skipped)."""
        sec, nanosec = self.unpack('iI', 4)
        self.skip_string()
        return sec * 1_000_000_000 + nanosec


def _cursor(data: bytes) -> _Cursor | None:
    return _Cursor(data) if data[:2] == _LITTLE_ENDIAN_CDR and len(data) >= 12 else None


def header_stamp(data: bytes) -> int | None:
    """The stamp (ns) of a message that begins with a std_msgs/Header."""
    c = _cursor(data)
    if c is None:
        return None
    sec, nanosec = c.unpack('iI', 4)
    return sec * 1_000_000_000 + nanosec


def odometry_row(data: bytes) -> tuple[int, tuple[float, ...]] | None:
    """A nav_msgs/Odometry's (stamp ns, (x, y, z, qx, qy, qz, qw, vx, vy, vz,
    wx, wy, wz)): its pose and twist, without the covariances."""
    c = _cursor(data)
    if c is None:
        return None
    try:
        stamp = c.header_stamp()
        c.skip_string()                       # child_frame_id
        pose = c.unpack('7d', 8)
        c.at += 36 * 8                        # the pose's covariance
        twist = c.unpack('6d', 8)
    except struct.error:
        return None
    return stamp, pose + twist


def joint_positions(data: bytes) -> tuple[int, tuple[float, ...]] | None:
    """A sensor_msgs/JointState's (stamp ns, positions)."""
    c = _cursor(data)
    if c is None:
        return None
    try:
        stamp = c.header_stamp()
        (names,) = c.unpack('I', 4)
        for _ in range(names):
            c.skip_string()
        (n,) = c.unpack('I', 4)
        positions = c.unpack(f'{n}d', 8) if n else ()
    except struct.error:
        return None
    return stamp, positions


def wrench_row(data: bytes) -> tuple[int, tuple[float, float, float]] | None:
    """A geometry_msgs/WrenchStamped's (stamp ns, (force x, force y, torque z))."""
    c = _cursor(data)
    if c is None:
        return None
    try:
        stamp = c.header_stamp()
        fx, fy, _, _, _, tz = c.unpack('6d', 8)
    except struct.error:
        return None
    return stamp, (fx, fy, tz)


def safety_row(data: bytes) -> tuple[int, tuple[int, float]] | None:
    """A transport_msgs/SafetyStatus's (stamp ns, (collision_count,
    max_grasp_violation)) when it lists no contact (None otherwise: its
    contacts are read from the decoded message)."""
    c = _cursor(data)
    if c is None:
        return None
    try:
        stamp = c.header_stamp()
        (count,) = c.unpack('Q', 8)
        (contacts,) = c.unpack('I', 4)
        if contacts:
            return None
        (violation,) = c.unpack('d', 8)
    except struct.error:
        return None
    return stamp, (count, violation)
