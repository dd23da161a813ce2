"""The per-run key and the authenticator of /plan and /ready
(transport_common/authentication.py, transport_common/ros/authenticated.py):
an authentic message passes once; an unsigned, tampered, foreign-key or
replayed one does not; bad key files are refused naming the file."""
from __future__ import annotations

import os

import pytest

from transport_common.authentication import (
    Authenticator,
    DropCount,
    KeyFileError,
    Verdict,
    create_key_file,
    load_key,
)
from transport_common.ros.authenticated import check, sign
from transport_msgs.msg import Ready


def test_a_key_file_is_private_and_bad_ones_are_refused_by_name(tmp_path):
    path = create_key_file(tmp_path / 'run.key')
    assert os.stat(path).st_mode & 0o777 == 0o600
    assert len(load_key(path)) == 32
    with pytest.raises(FileExistsError):
        create_key_file(path)   # never overwritten
    os.chmod(path, 0o644)
    with pytest.raises(KeyFileError, match='readable by others'):
        load_key(path)
    short = tmp_path / 'short.key'
    short.write_text('abc\n')
    short.chmod(0o600)
    with pytest.raises(KeyFileError, match=r'short\.key.*64 hex digits'):
        load_key(short)
    with pytest.raises(KeyFileError, match='missing.key'):
        load_key(tmp_path / 'missing.key')
    with pytest.raises(KeyFileError, match='not a regular file'):
        load_key(tmp_path)


def _pair(tmp_path) -> tuple[Authenticator, Authenticator]:
    key = load_key(create_key_file(tmp_path / 'run.key'))
    return Authenticator(key), Authenticator(key)


def test_an_authentic_announcement_passes_once(tmp_path):
    sender, receiver = _pair(tmp_path)
    msg = sign(Ready(plan_id=0, robot_id=1, cell_index=2), sender)
    assert len(msg.auth) == 32 and msg.auth_stamp > 0
    assert check(msg, receiver, 'robot_1') is Verdict.AUTHENTIC
    assert check(msg, receiver, 'robot_1') is Verdict.REPLAYED       # the same again
    later = sign(Ready(plan_id=0, robot_id=1, cell_index=3), sender)
    assert later.auth_stamp > msg.auth_stamp
    assert check(later, receiver, 'robot_1') is Verdict.AUTHENTIC


def test_unsigned_tampered_and_foreign_messages_are_refused(tmp_path):
    sender, receiver = _pair(tmp_path)
    assert check(Ready(robot_id=1, cell_index=2), receiver, 'robot_1') is Verdict.UNSIGNED
    msg = sign(Ready(robot_id=1, cell_index=2), sender)
    msg.cell_index = 3   # any field changed after signing
    assert check(msg, receiver, 'robot_1') is Verdict.FORGED
    msg = sign(Ready(robot_id=1, cell_index=2), sender)
    msg.auth_stamp += 1  # the stamp is authenticated too: a replay cannot be made fresh
    assert check(msg, receiver, 'robot_1') is Verdict.FORGED
    other = Authenticator(load_key(create_key_file(tmp_path / 'other.key')))   # another run's
    assert check(sign(Ready(robot_id=1), other), receiver, 'robot_1') is Verdict.FORGED
    # Without a key nothing is signed and everything passes (the unauthenticated system).
    assert check(sign(Ready(robot_id=1), None), None, 'robot_1') is Verdict.AUTHENTIC


def test_drops_are_counted_per_sender_and_the_first_is_said():
    drops = DropCount()
    assert drops.add('robot_0', Verdict.FORGED)
    assert not drops.add('robot_0', Verdict.REPLAYED)
    assert drops.add('robot_1', Verdict.UNSIGNED)
    assert drops.total == 3
