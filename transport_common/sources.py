"""Whether a topic that must have one publisher has two (docs/robustness.md,
"Hostile inputs"): a second node publishing a robot's effort command or the
object's odometry is an alarm, not an input.

The graph alone cannot say it: a killed publisher stays in it until its
lease runs out, and a restarted one is a second entry meanwhile. The
samples can: every DDS writer numbers its own samples
(``publication_sequence_number`` of rclpy's message info), so one publisher's
numbers only rise, and a second one makes them step back. ``SourceWatch``
raises the alarm at a step back and holds it until ``WINDOW`` s pass
without one: two publishing at once hold it for as long as both publish.
A restarted publisher (its numbers start again) raises it once, for
``WINDOW`` s: a safe stop, the price of stopping a forgery at its first
sample. (Who the publishers are comes from the graph: ``publishers_text``.)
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
        return bool(self._back)


def publishers_text(infos) -> str:
    """The publishing nodes of rclpy's ``get_publishers_info_by_topic``, in
    words (a node whose name discovery has not brought yet is counted)."""
    known = sorted({f'{i.node_namespace.rstrip("/")}/{i.node_name}' for i in infos
                    if not i.node_name.startswith('_NODE_NAME_UNKNOWN')})
    unknown = len(infos) - len(known)
    return ', '.join(known + ([f'{unknown} not yet named'] if unknown else [])) or \
        'no publisher in the graph yet'
