"""Whether a topic that must have one publisher has two (docs/robustness.md,
"Hostile inputs"): a second node publishing a robot's effort command or the
object's odometry is an alarm, not an input.

The graph alone cannot say it: a killed publisher stays in it until its
lease runs out, and a restarted one is a second entry meanwhile. The
samples can: every DDS writer numbers its own samples
(``publication_sequence_number`` of rclpy's message info), so one publisher's
numbers only rise, a restarted one starts again once, and two publishing at
once make them step back again and again. ``SourceWatch`` raises the alarm
at the second step back within ``WINDOW`` s and holds it until ``WINDOW``
s pass without one. (Who the publishers are comes from the graph:
``publishers_text``.)
"""
from __future__ import annotations

from collections import deque

WINDOW = 1.0    # s (wall time of the receiver)


class SourceWatch:
    """The publication sequence numbers of one topic, sample by sample."""

    def __init__(self, window: float = WINDOW):
        self.window = window
        self.last: int | None = None
        self._back: deque[float] = deque()   # when the numbers stepped back

    def sample(self, sequence: int | None, now: float) -> bool:
        """One sample with ``sequence`` (None: the middleware gives none)
        received at ``now`` (s); whether the alarm is raised."""
        if sequence is not None:
            if self.last is not None and sequence <= self.last:
                self._back.append(now)
            self.last = sequence
        return self.alarm(now)

    def alarm(self, now: float) -> bool:
        while self._back and self._back[0] < now - self.window:
            self._back.popleft()
        return len(self._back) >= 2


def publishers_text(infos) -> str:
    """The publishing nodes of rclpy's ``get_publishers_info_by_topic``, in words."""
    names = sorted({f'{i.node_namespace.rstrip("/")}/{i.node_name}' for i in infos})
    return ', '.join(names) if names else 'unknown nodes'
