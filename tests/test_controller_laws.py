"""The control laws, each alone: harmonic map, PPC, wrench share, governor."""
import math

import numpy as np
import pytest
from scipy.integrate import quad
from shapely.geometry import LineString, Point, Polygon

from transport_common.scenario import Body
from transport_robot.controller import (
    ControlGains,
    _roomy_part,
    entry_is_gentle,
    final_theta_goal,
    ready_interval,
)
from transport_robot.governor import PositionLaw
from transport_robot.harmonic_map import HarmonicMap, _elements, kernel
from transport_robot.ppc import (
    PEAK_Z1,
    Funnel,
    cell_rate,
    funnel_coordinate,
    funnel_rate,
    goal_coordinate,
    lead_point,
    nominal_stiffness,
    ppc_acceleration,
    reference_peak,
    stiffness_weight,
    tracked_reference,
)
from transport_robot.wrench import cross2, share_of_wrench

# A non-convex region (an L) with two holes, a few metres across like a cell.
REGION = Polygon([(0, 0), (6, 0), (6, 2), (2.5, 2), (2.5, 5), (0, 5)],
                 [[(1.0, 0.6), (1.0, 1.4), (1.8, 1.4), (1.8, 0.6)],
                  [(4.0, 0.8), (4.4, 1.3), (4.8, 0.7)]])


H = 0.03  # m, element size


@pytest.fixture(scope='module')
def hmap():
    return HarmonicMap(REGION, element_size=H)


def _interior_points(n, margin, seed=0):
    rng = np.random.default_rng(seed)
    inner = REGION.buffer(-margin)
    pts = []
    while len(pts) < n:
        p = rng.uniform([0, 0], [6, 5])
        if inner.contains(Point(p)):
            pts.append(p)
    return np.array(pts)


def test_kernel_matches_quadrature():
    el = _elements(Polygon([(0, 0), (1, 0), (1, 1), (0, 1)]), 0.4)
    x = np.array([[0.3, 0.7], [0.25, 1e-4], [2.0, -1.0], [0.5, 0.0]])
    W = kernel(el, x)
    for j in range(len(el.length)):
        for i in range(len(x)):
            exact = quad(lambda s: math.log(np.sum((x[i] - (el.a[j] + s * el.t[j])) ** 2)),
                         0, el.length[j], limit=200, points=[0.25, 0.5])[0]
            assert W[i, j] == pytest.approx(exact, abs=1e-9)


def test_outer_boundary_lands_on_the_unit_circle_and_holes_on_points(hmap):
    el = hmap.elements
    world = el.mid / hmap.scale + hmap.center
    T = hmap.value(world)
    assert np.allclose(np.linalg.norm(T[el.ring == 0], axis=1), 1.0, atol=1e-9)
    for k in (1, 2):
        assert np.ptp(T[el.ring == k], axis=0).max() < 1e-9
        assert np.allclose(T[el.ring == k][0], hmap.punctures[k - 1], atol=1e-9)
        assert np.linalg.norm(hmap.punctures[k - 1]) < 1.0
    assert np.linalg.norm(hmap.punctures[0] - hmap.punctures[1]) > 1e-3


def test_map_is_a_diffeomorphism_on_a_dense_sample(hmap):
    pts = _interior_points(3000, 2 * H)  # BEM is accurate beyond about one element
    det = np.linalg.det(hmap.jacobian(pts))
    assert det.min() > 0.0
    assert np.linalg.norm(hmap.value(pts), axis=1).max() < 1.0


def test_jacobian_matches_finite_differences(hmap):
    pts = _interior_points(100, 0.05, seed=1)
    e = 1e-6
    fd = np.stack([(hmap.value(pts + [e, 0]) - hmap.value(pts - [e, 0])) / (2 * e),
                   (hmap.value(pts + [0, e]) - hmap.value(pts - [0, e])) / (2 * e)], -1)
    assert np.allclose(hmap.jacobian(pts), fd, atol=1e-6)


