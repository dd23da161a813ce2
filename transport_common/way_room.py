"""The room the object has where it must pass: along the way the controller
sends it through each cell (from the start, or the transition point into the
cell, to the transition point out of it, or the goal; plan.transition_way),
how far it stays inside the cell's region.

A region's width averaged over the cell (2 area / perimeter) is large for a
cell that covers a whole open area even where it leaves a sliver in an
aisle; the governor's speed is bounded by the clearance where the object is
(ΔE >= 0 of Eq. 15 keeps |p_L - p_G| <= d(p_G, ∂F)), so what matters is the
room along the way. The planner's summary and figure, the robot's log and
the run's metrics all use this one measure. Units: m, world frame.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from transport_common.plan import largest_polygon, transition_way

SPACING = 0.05   # m between the points of a leg where the room is measured
# A way is thin where its room is below this share of the governor's free
# clearance: there the room holds the governor below half its speed cap.
THIN_SHARE = 0.5


@dataclass(frozen=True)
class WayRoom:
    """One cell's leg: its length (m, straight), the least room along it (m:
    the distance from the leg's points to the region's boundary) and where
    that is (x, y), and the median room (m). ``straight``: whether the
    straight leg stays in the region; where it does not (it cuts a corner of
    a region that bends), the object goes round inside the region, and the
    least room is that of the roomiest way round (bottleneck_room; ``at``
    None, the median the least)."""

    length: float
    least: float
    at: tuple[float, float] | None
    median: float
    straight: bool = True


def leg_profile(region, a, b) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The room along the straight leg from ``a`` to ``b`` (x, y) in
    ``region`` (its largest polygon; a point outside it has room 0), every
    SPACING m: the distance along the leg (m), the points (n, 2) and their room (m)."""
    poly = largest_polygon(region) if hasattr(region, 'geoms') else region
    a2, b2 = np.asarray(a[:2], float), np.asarray(b[:2], float)
    length = float(np.hypot(*(b2 - a2)))
    n = max(2, int(np.ceil(length / SPACING)) + 1)
    t = np.linspace(0.0, 1.0, n)
    xy = a2 + t[:, None] * (b2 - a2)
    points = shapely.points(xy)
    room = shapely.distance(poly.boundary, points)
    room[~shapely.covers(poly, points)] = 0.0
    return t * length, xy, room


def bottleneck_room(region, a, b, tolerance: float = 0.005) -> float:
    """The room of the roomiest way from ``a`` to ``b`` (x, y) inside
    ``region`` (m, to ``tolerance``): the largest r for which both lie in one
    piece of the region eroded by r. Bisection on r, from the room the ends
    themselves have."""
    poly = largest_polygon(region) if hasattr(region, 'geoms') else region
    ends = shapely.points([tuple(a[:2]), tuple(b[:2])])
    if not shapely.covers(poly, ends).all():
        return 0.0

    def joined(r: float) -> bool:
        pieces = getattr(poly.buffer(-r), 'geoms', [poly.buffer(-r)])
        return any(shapely.distance(piece, ends).max() < 1e-9 for piece in pieces)
    lo, hi = 0.0, float(shapely.distance(poly.boundary, ends).min())
    if joined(hi):
        return hi
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if joined(mid) else (lo, mid)
    return lo


def leg_room(region, a, b) -> WayRoom:
    """The WayRoom of the leg from ``a`` to ``b`` in ``region``: along the
    straight line (:func:`leg_profile`) where it stays in the region, else
    the roomiest way round (:func:`bottleneck_room`)."""
    s, xy, room = leg_profile(region, a, b)
    if room[1:-1].min(initial=1.0) <= 0.0:
        least = bottleneck_room(region, a, b)
        return WayRoom(float(s[-1]), least, None, least, straight=False)
    k = int(np.argmin(room))
    return WayRoom(float(s[-1]), float(room[k]), (float(xy[k, 0]), float(xy[k, 1])),
                   float(np.median(room)))


def crawl_seconds(region, a, b, free_room: float, max_speed: float,
                  floor: float = 0.005) -> float:
    """How much longer (s) than at ``max_speed`` (m/s) the object takes from
    ``a`` to ``b`` (x, y) in ``region`` where the governor's speed falls with
    the room below ``free_room`` (m) as thin_way_note says: the straight
    leg's profile summed, or the whole leg at the roomiest way round's room
    where the straight leg leaves the region. Rooms below ``floor`` (m)
    count as ``floor``."""
    s, _, room = leg_profile(region, a, b)
    if room[1:-1].min(initial=1.0) <= 0.0:
        least: np.ndarray = np.full(1, bottleneck_room(region, a, b))
        ds: np.ndarray = np.full(1, s[-1])
    else:
        least, ds = np.minimum(room[1:], room[:-1]), np.diff(s)
    share = np.clip(least / max(free_room, 1e-9), floor / max(free_room, 1e-9), 1.0)
    return float(np.sum(ds * (1.0 / share - 1.0)) / max_speed)


def way_rooms(cells, start, goal) -> list[WayRoom]:
    """Every cell's WayRoom along the way through the chain (one per cell),
    from the object's ``start`` to its ``goal`` position (x, y, ...)."""
    if not cells:
        return []
    points, _ = transition_way(cells, start, goal)
    way = [tuple(start[:2])] + [tuple(p) for p in points] + [tuple(goal[:2])]
    return [leg_room(cell.region, way[k], way[k + 1]) for k, cell in enumerate(cells)]


def thin_way_note(room: WayRoom, free_room: float, max_speed: float) -> str | None:
    """What a robot says of a cell whose way is thin (None where the room
    along it reaches THIN_SHARE of ``free_room``, m: the governor's free
    clearance, past which the room does not bound its speed): the least
    room, where, and the speed it allows there, ``max_speed`` (m/s) scaled
    by room / free_room (the bound ΔE >= 0 sets along an edge grows with the
    clearance)."""
    if not is_thin(room.least, free_room):
        return None
    speed = max_speed * room.least / max(free_room, 1e-9)
    where = (f'at ({room.at[0]:.2f}, {room.at[1]:.2f}) along its {room.length:.1f} m way'
             if room.at is not None else
             f'on its way round ({room.length:.1f} m as the crow flies)')
    return (f'its region leaves the object {100 * room.least:.1f} cm {where}: '
            f'the governor slows there (to about {speed:.2f} m/s)')


def is_thin(room: float, free_room: float) -> bool:
    """Whether ``room`` (m) holds the governor below half its speed cap."""
    return room < THIN_SHARE * free_room
