"""The ``/ready`` announcements that count, and the cells they start.

Robots agree to move to the next cell by announcing on one topic, which
anybody in the domain can publish on. The robots (transport_robot.agent), the
run's observer and its metrics all count an announcement "robot k is ready
for cell c, at stamp s" only when a robot could have made it
(docs/robustness.md, "Hostile inputs"):

* robot k exists and cell c is a cell of the plan other than the first;
* s is finite, not older than the plan and not ahead of the states seen when
  it arrived (by more than ``FUTURE_STAMP``);
* c is at most two ahead of the cell executed when it arrived, and s is not
  before cell c - 1 started (a robot announces c while it executes c - 1);
* a repeat (c not above robot k's highest so far) comes at least
  ``REPEAT_INTERVAL`` s after robot k's last counted announcement: repeats
  carry nothing, so a flood of them is refused.

Which cell is executed follows the controller's rule (transport_robot.
controller, ``ready_delay``): cell c starts ``ready_delay`` after the last
robot's first announcement for c (or a later cell). Times in s, on the
shared clock of the states' stamps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol, Sequence

import numpy as np

FUTURE_STAMP = 1.0        # s an announcement's stamp may be ahead of the latest state
PAST_STAMP = 1.0          # s a robot's stamp may precede its own switch (it may switch late)
REPEAT_INTERVAL = 0.05    # s between two repeats from one robot that count
_EPS = 1e-9


class AnnouncementLike(Protocol):
    @property
    def robot_id(self) -> int: ...
    @property
    def cell_index(self) -> int: ...
    @property
    def stamp(self) -> float: ...


def cell_starts(ready: Sequence[AnnouncementLike], n_robots: int, n_cells: int,
                ready_delay: float) -> np.ndarray:
    """(n_cells,) the time (s) each cell starts: cell 0 at -inf, cell c at the
    last robot's first announcement for c (or a later cell) plus the delay;
    inf for a cell never entered."""
    starts = np.full(n_cells, math.inf)
    if n_cells:
        starts[0] = -math.inf
    for c in range(1, n_cells):
        per_robot = [min((r.stamp for r in ready if r.robot_id == k and r.cell_index >= c),
                         default=math.inf) for k in range(n_robots)]
        starts[c] = max(max(per_robot) + ready_delay, starts[c - 1])
    return starts


def executing_cell(t: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """(n,) index of the cell executed at each time of ``t``."""
    return np.searchsorted(starts[1:] - _EPS, t, side='right')


@dataclass
class Announcements:
    """The announcements that count, offered one by one in order of arrival."""

    n_robots: int
    n_cells: int
    ready_delay: float
    plan_stamp: float = 0.0
    accepted: list = field(default_factory=list)    # every counted announcement
    refused: int = 0
    _news: list = field(default_factory=list)       # each robot's rises: what starts cells
    _highest: dict = field(default_factory=dict)    # robot -> highest cell announced
    _last: dict = field(default_factory=dict)       # robot -> arrival of its last counted
    _starts: np.ndarray | None = None

    @property
    def starts(self) -> np.ndarray:
        if self._starts is None:
            self._starts = cell_starts(self._news, self.n_robots, self.n_cells, self.ready_delay)
        return self._starts

    def executing(self, t: float) -> int:
        return int(executing_cell(np.array([t]), self.starts)[0]) if self.n_cells else 0

    def why_not(self, r: AnnouncementLike, arrival: float) -> str:
        """Why announcement ``r``, arriving at ``arrival`` (s), does not count ('' if it does)."""
        k, c, s = r.robot_id, r.cell_index, r.stamp
        if not 0 <= k < self.n_robots:
            return f'no robot_{k} in this scenario'
        if not 1 <= c < self.n_cells:
            return f'no cell {c} to be ready for (the plan has {self.n_cells})'
        if not math.isfinite(s) or s < self.plan_stamp - _EPS:
            return f'stamp {s:.3f} s is older than the plan ({self.plan_stamp:.3f} s)'
        if s > arrival + FUTURE_STAMP:
            return f'stamp {s:.3f} s is ahead of the latest state ({arrival:.3f} s)'
        executing = self.executing(arrival)
        if c > executing + 2:
            return f'cell {c} is more than two ahead of the executed {executing}'
        if s < self.starts[c - 1] - _EPS:
            return (f'stamp {s:.3f} s is before cell {c - 1} started '
                    f'({self.starts[c - 1]:.3f} s)')
        if c <= self._highest.get(k, 0) and \
                arrival - self._last.get(k, -math.inf) < REPEAT_INTERVAL:
            return f'a repeat within {REPEAT_INTERVAL} s of the last announcement counted'
        return ''

    def offer(self, r: AnnouncementLike, arrival: float | None = None) -> str:
        """Count ``r`` if it may count (``arrival`` defaults to its stamp); the
        reason it does not, or ''."""
        arrival = r.stamp if arrival is None or not math.isfinite(arrival) else arrival
        why = self.why_not(r, arrival)
        if why:
            self.refused += 1
            return why
        self.accepted.append(r)
        self._last[r.robot_id] = arrival
        if r.cell_index > self._highest.get(r.robot_id, 0):
            self._highest[r.robot_id] = r.cell_index
            self._news.append(r)
            self._starts = None
        return ''


def counted(ready: Sequence, n_robots: int, n_cells: int, ready_delay: float,
            plan_stamp: float = 0.0) -> Announcements:
    """The announcements of a recording that count, offered in order of
    arrival (their ``received`` time, else their stamp)."""
    def arrival(r) -> float:
        t = getattr(r, 'received', math.nan)
        return t if math.isfinite(t) else r.stamp
    out = Announcements(n_robots, n_cells, ready_delay, plan_stamp)
    for r in sorted(ready, key=arrival):
        out.offer(r, arrival(r))
    return out