def test_ppc_keeps_the_state_inside_and_converges_to_the_goal_middle():
    # An example funnel: start 1.57 with 0.8 rad/s in [1.470, 1.867], goal [1.667, 1.867].
    funnel = Funnel(1.470, 1.867, 1.667, 1.867, rate=2.0)
    x, dx, dt, margin = 1.57, 0.8, 1e-4, math.inf
    for i in range(100000):  # 10 s
        t = i * dt
        rl, ru, *_ = funnel.at(t)
        margin = min(margin, x - rl, ru - x)
        assert rl < x < ru
        a = ppc_acceleration(x, dx, funnel, t)
        dx += a * dt
        x += dx * dt
    assert margin > 0.0
    assert x == pytest.approx(0.5 * (1.667 + 1.867), abs=1e-3)


def _sampled_ppc(funnel, x, dx, bandwidth, period=0.01, duration=6.0, moving_start=False,
                 reached=None):
    """The PPC law held over each control period (zero-order hold, as the
    simulator applies a command): the smallest distance to a performance
    function and the final state, or None where the state left the funnel.
    ``moving_start``: the tracked reference starts at the state's rate.
    ``reached`` (a list): gets the first time the state is in that interval."""
    start = funnel_coordinate(x, funnel, 0.0)
    rate = funnel_rate(x, dx, funnel, 0.0, start) if moving_start else 0.0
    weight = stiffness_weight(funnel, start, bandwidth, rate)
    margin = math.inf
    for n in range(int(duration / period)):
        t = n * period
        rl, ru, *_ = funnel.at(t)
        if not rl < x < ru:
            return None
        margin = min(margin, x - rl, ru - x)
        if reached is not None and len(reached) == 2 and reached[0] <= x <= reached[1]:
            reached.append(t)
        a = ppc_acceleration(x, dx, funnel, t, 1.0, 1.0, 0.7, start, weight, rate)
        x, dx = x + dx * period + 0.5 * a * period ** 2, dx + a * period
    return margin, x


# four_robots' sixth transition (docs/method.md, "Bandwidth"): the orientation
# enters the new cell 5.7 mrad above its lower edge, towards a 20 mrad goal.
EDGE_FUNNEL = Funnel.between((-0.5214, -0.3291), (-0.50, -0.48), 2.0)


def test_a_funnel_started_near_its_edge_diverges_at_100_hz_under_the_unweighted_law():
    assert _sampled_ppc(EDGE_FUNNEL, -0.5157, 0.009, bandwidth=0.0) is None


def test_the_bandwidth_weight_keeps_a_sampled_loop_inside_and_converging():
    result = _sampled_ppc(EDGE_FUNNEL, -0.5157, 0.009, bandwidth=40.0)
    assert result is not None
    margin, x = result
    assert margin > 0.0 and x == pytest.approx(-0.49, abs=2e-3)


# A cell's orientation funnel entered in motion, as at a switch (ready_speed
# 0.3 rad/s): 0.1 rad wide, the state a third of the way across, turning.
MOVING_FUNNEL = Funnel.between((0.0, 0.1), (0.06, 0.08), 3.0)


@pytest.mark.parametrize('dx', [0.25, -0.25])
def test_a_funnel_begun_in_motion_commands_no_step_of_acceleration(dx):
    # z2 = ẋ - v is 0 at the cell's first step when the reference starts at
    # the state's rate: the damping term K2 z2, the step, vanishes, whatever K2.
    x = 0.033
    start = funnel_coordinate(x, MOVING_FUNNEL, 0.0)
    rate = funnel_rate(x, dx, MOVING_FUNNEL, 0.0, start)
    soft, stiff = (ppc_acceleration(x, dx, MOVING_FUNNEL, 0.0, 1.0, k2, zeta, start, 1.0, rate)
                   for k2, zeta in ((1.0, 0.0), (50.0, 0.7)))
    assert soft == pytest.approx(stiff, abs=1e-9)
    at_rest = [ppc_acceleration(x, dx, MOVING_FUNNEL, 0.0, 1.0, k2, zeta, start, 1.0, 0.0)
               for k2, zeta in ((1.0, 0.0), (50.0, 0.7))]
    assert abs(at_rest[1] - at_rest[0]) > 10.0   # started at rest, the law brakes ẋ at once
    assert abs(stiff) < abs(at_rest[1]) / 5


