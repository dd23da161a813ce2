"""Recording ROS 2 messages to an MCAP file (opens in Foxglove, replays).

Messages are serialized by rclpy itself (CDR, as on the wire); each topic's
schema is its ``.msg`` definition with every nested definition appended, read
from the installed interface packages (the ``ros2msg`` schema encoding that
rosbag2 uses). The file is written as ``PATH.part`` and renamed to ``PATH``
when the recording is closed, so a reader never sees a half-written file
under the final name.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from mcap.writer import CompressionType, Writer
from rclpy.serialization import serialize_message

_PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16',
               'uint16', 'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
_SEPARATOR = '=' * 80


def _type_name(msg_class) -> tuple[str, str]:
    """('nav_msgs', 'Odometry') for nav_msgs.msg.Odometry."""
    return msg_class.__module__.split('.')[0], msg_class.__name__


def datatype(msg_class) -> str:
    """'nav_msgs/msg/Odometry' for nav_msgs.msg.Odometry: the schema name a
    recording gives the topics of that type."""
    package, name = _type_name(msg_class)
    return f'{package}/msg/{name}'


def _msg_text(package: str, name: str) -> str:
    path = Path(get_package_share_directory(package)) / 'msg' / f'{name}.msg'
    return path.read_text(encoding='utf-8')


def _dependencies(package: str, text: str) -> list[tuple[str, str]]:
    """The (package, type) of every non-primitive field of a .msg text."""
    out = []
    for line in text.splitlines():
        tokens = line.split('#', 1)[0].split()
        if not tokens:
            continue
        base = re.sub(r'\[.*\]$', '', tokens[0])
        base = re.sub(r'<=\d+$', '', base)
        if base in _PRIMITIVES:
            continue  # constants are always primitive too
        pkg, _, typ = base.rpartition('/')
        out.append((pkg.replace('/msg', '') or package, typ))
    return out


def message_definition(msg_class) -> str:
    """The concatenated ``ros2msg`` definition of ``msg_class`` and its nested types."""
    package, name = _type_name(msg_class)
    text = _msg_text(package, name)
    seen, order, stack = set(), [], _dependencies(package, text)
    while stack:
        dep = stack.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        order.append(dep)
        stack.extend(_dependencies(dep[0], _msg_text(*dep)))
    parts = [text.rstrip('\n')]
    for pkg, typ in order:
        parts.append(f'{_SEPARATOR}\nMSG: {pkg}/{typ}\n{_msg_text(pkg, typ).rstrip(chr(10))}')
    return '\n'.join(parts) + '\n'


class McapRecorder:
    """Writes messages of registered topics; ``close()`` finishes the file."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._part = self.path.with_name(self.path.name + '.part')
        self._stream = open(self._part, 'wb')
        self._writer = Writer(self._stream, compression=CompressionType.ZSTD)
        self._writer.start(profile='ros2', library='coop_transport')
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self.count = 0

    def _channel(self, topic: str, msg) -> int:
        channel = self._channels.get(topic)
        if channel is None:
            name = datatype(type(msg))
            schema = self._schemas.get(name)
            if schema is None:
                schema = self._writer.register_schema(
                    name, 'ros2msg', message_definition(type(msg)).encode('utf-8'))
                self._schemas[name] = schema
            channel = self._writer.register_channel(topic, 'cdr', schema)
            self._channels[topic] = channel
        return channel

    def write(self, topic: str, msg, time_ns: int) -> None:
        """Record ``msg`` on ``topic`` at ``time_ns`` (log and publish time, ns)."""
        self._writer.add_message(self._channel(topic, msg), int(time_ns),
                                 serialize_message(msg), int(time_ns), self.count)
        self.count += 1

    def close(self) -> None:
        if self._stream.closed:
            return
        self._writer.finish()
        self._stream.close()
        os.replace(self._part, self.path)


def salvage(part: str | Path, path: str | Path) -> int:
    """Rewrite the unfinished recording ``part`` (its writer was killed: no
    summary, maybe a truncated last chunk) as a finished MCAP at ``path``,
    with every message up to the first damaged record, and remove ``part``.
    Returns the number of messages kept."""
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    part, path = Path(part), Path(path)
    tmp = path.with_name(path.name + '.salvage')
    kept = 0
    with open(part, 'rb') as source, open(tmp, 'wb') as target:
        writer = Writer(target, compression=CompressionType.ZSTD)
        writer.start(profile='ros2', library='coop_transport (salvaged)')
        schemas: dict[int, int] = {}
        channels: dict[int, int] = {}
        try:
            for record in StreamReader(source).records:
                if isinstance(record, Schema):
                    schemas[record.id] = writer.register_schema(record.name, record.encoding,
                                                                record.data)
                elif isinstance(record, Channel) and record.schema_id in schemas:
                    channels[record.id] = writer.register_channel(
                        record.topic, record.message_encoding, schemas[record.schema_id],
                        record.metadata)
                elif isinstance(record, Message) and record.channel_id in channels:
                    writer.add_message(channels[record.channel_id], record.log_time,
                                       record.data, record.publish_time, record.sequence)
                    kept += 1
        except Exception:   # the damaged end (EOF mid-record, a cut chunk): stop there
            pass
        writer.finish()
    os.replace(tmp, path)
    part.unlink()
    return kept
