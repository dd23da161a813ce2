"""The traffic rule between teams: which cells a team may reserve next, so
that the teams keep apart (reservation.py) and none waits for ever.

Each team follows its own plan, cells c_0 .. c_{n-1} with swept areas
A_0 .. A_{n-1} (reservation.swept_area). Before it moves, a team holds its
start footprint; it holds A_c while it executes cell c and every cell it
has reserved ahead. It asks for cells in *segments*: from its first cell
not yet reserved up to the first cell whose area meets no cell of another
team's remaining route (from that team's executing cell on), or its last
cell; a segment is granted whole or not at all, when no part of it meets
an area another team holds. A team enters a cell only once it holds it
(its robots hear the announcements for that cell only then), and releases
every cell before the one it executes.

Safety: held areas of different teams never meet, and every team lies in
what it holds, so no two teams touch, whatever their timing.

No deadlock: a team waits only at the end of a segment (or at its start),
whose area meets no other team's remaining route; routes only shrink, so
a waiting team's area never meets what another team will ask for. A team
still at its start may be in the way (its footprint lies in its own A_0),
but it waits itself only for teams that move or are parked, or for a
team whose start lies on its own way. So unless a team's last cell meets
another team's route, or two teams' ways each pass the other's start (a
swap: one must first wait in a bay off the other's way, which the plans
do not have yet), every team arrives; otherwise the team behind waits
until its run's time is up (its record names the team in the way).
The answers depend on the order of the requests only: ``request`` is
called in the teams' order each control period, the same on every run.

Pure: shapely only; no rclpy.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely

from transport_fleet.reservation import ReservationBook

START = -1   # the key of a team's start footprint in the book


@dataclass
class TeamRoute:
    """One team's plan as the traffic rule sees it: ``areas``, every cell's
    swept area (world frame, m), in plan order; ``start``, its footprint
    at the start."""

    name: str
    areas: list
    start: shapely.Geometry


@dataclass
class Traffic:
    """The shared reservation book and each team's progress along its route."""

    routes: list[TeamRoute]
    book: ReservationBook = field(default_factory=ReservationBook)
    executing: dict[str, int] = field(default_factory=dict)    # cell each team executes
    reserved: dict[str, int] = field(default_factory=dict)     # last cell it holds (-1: none)
    messages: int = 0            # requests, grants and releases exchanged
    asked: dict[str, int] = field(default_factory=dict)   # first cell of the standing request
    meets: dict = field(default_factory=dict)   # (team, other) -> bool array [cell, other's cell]

    def __post_init__(self):
        for r in self.routes:
            self.executing[r.name] = 0
            self.reserved[r.name] = -1
            self.book.held.setdefault(r.name, {})[START] = r.start
        for r in self.routes:
            for o in self.routes:
                if o.name != r.name:
                    self.meets[r.name, o.name] = _meeting(r.areas, o.areas)

    def route(self, team: str) -> TeamRoute:
        return next(r for r in self.routes if r.name == team)

    def conflicts(self, team: str, cell: int) -> bool:
        """Whether ``team``'s cell meets a cell of another team's remaining
        route (from the cell that team executes on)."""
        return any(m[cell, self.executing[other]:].any()
                   for (t, other), m in self.meets.items() if t == team)

    def segment(self, team: str) -> list[int]:
        """The cells ``team`` asks for next: from its first cell not yet
        reserved to the first that conflicts with no other team's route, or
        to its last cell (empty: it holds its whole route)."""
        n = len(self.route(team).areas)
        out = []
        for c in range(self.reserved[team] + 1, n):
            out.append(c)
            if not self.conflicts(team, c):
                break
        return out

    def holds(self, team: str, cell: int) -> bool:
        return cell <= self.reserved[team]

    def request(self, team: str) -> str | None:
        """Ask for ``team``'s next segment: None when granted (or nothing is
        left to ask for), else the team holding an area in the way."""
        cells = self.segment(team)
        if not cells:
            return None
        areas = self.route(team).areas
        if self.asked.get(team) != cells[0]:     # a request stands until granted
            self.asked[team] = cells[0]
            self.messages += 1
        other = self.book.reserve_all(team, {c: areas[c] for c in cells})
        if other is None:
            self.messages += 1
            self.reserved[team] = cells[-1]
            if START in self.book.held[team]:    # A_0 holds the start footprint
                self.book.release(team, START)
        return other

    def entered(self, team: str, cell: int) -> None:
        """``team`` executes ``cell`` now: every cell before it is released."""
        if cell <= self.executing[team]:
            return
        for c in range(self.executing[team], cell):
            self.book.release(team, c)
            self.messages += 1
        self.executing[team] = cell


def _meeting(areas: list, others: list) -> np.ndarray:
    """[i, j]: whether area i meets other area j (an R-tree on the others)."""
    out = np.zeros((len(areas), len(others)), bool)
    tree = shapely.STRtree(others)
    for i, a in enumerate(areas):
        for j in tree.query(a, predicate='intersects'):
            out[i, j] = True
    return out