@pytest.mark.parametrize('start,rate', [(0.0, 5.0), (1.0, 3.0), (1.0, -6.0), (-2.5, -1.0),
                                        (0.5, -0.2)])
def test_the_reference_peak_is_the_sampled_peak(start, rate):
    sampled = max(abs(tracked_reference(start, rate, 3.0, t)[0])
                  for t in np.linspace(0.0, 6.0, 60001))
    assert reference_peak(start, rate, 3.0) == pytest.approx(sampled, rel=1e-6)


def test_a_start_moving_towards_an_edge_is_braked_to_the_peak_and_stays_inside():
    # 0.4 rad/s towards the upper edge of a 0.1 rad funnel: the reference's
    # rate is shrunk so that it goes no further than z1 = PEAK_Z1, and the
    # sampled loop (100 Hz) stays inside and converges to the goal's middle.
    x, dx = 0.06, 0.4
    start = funnel_coordinate(x, MOVING_FUNNEL, 0.0)
    rate = funnel_rate(x, dx, MOVING_FUNNEL, 0.0, start)
    full = (1 / x + 1 / (0.1 - x)) * dx
    assert 0.0 < rate < full
    assert reference_peak(start, rate, MOVING_FUNNEL.rate) == pytest.approx(PEAK_Z1, rel=1e-6)
    result = _sampled_ppc(MOVING_FUNNEL, x, dx, bandwidth=40.0, moving_start=True)
    assert result is not None
    margin, x_end = result
    assert margin > 0.0 and x_end == pytest.approx(0.07, abs=1e-3)


@pytest.mark.parametrize('start,rate,aim', [(0.0, 5.0, 1.0), (-2.0, 3.0, 1.1), (1.0, -6.0, -0.5),
                                             (-2.5, -1.0, 0.8), (0.5, 4.0, 1.0)])
def test_the_peak_of_a_led_reference_is_the_sampled_peak(start, rate, aim):
    course = [tracked_reference(start, rate, 3.0, t, aim)[0] for t in np.linspace(0.0, 8.0, 80001)]
    assert course[-1] == pytest.approx(aim, abs=1e-6)
    assert reference_peak(start, rate, 3.0, aim) == pytest.approx(max(map(abs, course)), rel=1e-6)


@pytest.mark.parametrize('goal,toward,lead', [((0.1, 0.2), 0.5, 0.4), ((0.1, 0.2), -3.0, 0.25),
                                              ((0.1, 0.104), 0.5, 0.45), ((0.1, 0.2), 0.13, 0.4)])
def test_the_lead_point_is_inside_the_ready_interval_towards_the_next_goal(goal, toward, lead):
    ready = ready_interval(goal, 0.01)
    point = lead_point(ready, toward, lead)
    assert ready[0] < point < ready[1]
    middle = 0.5 * (ready[0] + ready[1])
    assert (point - middle) * (toward - middle) >= 0.0           # towards the next goal
    assert abs(point - middle) <= lead * (ready[1] - ready[0]) + 1e-12
    assert lead_point(ready, toward, 0.0) == middle               # the paper's end
    assert goal[0] < point < goal[1] and math.isfinite(goal_coordinate(goal, point))


# An arm's joint in one of tight_hall's cells that reconfigure the team in
# place: the state enters near the box's lower edge, the overlap with the next
# cell is the box's top 75 mrad, and the next cell's goal lies further up.
REACH_BOX, REACH_GOAL, REACH_START = (-1.289, -0.997), (-1.072, -0.997), -1.253


