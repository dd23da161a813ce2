"""Whether a measurement could follow the last one believed: one that jumps
further than the physics allows is a fault, not followed (docs/robustness.md,
"Hostile inputs": a forged odometry or joint state teleporting the object
must not steer the robots).

The object and every joint move at most ``MAX_RATE`` (m/s or rad/s: the
governor caps the object at 1 m/s, and no drive here comes near 5), so two
measurements h seconds apart differ by at most ``MAX_RATE * h +
JUMP_TOLERANCE`` in every coordinate (the tolerance: measurement noise).
The robot node drops a message beyond that before it becomes its state, and
the reference stays the last believed one, so the real messages between
forged ones are still taken and answered: a forgery changes nothing. A new
track that stays consistent for ``NEW_TRACK_TIME`` s with no believable
message in between (the world really was reset) is believed from then on.
"""
from __future__ import annotations

import math

import numpy as np

MAX_RATE = 5.0          # m/s or rad/s
JUMP_TOLERANCE = 0.05   # m or rad
NEW_TRACK_TIME = 0.5    # s


def jump(t0: float, a, t1: float, b, angles: tuple[int, ...] = ()) -> str:
    """Why values ``b`` at ``t1`` (s) cannot follow values ``a`` at ``t0``
    ('' if they can); coordinates in ``angles`` are compared the short way
    round."""
    d = np.asarray(b, float) - np.asarray(a, float)
    for i in angles:
        d[i] = math.remainder(float(d[i]), 2.0 * math.pi)
    h = abs(t1 - t0)
    largest = float(np.abs(d).max(initial=0.0))
    bound = MAX_RATE * h + JUMP_TOLERANCE
    if largest <= bound:
        return ''
    return (f'it jumped {largest:.3f} m or rad in {h * 1000:.0f} ms from the last believable '
            f'one (at most {bound:.3f} is physical)')


class JumpGuard:
    """The last believed measurement of one input (the object's pose, or a
    robot's joint positions), and a candidate new track (see the module)."""

    def __init__(self, angles: tuple[int, ...] = ()):
        self.angles = angles
        self.reference: tuple[float, np.ndarray] | None = None
        self._track: tuple[float, np.ndarray] | None = None   # the latest refused one
        self._track_since = 0.0     # s: stamp the candidate track began at

    def check(self, stamp: float, values) -> str:
        """'' when ``values`` (of time ``stamp``, s) are believed (and become
        the reference), else why not."""
        values = np.asarray(values, float)
        if self.reference is None or len(values) != len(self.reference[1]) or \
                not np.all(np.isfinite(values)):
            self.reference, self._track = (stamp, values), None   # (NaN: the agent's case)
            return ''
        why = jump(*self.reference, stamp, values, self.angles)
        if not why:
            self.reference, self._track = (stamp, values), None
            return ''
        if self._track is not None and not jump(*self._track, stamp, values, self.angles):
            if stamp - self._track_since >= NEW_TRACK_TIME:
                self.reference, self._track = (stamp, values), None   # the world was reset
                return ''
            self._track = (stamp, values)
        else:
            self._track, self._track_since = (stamp, values), stamp
        return why
