"""Signing and checking ROS messages that carry an authenticator
(``auth_stamp``, ``auth``: transport_msgs/Ready and CellPlan), with the
per-run key of transport_common/authentication.py.

The HMAC covers a canonical encoding of every field but ``auth`` (so
``auth_stamp`` is authenticated too): not the CDR bytes, whose alignment
padding a publisher leaves uninitialised (measured: the same plan's bytes
differed in 40 padding bytes between sender and receiver). The sender
encodes the message as it will arrive (serialised and read back: a float32
field holds the rounded value there)."""
from __future__ import annotations

import array
import struct

from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message

from transport_common.authentication import (
    Authenticator,
    DropCount,
    KeyFileError,
    Verdict,
    load_key,
)
from transport_common.parameters import ParameterError


def authenticator_from_parameter(node: Node, key_file: str) -> Authenticator | None:
    """The node's authenticator from its ``key_file`` parameter ('' none:
    the node says once that it runs unauthenticated). A key file that
    cannot be used is a ParameterError (exit 2 at start)."""
    if not key_file:
        node.get_logger().warning(
            'no key_file: /plan and /ready are not authenticated, so any process in this ROS '
            'domain can speak for the planner or a robot (./transport run and serve make a '
            'key per run; docs/robustness.md, "Authentication")')
        return None
    try:
        return Authenticator(load_key(key_file))
    except KeyFileError as exc:
        raise ParameterError(f'parameter key_file: {exc}') from None


def _encode(value, out: list[bytes]) -> None:
    """``value`` (a message, sequence or scalar) appended to ``out`` unambiguously."""
    if hasattr(value, 'get_fields_and_field_types'):
        for name in value.get_fields_and_field_types():
            if name != 'auth':
                _encode(getattr(value, name), out)
    elif isinstance(value, (bytes, bytearray)):
        out += [b'b%d:' % len(value), bytes(value)]
    elif isinstance(value, array.array):   # numeric sequences: as doubles or int64
        out += [b'a%d:' % len(value),
                array.array('d' if value.typecode in 'fd' else 'q', value).tobytes()]
    elif isinstance(value, (list, tuple)):
        out.append(b'l%d:' % len(value))
        for v in value:
            _encode(v, out)
    elif isinstance(value, str):
        raw = value.encode('utf-8', 'surrogatepass')
        out += [b's%d:' % len(raw), raw]
    elif isinstance(value, bool):
        out.append(b'T' if value else b'F')
    elif isinstance(value, int):
        out.append(b'i%d;' % value)
    elif isinstance(value, float):
        out.append(b'd' + struct.pack('<d', value))
    else:   # numpy arrays and scalars, as rclpy may hold them
        import numpy as np
        arr = np.asarray(value)
        out += [b'n%d:' % arr.size, arr.astype(np.float64 if arr.dtype.kind == 'f'
                                               else np.int64).tobytes()]


def payload(msg) -> bytes:
    """What the HMAC covers: every field of ``msg`` but ``auth``."""
    out: list[bytes] = [type(msg).__name__.encode(), b';']
    _encode(msg, out)
    return b''.join(out)


def sign(msg, authenticator: Authenticator | None):
    """``msg`` with its authenticator set (unchanged without a key); returns it."""
    if authenticator is None:
        return msg
    msg.auth_stamp = authenticator.next_stamp()
    msg.auth = []
    arrived = deserialize_message(serialize_message(msg), type(msg))   # as it will arrive
    msg.auth = list(authenticator.tag(payload(arrived)))
    return msg


def check(msg, authenticator: Authenticator | None, sender: str) -> Verdict:
    """Whether ``msg`` (claiming to come from ``sender``) is authentic and
    not a replay; every message is, without a key."""
    if authenticator is None:
        return Verdict.AUTHENTIC
    return authenticator.check(payload(msg), bytes(msg.auth), sender, int(msg.auth_stamp))


class MessageGate:
    """One node's check of what it receives: authentic messages pass; the
    others are counted (``dropped``) and logged once per sender."""

    def __init__(self, node: Node, authenticator: Authenticator | None):
        self.node = node
        self.authenticator = authenticator
        self.dropped = DropCount()

    def passes(self, msg, topic: str, sender: str) -> bool:
        verdict = check(msg, self.authenticator, sender)
        if verdict is Verdict.AUTHENTIC:
            return True
        if self.dropped.add(sender, verdict):
            self.node.get_logger().warning(
                f'dropped a message on {topic} claiming to be from {sender}: {verdict.value} '
                '(further ones from it are dropped silently and counted)')
        return False