def test_a_led_funnel_is_ready_sooner_stays_inside_and_ends_at_its_lead_point():
    ready = ready_interval(REACH_GOAL, 0.01)
    end = lead_point(ready, -0.93, 0.4)
    results = {}
    for aim in (0.0, goal_coordinate(REACH_GOAL, end)):
        reached = list(ready)
        rate = cell_rate(REACH_START, REACH_BOX, REACH_GOAL, 2.0, 3.0, 6.0,
                         None if aim == 0.0 else end)
        funnel = Funnel.between(REACH_BOX, REACH_GOAL, rate, aim)
        result = _sampled_ppc(funnel, REACH_START, 0.0, bandwidth=40.0, moving_start=True,
                              reached=reached)
        assert result is not None                           # never outside the funnel
        margin, x_end = result
        assert margin > 0.0 and len(reached) == 3           # and ready in the end
        results[aim] = (reached[2], x_end)
    (t_middle, x_middle), (t_led, x_led) = results[0.0], results[max(results)]
    assert x_middle == pytest.approx(0.5 * sum(REACH_GOAL), abs=1e-3)
    assert x_led == pytest.approx(end, abs=1e-3) and end > x_middle
    assert t_led < 0.8 * t_middle


def test_the_stiffness_weight_bounds_the_nominal_natural_frequency():
    for start in (-4.0, -1.0, 0.0, 2.5):
        c = stiffness_weight(EDGE_FUNNEL, start, 40.0)
        assert 0.0 < c <= 1.0
        assert math.sqrt(c) * nominal_stiffness(EDGE_FUNNEL, start) <= 40.0 + 1e-9
    wide = Funnel.between((-1.0, 1.0), (-0.5, 0.5), 2.0)   # a ≤ 4: the paper's law
    assert stiffness_weight(wide, 0.0, 40.0) == 1.0 and stiffness_weight(EDGE_FUNNEL, -4, 0) == 1.0


def test_a_short_move_contracts_faster_up_to_the_acceleration_and_the_cap():
    # The edges have 0.15 rad to go: sqrt(1 / 0.15) = 2.58/s for 1 rad/s²; a long move keeps λ.
    assert cell_rate(0.0, (-0.1, 0.3), (0.05, 0.15), 2.0, 1.0, 6.0) == \
        pytest.approx(math.sqrt(1.0 / 0.15))
    assert cell_rate(0.0, (-1.0, 1.0), (0.5, 0.9), 2.0, 1.0, 6.0) == 2.0
    assert cell_rate(0.1, (0.09, 0.11), (0.095, 0.105), 2.0, 1.0, 6.0) == 6.0
    assert cell_rate(0.0, (-0.1, 0.3), (0.05, 0.15), 2.0, 0.0, 6.0) == 2.0   # off
    # Whatever the rate, the law keeps the state inside and converges (sampled).
    f = Funnel.between((-0.1, 0.3), (0.05, 0.15), cell_rate(0.0, (-0.1, 0.3), (0.05, 0.15),
                                                            2.0, 1.0, 6.0))
    margin, x = _sampled_ppc(f, 0.0, 0.0, bandwidth=40.0)
    assert margin > 0.0 and x == pytest.approx(0.1, abs=1e-3)


def test_wrench_shares_sum_to_the_desired_wrench():
    obj = Body(shape=np.zeros((3, 2)), mass=1.7, inertia=0.9)
    accel = np.array([0.3, -1.1, 2.5])
    com = np.array([1.0, 2.0])
    contacts = [com + [0.6, 0.1], com + [-0.5, 0.2], com + [0.0, -0.4]]
    force, moment = np.zeros(2), 0.0
    for c in contacts:
        w = share_of_wrench(obj, accel, com, c, len(contacts))
        force += w[:2]
        moment += w[2] + cross2(c - com, w[:2])  # moved back to the centre of mass
    assert np.allclose(force, obj.mass * accel[:2])
    assert moment == pytest.approx(obj.inertia * accel[2])


def test_governor_keeps_a_point_mass_in_the_region_and_reaches_the_goal():
    law = PositionLaw(REGION, np.array([5.5, 1.0]), ControlGains().governor)
    p, v = np.array([0.5, 4.5]), np.zeros(2)
    gov, dt = p.copy(), 1e-3
    for _ in range(60000):
        assert REGION.contains(Point(p))
        gov, _ = law.governor_step(gov, p, v, dt)
        a = law.force(1.0, gov, p, v)
        v = v + a * dt
        p = p + v * dt
    assert np.linalg.norm(p - law.target) < 0.02


