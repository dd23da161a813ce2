"""The route around the punctures in the disk (transport_robot/disk_route.py):
clear of every puncture, inside the disk, the same for nearly equal entries,
and followed to the target by a governor-like flow."""
import numpy as np
import pytest

from transport_robot.disk_route import (
    CLEARANCES,
    DISK_MARGIN,
    _closest_on_segment,
    disk_route,
    target_on_route,
)


def _clearance_of(entry, route, punctures) -> float:
    points = [np.asarray(entry)] + route
    return min(_closest_on_segment(points[k], points[k + 1], h)[0]
               for k in range(len(route)) for h in punctures)


def test_a_clear_segment_is_the_route():
    assert len(disk_route([-0.5, 0.0], [0.5, 0.0], [[0.0, 0.5]])) == 1


def _cases(n=60, seed=3):
    """Punctures (1-3) with entries and targets: exactly aligned through a
    puncture, nearly aligned, and random."""
    rng = np.random.default_rng(seed)
    for i in range(n):
        k = 1 + i % 3
        punctures = rng.uniform(-0.6, 0.6, (k, 2))
        h = punctures[0]
        d = rng.normal(size=2)
        d /= np.linalg.norm(d)
        kind = i % 4
        if kind == 0:      # exactly through the first puncture
            entry, target = h - 0.3 * d, h + 0.3 * d
        elif kind == 1:    # nearly
            entry, target = h - 0.3 * d + [1e-4, -1e-4], h + 0.3 * d
        elif kind == 2:    # the target a hand's width from a puncture
            entry, target = h - 0.4 * d, h + 0.04 * np.array([-d[1], d[0]])
        else:
            entry, target = rng.uniform(-0.7, 0.7, 2), rng.uniform(-0.7, 0.7, 2)
        if np.linalg.norm(entry) > 0.9 or np.linalg.norm(target) > 0.9:
            continue
        if min(np.linalg.norm(entry - p) for p in punctures) < CLEARANCES[-1] or \
                min(np.linalg.norm(target - p) for p in punctures) < CLEARANCES[-1]:
            continue
        yield punctures, entry, target


@pytest.mark.parametrize('case', list(_cases()), ids=lambda c: f'{len(c[0])}-holes')
def test_routes_keep_clear_of_punctures_and_inside_the_disk(case):
    punctures, entry, target = case
    route = disk_route(entry, target, punctures)
    assert np.allclose(route[-1], target)
    if len(route) > 1:   # a detour: every segment clear by the smallest clearance tried
        assert _clearance_of(entry, route, punctures) >= CLEARANCES[-1] - 1e-12
        assert all(np.linalg.norm(w) <= 1.0 - DISK_MARGIN + 1e-12 for w in route[:-1])
    # Following it: the image moves straight to where target_on_route says.
    q = np.array(entry, float)
    for _ in range(4000):
        aim = target_on_route(q, entry, route, reached=0.02)
        step = aim - q
        length = float(np.linalg.norm(step))
        q = q + step * min(1.0, 0.01 / max(length, 1e-9))   # at most 0.01 a step
        if np.linalg.norm(q - target) < 1e-3:
            break
    assert np.linalg.norm(q - target) < 1e-3


def test_exactly_aligned_detours_and_nearly_equal_entries_agree():
    punctures = [[0.0, 0.0]]
    route = disk_route([-0.5, 0.0], [0.5, 0.0], punctures)
    assert len(route) == 2 and abs(route[0][1]) >= 0.15
    for eps in (1e-9, -1e-9, 1e-5, -1e-5):
        other = disk_route([-0.5, eps], [0.5, 0.0], punctures)
        assert np.allclose(other[0], route[0])


@pytest.mark.parametrize('side', [(1.0, 0.0), (0.0, 1.0), (-0.6, -0.8)])
def test_an_entry_next_to_a_puncture_leaves_it_radially_first(side):
    """The object can begin a cell anywhere in its first overlap, next to a
    hole too: the route's first waypoint is 1.5 c straight out from the
    puncture, the rest keeps every segment from coming nearer than c to it
    (beside a hole the direct way to the target skirts the hole's boundary,
    where the governor creeps; docs/method.md, "Holes")."""
    h = np.array([0.1, -0.1])
    entry = h + 0.02 * np.asarray(side)
    target = h - 0.5 * np.asarray(side) + [0.0, 0.05]
    route = disk_route(entry, target, [h])
    c = CLEARANCES[0]
    assert np.allclose(route[0], h + 1.5 * c * np.asarray(side))
    assert np.allclose(route[-1], target)
    assert _clearance_of(route[0], route[1:], [h]) >= c - 1e-12
    # Nearly the same entry (another robot's measurement) gives the same first waypoint.
    assert np.allclose(disk_route(entry + [1e-6, 0.0], target, [h])[0], route[0], atol=1e-3)


def test_an_entry_near_a_puncture_heading_straight_away_goes_straight_out():
    h = np.array([0.0, 0.0])
    route = disk_route([0.01, 0.0], [0.6, 0.0], [h])
    assert len(route) == 2 and np.allclose(route[0], [1.5 * CLEARANCES[0], 0.0])
    assert np.allclose(route[1], [0.6, 0.0])
