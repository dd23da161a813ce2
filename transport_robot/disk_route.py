"""A route in the disk around the punctures (docs/method.md, "Holes").

The harmonic map sends a cell's region onto the unit disk with every hole
collapsed to a point, its *puncture*. Eq. 13's field drives the governor's
image straight to the target's image; when that segment runs through (or
close to) a puncture, the governor runs into the hole's boundary, where its
energy margin vanishes, and stops: a straight line in a punctured disk has no
way around. The route replaces the one segment by a polyline from the cell's
entry point to the target whose every segment keeps at least ``clearance``
from every puncture and from the unit circle; the governor follows it
segment by segment (``target_on_route``).

It is computed when the cell begins, from where the object is then: the
robots begin a cell at the same state (the announcements' ready_delay), so
they compute the same route (and where their measurements differ slightly,
the same one: a side is decided by the puncture and the target alone when
the way is nearly aligned). An entry near a puncture first leaves it
radially (``_escape``). The governor's next waypoint is a function of where
its image is on the route, so the robots agree on it too.

All coordinates are disk coordinates (dimensionless).
"""
from __future__ import annotations

import numpy as np

# Disk units. Tried in order until a route exists: the largest keeps the
# governor farthest from the holes' boundaries (where it would creep).
CLEARANCES = (0.15, 0.1, 0.06, 0.03)
DISK_MARGIN = 0.05        # waypoints stay this far inside the unit circle
MAX_WAYPOINTS = 8         # a cell has few holes; more means no route was found


def _closest_on_segment(a: np.ndarray, b: np.ndarray, h: np.ndarray) -> tuple[float, np.ndarray]:
    d = b - a
    length2 = float(d @ d)
    t = 0.0 if length2 <= 1e-18 else min(1.0, max(0.0, float((h - a) @ d) / length2))
    c = a + t * d
    return float(np.linalg.norm(h - c)), c


def _first_blocking(a, b, punctures, clearance) -> int | None:
    """The puncture closest to ``a`` among those the segment comes within
    ``clearance`` of, nearer than ``a`` already is (None: the segment is
    clear; one that starts near a puncture and moves away from it is)."""
    best, best_t = None, np.inf
    for i, h in enumerate(punctures):
        dist, c = _closest_on_segment(a, b, h)
        if dist < clearance and dist < float(np.linalg.norm(a - h)) - 1e-12:
            t = float(np.linalg.norm(c - a))
            if t < best_t:
                best, best_t = i, t
    return best


def _detour(a, b, h, others, clearance) -> np.ndarray | None:
    """A waypoint beside puncture ``h`` for the segment a -> b: on the side the
    segment passes, or, when it passes (nearly) through h, on the side with
    more room in the disk, decided by h and b alone so that every robot
    decides alike whatever small differences in a."""
    dist, c = _closest_on_segment(a, b, h)
    offset = 1.5 * clearance
    if dist > 0.5 * clearance:
        sides = [(c - h) / dist]
    else:
        towards = b - h
        n = np.array([-towards[1], towards[0]]) / max(float(np.linalg.norm(towards)), 1e-12)
        sides = sorted([n, -n], key=lambda s: (float(np.linalg.norm(h + offset * s)), -s[0], -s[1]))
    for s in sides + [-sides[0]]:
        w = h + offset * s
        if np.linalg.norm(w) > 1.0 - DISK_MARGIN:
            continue
        if any(np.linalg.norm(w - o) < clearance for o in others):
            continue
        return w
    return None


def _route(a, b, punctures, clearance, budget: list[int]) -> list[np.ndarray] | None:
    """Waypoints after ``a`` up to and including ``b`` (None: none found)."""
    i = _first_blocking(a, b, punctures, clearance)
    if i is None:
        return [b]
    budget[0] -= 1
    if budget[0] < 0:
        return None
    others = [h for j, h in enumerate(punctures) if j != i]
    w = _detour(a, b, punctures[i], others, clearance)
    if w is None:
        return None
    first = _route(a, w, punctures, clearance, budget)
    rest = _route(w, b, punctures, clearance, budget) if first is not None else None
    if first is None or rest is None:
        return None
    return first + rest


def _escape(a, b, punctures, clearance) -> np.ndarray | None:
    """Where to go first from an ``a`` within ``clearance`` of a puncture:
    1.5 clearance from it, straight away from it (towards ``b`` if ``a`` is
    on it). Near a puncture the map crowds the whole ring round the hole, so
    heading for the target from there skirts the hole's boundary, where the
    governor's clearance is small; going radially out in the disk leaves the
    hole. None: ``a`` is clear, or the point would leave the disk's margin
    or come near another puncture."""
    near = [h for h in punctures if np.linalg.norm(a - h) < clearance]
    if not near:
        return None
    h = min(near, key=lambda h: float(np.linalg.norm(a - h)))
    out = a - h if np.linalg.norm(a - h) > 1e-9 else b - h
    w = h + 1.5 * clearance * out / max(float(np.linalg.norm(out)), 1e-12)
    if np.linalg.norm(w) > 1.0 - DISK_MARGIN:
        return None
    if any(np.linalg.norm(w - o) < clearance for o in punctures if o is not h):
        return None
    return w


def disk_route(entry, target, punctures) -> list[np.ndarray]:
    """The waypoints from ``entry`` to ``target`` (the last one), each segment
    clear of every puncture by the largest of CLEARANCES that admits a route,
    the first leaving a puncture the entry lies near; [target] when the
    straight segment is clear or no route is found (the paper's field, which
    may then creep past the hole)."""
    a, b = np.asarray(entry, float), np.asarray(target, float)
    punctures = [np.asarray(h, float) for h in np.asarray(punctures, float).reshape(-1, 2)]
    for clearance in CLEARANCES:
        first = _escape(a, b, punctures, clearance)
        start, head = (a, []) if first is None else (first, [first])
        route = _route(start, b, punctures, clearance, [MAX_WAYPOINTS])
        if route is not None:
            return head + route
    return [b]


def target_on_route(q, entry, route: list[np.ndarray], reached: float) -> np.ndarray:
    """Where the governor's image ``q`` heads: the end of the route segment
    closest to it (segments from ``entry`` through the waypoints), or the one
    after when ``q`` is within ``reached`` of that end. A function of ``q``
    only, so robots with the same governor agree on it."""
    if len(route) == 1:
        return route[0]
    q = np.asarray(q, float)
    points = [np.asarray(entry, float)] + route
    dists = [_closest_on_segment(points[k], points[k + 1], q)[0] for k in range(len(route))]
    k = int(np.argmin(dists[::-1]))                  # the latest segment among the closest
    k = len(route) - 1 - k
    end = k + 1
    if end < len(route) and np.linalg.norm(q - points[end]) < reached:
        end += 1
    return points[end]