def _time_to_goal(gains, dt=1e-3, steps=60000):
    """A point mass driven by one position law from a corner of REGION: the
    first time (s) within 2 cm of the target, and whether it stayed inside."""
    law = PositionLaw(REGION, np.array([5.5, 1.0]), gains)
    p, v = np.array([0.5, 4.5]), np.zeros(2)
    gov, inside = p.copy(), True
    for i in range(steps):
        inside = inside and REGION.contains(Point(p))
        if np.linalg.norm(p - law.target) < 0.02:
            return i * dt, inside
        gov, _ = law.governor_step(gov, p, v, dt)
        v = v + law.force(1.0, gov, p, v) * dt
        p = p + v * dt
    return math.inf, inside


def test_the_field_gain_speeds_the_governor_up_along_the_same_safe_law():
    """k_v scales Eq. 14b's field term only: the governor still stops where
    ΔE <= 0, the point mass stays in the region, and it arrives sooner
    (docs/method.md, "Governor field gain")."""
    from dataclasses import replace
    paper = replace(ControlGains().governor, field_gain=1.0)
    fast = replace(paper, field_gain=4.0)
    law = PositionLaw(REGION, np.array([5.5, 1.0]), fast)
    gov = np.array([3.0, 2.0])
    # Where ΔE < 0 (the object far outside the governor's ball) nothing moves.
    assert np.allclose(law.governor_step(gov, gov + [1.5, 0.0], np.zeros(2), 0.01)[0], gov)
    slow_t, slow_inside = _time_to_goal(paper)
    fast_t, fast_inside = _time_to_goal(fast)
    assert slow_inside and fast_inside
    assert fast_t < 0.8 * slow_t, (fast_t, slow_t)


def _leave_the_edge(gains, dt=1e-3, duration=12.0):
    """A point mass at rest 1 mm from REGION's lower wall, its target 5 m
    along and 1 m off it: (time to within 2 cm of the target or inf, time
    below 5 cm/s, smallest ΔE, whether it stayed inside)."""
    law = PositionLaw(REGION, np.array([5.5, 1.0]), gains)
    p, v = np.array([0.5, 0.001]), np.zeros(2)
    gov, slow, least, inside = p.copy(), 0.0, math.inf, True
    for i in range(int(duration / dt)):
        gov, _ = law.governor_step(gov, p, v, dt)
        v = v + law.force(1.0, gov, p, v) * dt
        p = p + v * dt
        least = min(least, law.energy_margin(gov, p, v))
        inside = inside and REGION.contains(Point(p))
        slow += dt if np.linalg.norm(v) < 0.05 else 0.0
        if np.linalg.norm(p - law.target) < 0.02:
            return (i + 1) * dt, slow, least, inside
    return math.inf, slow, least, inside


def test_the_margin_bound_leaves_a_wall_at_once_and_keeps_the_margin():
    """Eq. 14b's k_G ΔE is ~1e-4 m/s 1 mm from a wall, whichever way the
    governor moves; the margin bound lets it move as fast as keeps ΔE from
    falling faster than at κ, so ΔE stays >= 0 and the object inside
    (docs/method.md, "Governor margin bound")."""
    from dataclasses import replace
    ours = ControlGains().governor
    assert ours.margin_rate > 0.0
    t, slow, least, inside = _leave_the_edge(ours)
    assert t < 10.0 and slow < 1.5, (t, slow)
    assert least >= 0.0 and inside
    t, slow, least, inside = _leave_the_edge(replace(ours, margin_rate=0.0))
    assert math.isinf(t) and slow > 8.0, (t, slow)   # the paper's bound creeps
    assert least >= 0.0 and inside


