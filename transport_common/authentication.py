"""Authenticated announcements and plans: a per-run key, an HMAC on every message.

Fast DDS as these wheels build it has no DDS Security, so SROS2 cannot sign
the wire. What the team must trust, the plan on ``/plan`` and the
announcements on ``/ready``, carries an authenticator instead, after
MAVLink 2's message signing: a secret shared by the run's nodes, a time
stamp that grows with every message of a sender (``auth_stamp``, ns), and an
HMAC-SHA256 (RFC 2104, the standard library's ``hmac``) over the message's
serialisation with the authenticator left empty. A message without one,
with a wrong one, or whose stamp is not later than the last its sender's
accepted message had (a replay) is dropped.

The key is 32 random bytes (``secrets``), written as hex into a file only
its owner may read (mode 0600; ``./transport run`` and ``serve`` create one
per run in the output directory and give its path to the nodes as the
``key_file`` parameter). Without a key a node runs unauthenticated, as
before: it neither signs nor checks, and says so once.

Pure Python (no rclpy): the ROS side is transport_common/ros/authenticated.py.
"""
from __future__ import annotations

import enum
import hashlib
import hmac
import os
import secrets
import stat
import time
from pathlib import Path

KEY_BYTES = 32          # the key: as long as SHA-256's block needs no padding of it
TAG_BYTES = 32          # the whole HMAC-SHA256 (MAVLink truncates to 6 bytes for its radio links)


class KeyFileError(ValueError):
    """A key file that cannot be used; the message names the file and why."""


class Verdict(enum.Enum):
    """What the check made of a message."""

    AUTHENTIC = 'authentic'
    UNSIGNED = 'no authenticator'
    FORGED = 'authenticator does not match'
    REPLAYED = 'replayed (its auth_stamp is not later than the sender\'s last)'


def create_key_file(path: str | Path) -> Path:
    """A new random key in ``path`` (created with mode 0600, refused if it exists)."""
    path = Path(path)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, 'w') as f:
        f.write(secrets.token_hex(KEY_BYTES) + '\n')
    return path


def load_key(path: str | Path) -> bytes:
    """The key in ``path``: KeyFileError if it is missing, not a regular file,
    readable by others than its owner (as ssh refuses a private key), or not
    64 hex digits."""
    path = Path(path)
    try:
        st = path.stat()
    except OSError as exc:
        raise KeyFileError(f'{path}: cannot read the key file ({exc.strerror})') from None
    if not stat.S_ISREG(st.st_mode):
        raise KeyFileError(f'{path}: the key file is not a regular file')
    if st.st_mode & 0o077:
        raise KeyFileError(f'{path}: the key file is readable by others (mode '
                           f'{stat.S_IMODE(st.st_mode):04o}; chmod 600 it)')
    text = path.read_text(errors='replace').strip()
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b''
    if len(key) != KEY_BYTES:
        raise KeyFileError(f'{path}: expected {2 * KEY_BYTES} hex digits (a key made by '
                           f'./transport run), got {len(text)} characters')
    return key


class Authenticator:
    """Signs and checks payloads with one key; remembers each sender's
    latest accepted ``auth_stamp`` to refuse replays."""

    def __init__(self, key: bytes):
        self._key = key
        self._latest: dict[str, int] = {}   # sender -> its latest accepted auth_stamp
        self._last_stamp = 0

    def tag(self, payload: bytes) -> bytes:
        return hmac.new(self._key, payload, hashlib.sha256).digest()

    def next_stamp(self) -> int:
        """This sender's next ``auth_stamp``: the wall clock in ns, and always
        later than the previous one (a restarted sender continues from the
        clock, so its stamps stay later than before its restart)."""
        self._last_stamp = max(time.time_ns(), self._last_stamp + 1)
        return self._last_stamp

    def check(self, payload: bytes, tag: bytes, sender: str, stamp: int) -> Verdict:
        """Whether ``tag`` authenticates ``payload`` (which holds ``stamp``) and
        ``stamp`` is later than ``sender``'s last accepted one."""
        if not tag:
            return Verdict.UNSIGNED
        if not hmac.compare_digest(self.tag(payload), bytes(tag)):
            return Verdict.FORGED
        if stamp <= self._latest.get(sender, -1):
            return Verdict.REPLAYED
        self._latest[sender] = stamp
        return Verdict.AUTHENTIC


class DropCount:
    """Messages dropped, per sender and verdict; ``add`` says whether it is
    the first drop from that sender (a node logs once per sender)."""

    def __init__(self):
        self.counts: dict[tuple[str, Verdict], int] = {}

    def add(self, sender: str, verdict: Verdict) -> bool:
        first = not any(s == sender for s, _ in self.counts)
        self.counts[(sender, verdict)] = self.counts.get((sender, verdict), 0) + 1
        return first

    @property
    def total(self) -> int:
        return sum(self.counts.values())
