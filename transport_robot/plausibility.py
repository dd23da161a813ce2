"""Whether a measured state could follow the last one believed: a state
that jumps further than the physics allows is a fault, not followed
(docs/robustness.md, "Hostile inputs": a forged odometry or joint state
teleporting the object must not steer the robots).

The object and every joint move at most ``MAX_RATE`` (m/s or rad/s: the
governor caps the object at 1 m/s, and no drive here comes near 5), so two
states h seconds apart differ by at most ``MAX_RATE * h + JUMP_TOLERANCE``
in every coordinate (the tolerance: measurement noise). A state beyond that
is refused, and the reference stays the last believed state, so that real
states interleaved with forged ones are still believed. A new track that
stays consistent for ``NEW_TRACK_TIME`` s with no believable state
in between (the world really was reset) is believed from then on.
"""
from __future__ import annotations

import math

import numpy as np

MAX_RATE = 5.0          # m/s or rad/s
JUMP_TOLERANCE = 0.05   # m or rad
NEW_TRACK_TIME = 0.5    # s


def jump(a, b) -> str:
    """Why state ``b`` cannot follow state ``a`` ('' if it can). States
    have ``stamp`` (s), ``pose`` (x, y, theta) and ``z`` (base x, y, yaw,
    then the arm joints); angles are compared the short way round."""
    h = abs(b.stamp - a.stamp)
    d_pose = np.asarray(b.pose, float) - np.asarray(a.pose, float)
    d_z = np.asarray(b.z, float) - np.asarray(a.z, float)
    d_pose[2] = math.remainder(float(d_pose[2]), 2.0 * math.pi)
    d_z[2] = math.remainder(float(d_z[2]), 2.0 * math.pi)
    d = max(float(np.abs(d_pose).max()), float(np.abs(d_z).max(initial=0.0)))
    bound = MAX_RATE * h + JUMP_TOLERANCE
    if d <= bound:
        return ''
    return (f'it jumped {d:.3f} m or rad in {h * 1000:.0f} ms from the last believable state '
            f'(at most {bound:.3f} is physical)')


class JumpGuard:
    """The last believed state, and a candidate new track (see the module)."""

    def __init__(self) -> None:
        self.reference = None
        self._track = None          # the latest refused state
        self._track_since = 0.0     # s: stamp the candidate track began at

    def check(self, state) -> str:
        """'' when ``state`` is believed (and becomes the reference), else why not."""
        if self.reference is None:
            self.reference = state
            return ''
        why = jump(self.reference, state)
        if not why:
            self.reference, self._track = state, None
            return ''
        if self._track is not None and not jump(self._track, state):
            if state.stamp - self._track_since >= NEW_TRACK_TIME:
                self.reference, self._track = state, None   # the world was reset
                return ''
            self._track = state
        else:
            self._track, self._track_since = state, state.stamp
        return why