def test_every_governor_step_keeps_its_promise_on_the_margin():
    """Over one Euler step (the object's state held) the governor either
    moves no further than the paper's k_G ΔE dt or leaves ΔE at least
    (1 - κ dt) of what it was; where ΔE < 0 it does not move (no recovery
    yet). Random states in REGION, many of them near its walls."""
    gains = ControlGains().governor
    law = PositionLaw(REGION, np.array([5.5, 1.0]), gains)
    rng = np.random.default_rng(7)
    inner = REGION.buffer(-1e-4)
    dt, checked = 0.01, 0
    while checked < 300:
        gov = rng.uniform([0.0, 0.0], [6.0, 5.0])
        if not inner.contains(Point(gov)):
            continue
        d = law.clearance(gov)
        p = gov + rng.normal(0.0, d, 2) * rng.uniform(0.0, 1.2)
        v = rng.normal(0.0, 1.0, 2) * d * rng.uniform(0.0, 8.0)
        before = law.energy_margin(gov, p, v)
        moved, _ = law.governor_step(gov, p, v, dt)
        step = float(np.linalg.norm(moved - gov))
        if before < 0.0:
            assert step == 0.0
            continue
        after = law.energy_margin(moved, p, v)
        assert step <= gains.k_g * before * dt + 1e-12 or \
            after >= (1.0 - gains.margin_rate * dt) * before - 1e-12, (gov, p, v)
        checked += 1


def test_harmonic_map_ignores_repeated_vertices():
    # Region rings with a repeated vertex (as Minkowski sums can leave) give
    # no zero-length boundary element: the map stays finite.
    from shapely.geometry import Polygon
    square = Polygon([(0, 0), (2, 0), (2, 0), (2, 1), (0, 1)])
    hmap = HarmonicMap(square, element_size=0.1)
    assert np.all(np.isfinite(hmap.value((1.0, 0.5))))
    assert np.all(np.isfinite(hmap.jacobian((1.0, 0.5))))


def _two_governors(gains, steps=30000, dt=1e-3):
    """A point mass (1 kg) in a 0.2 m wide corridor, driven by two robots'
    position laws in equal shares, their governors 5 cm apart by the wall (as
    noise and loss leave them): the object's path and its distance to the target."""
    corridor = Polygon([(0, 0), (0.2, 0), (0.2, 3.0), (0, 3.0)])
    law = PositionLaw(corridor, np.array([0.1, 2.8]), gains)
    p, v = np.array([0.012, 0.3]), np.zeros(2)
    govs = [np.array([0.012, 0.33]), np.array([0.012, 0.28])]
    stalled = [0.0, 0.0]
    path = []
    for _ in range(steps):
        for k in range(2):
            govs[k], stalled[k] = law.governor_step(govs[k], p, v, dt, stalled[k])
        a = 0.5 * sum(law.force(1.0, g, p, v) for g in govs)
        v = v + a * dt
        p = p + v * dt
        path.append(p.copy())
    return corridor, path, float(np.linalg.norm(p - law.target))


def test_disagreeing_governors_stall_under_the_papers_law():
    from dataclasses import replace
    gains = replace(ControlGains().governor, recovery_rate=0.0)
    _, path, miss = _two_governors(gains)
    assert miss > 2.0   # neither governor's energy margin ever turns positive again


def test_governor_recovery_brings_disagreeing_governors_back_to_the_goal():
    corridor, path, miss = _two_governors(ControlGains().governor)
    assert all(corridor.contains(Point(p)) for p in path[::10])
    assert miss < 0.02


def test_ready_interval_keeps_half_a_narrow_overlap():
    # The ready margin shrinks a goal interval by 10 mrad a side, but never
    # by more than a quarter of its width: a 21 mrad overlap of two cells
    # (four_robots' witness cells) keeps 10.5 mrad to be ready in, where the
    # full margin left 1 mrad that the orientation never entered.
    assert ready_interval((0.0, 1.0), 0.01) == pytest.approx((0.01, 0.99))
    lo, hi = ready_interval((-0.521, -0.500), 0.01)
    assert hi - lo == pytest.approx(0.0105) and lo == pytest.approx(-0.51575)
    assert ready_interval((0.2, 0.2), 0.01) == (0.2, 0.2)
    lo, hi = ready_interval((0.3, 0.1), 0.01)       # no overlap: nothing to be ready in
    assert lo == hi


def test_a_robot_is_ready_only_where_the_next_cell_has_room():
    # The next cell: two rooms joined by a door 4 cm wide (held-out
    # teams_10_three: its 1.4 cm door in the next cell, where the current
    # cell's was wider). The transition point is in the right room, 0.5 m
    # from every wall. Ready where the object has at least half of the
    # point's room there (counted up to the governor's free clearance,
    # 0.17 m) all the way to the point: not in the door nor at its mouth.
    rooms = Polygon([(0, 0), (2, 0), (2, 0.98), (2.5, 0.98), (2.5, 0), (4.5, 0), (4.5, 2),
                     (2.5, 2), (2.5, 1.02), (2, 1.02), (2, 2), (0, 2)])
    gains = ControlGains()
    assert gains.ready_room == 0.5
    assert gains.governor.free_clearance == pytest.approx(0.17, abs=0.01)
    target = np.array([3.5, 1.0])
    roomy = _roomy_part(rooms, target, gains)
    assert roomy.contains(Point(*target))
    assert roomy.contains(Point(1.0, 1.0))
    assert not roomy.intersects(Point(2.25, 1.0).buffer(0.02))         # the door
    assert not roomy.contains(Point(1.95, 1.0))                           # at its mouth
    # A robot asks for room on the way to the point: from the left room's
    # middle that way runs through the door, so it is ready only past it.
    assert not roomy.covers(LineString([(1.0, 1.0), tuple(target)]))
    assert roomy.covers(LineString([(2.9, 1.0), tuple(target)]))
    clearance = rooms.boundary.distance(roomy.boundary)
    assert clearance == pytest.approx(0.5 * gains.governor.free_clearance, abs=1e-3)
    near = _roomy_part(rooms, np.array([3.5, 0.04]), gains)               # a point by a wall
    assert rooms.boundary.distance(near.boundary) == pytest.approx(0.02, abs=1e-3)


def test_the_final_orientation_goal_is_centred_on_the_goal():
    # The funnels converge to the goal interval's middle: it must be the goal
    # orientation itself, even where the last cell ends just past it.
    assert final_theta_goal(1.0, (0.0, 2.0), 0.05) == pytest.approx((0.95, 1.05))
    lo, hi = final_theta_goal(1.0, (0.5, 1.0276), 0.05)
    assert 0.5 * (lo + hi) == pytest.approx(1.0) and hi == pytest.approx(1.0276)
    assert final_theta_goal(1.0, (0.5, 1.0002), 0.05) == pytest.approx((0.95, 1.0002))


def test_every_governor_gain_takes_its_own_parameter():
    """Each GovernorGains field comes from the parameter of its name (a
    positional construction once gave the field gain the recovery rate's
    value, and the recovery its delay's)."""
    from dataclasses import fields

    from transport_robot.controller import ROBOT_PARAMETERS
    for gains in (ControlGains().governor, ControlGains.from_parameters().governor):
        for f in fields(gains):
            assert getattr(gains, f.name) == ROBOT_PARAMETERS[f'governor_{f.name}'], f.name


def test_a_switch_in_motion_waits_until_the_next_funnels_start_gently():
    # three_robots' first switch with led funnels: the orientation 22 mrad
    # inside the next cell's box at 0.5 rad/s asked for 12 rad/s² (23 N of
    # internal force); ẋ²/e must stay within ready_entry_accel (3 rad/s²;
    # off by default, as is the lead).
    box = (0.8603, 1.8111)
    assert ControlGains().ready_entry_accel == 0.0 and ControlGains().funnel_lead == 0.0
    assert not entry_is_gentle([box], [0.8824], [0.5], 3.0)
    assert entry_is_gentle([box], [0.8824], [0.2], 3.0)                        # slower
    assert entry_is_gentle([box], [0.95], [0.5], 3.0)                          # deeper
    assert not entry_is_gentle([box, (0.0, 0.1)], [0.95, 0.099], [0.5, -0.1], 3.0)  # a joint
    assert entry_is_gentle([box], [0.8824], [0.5], 0.0)                        # off
    assert entry_is_gentle([box], [0.86031], [0.0], 3.0)                       # at rest anywhere
