"""Prescribed performance control (paper Eqs. 17-20 for the orientation,
Eqs. 35-39 for the joints; docs/method.md).

A scalar state x with dynamics ẍ = a must stay strictly between two
*performance functions* that shrink exponentially from the current cell's
interval [l, u] to the goal interval [l_G, u_G] (Eq. 17 / 39, here with a
start at rest, see ``Funnel.at``):

    ρ_l(t) = l_G + (l - l_G) (1 + λt) e^{-λ t},   ρ_u likewise with u, u_G.

With z1 = ln((x - ρ_l)/(ρ_u - x)) (Eq. 40), a = 1/(x - ρ_l) + 1/(ρ_u - x) and
b = ρ̇_l/(x - ρ_l) + ρ̇_u/(ρ_u - x) (Eq. 20), so that ż1 = a ẋ - b, the virtual
velocity v = (b - K1 z1)/a (Eq. 19) and the acceleration

    a_des = -K2 (ẋ - v) + v̇ - a z1            (Eq. 18 without the inertia)

give V̇ = -K1 z1² - K2 z2² for V = ½ z1² + ½ z2², z2 = ẋ - v (Eq. 44): x never
reaches a performance function and converges to the goal interval's middle.
That holds for any positive K2, even one varying with the state, so we add
damping: K2 = k2 + 2 ζ a (docs/method.md, "Damping"). Linearised about the
funnel's middle the loop is ë ≈ -(K1 + K2) ė - (K1 K2 + a²) e with a = 4/w for
a funnel of width w: the paper's K2 = 1 gives a damping ratio near 0.025 for
w = 0.1 rad, which rings at every transition and leaves the funnel from 2 ms
of delay; ζ = 0.7 settles without overshoot and takes 10 ms of delay.

The loop's natural frequency a grows without bound near a performance
function and in a narrow goal interval, but a controller sampled every h s
is stable only while it is well below 1/h: a weight c on the stiffness term
(a_des = ... - c a e1, K2 = k2 + 2 ζ √c a) keeps √c a under a bandwidth
(``stiffness_weight``). A constant c > 0 leaves Eq. 44's proof as it is,
with V = ½ c z1² + ½ z2² (docs/method.md, "Bandwidth").
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Funnel:
    """Performance functions from [lo, hi] at t = 0 to [goal_lo, goal_hi];
    rate ``rate`` (1/s). Units of the state (rad or m). ``aim`` is the funnel
    coordinate z1 the state is led to (0: the goal interval's middle, the
    paper's; docs/method.md, "Funnels that lead")."""

    lo: float
    hi: float
    goal_lo: float
    goal_hi: float
    rate: float
    aim: float = 0.0

    def at(self, t: float) -> tuple[float, float, float, float, float, float]:
        """(ρ_l, ρ_u, ρ̇_l, ρ̇_u, ρ̈_l, ρ̈_u) at time t >= 0.

        ρ = ρ_G + (ρ_0 - ρ_G) (1 + λ t) e^{-λ t}: Eq. 17's exponential with a
        critically damped start (docs/method.md, "Smooth funnels"). It starts
        at rest (ρ̇(0) = 0) instead of at Eq. 17's ρ̇(0) = -λ (ρ_0 - ρ_G), which
        demanded the full contraction speed of the funnel at once, a jump of
        the commanded acceleration at every cell's start. It is still monotone
        from [lo, hi] to [goal_lo, goal_hi] and smooth, all the proof needs."""
        lt = self.rate * max(t, 0.0)
        e = math.exp(-lt)
        shape, dshape, ddshape = (1.0 + lt) * e, -self.rate * lt * e, \
            -self.rate ** 2 * (1.0 - lt) * e
        dl, du = self.lo - self.goal_lo, self.hi - self.goal_hi
        return (self.goal_lo + dl * shape, self.goal_hi + du * shape, dl * dshape, du * dshape,
                dl * ddshape, du * ddshape)

    @classmethod
    def between(cls, interval: tuple[float, float], goal: tuple[float, float],
                rate: float, aim: float = 0.0) -> 'Funnel':
        """The funnel from ``interval`` to ``goal`` at ``rate`` (1/s), leading
        the state to z1 = ``aim``."""
        return cls(interval[0], interval[1], goal[0], goal[1], rate, aim)

    def contains(self, x: float, t: float) -> bool:
        rl, ru, *_ = self.at(t)
        return rl < x < ru


def lead_point(interval: tuple[float, float], toward: float, lead: float) -> float:
    """The point of ``interval`` nearest to ``toward`` within ``lead`` times
    the interval's width of its middle (units of the state; docs/method.md,
    "Funnels that lead"). Given a cell's ready interval (its goal interval
    less the ready margin), the point its funnels lead the state to: past the
    middle towards the next cell's goal, so that the state is ready sooner and
    enters the next cell deeper inside, yet strictly inside the ready interval
    for lead < 0.5, so that it is still reached. lead 0 is the middle, the
    paper's end."""
    mid, half = 0.5 * (interval[0] + interval[1]), lead * max(interval[1] - interval[0], 0.0)
    return min(max(toward, mid - half), mid + half)


def goal_coordinate(goal: tuple[float, float], point: float) -> float:
    """z1 = ln((x - l_G)/(u_G - x)) of ``point`` once the funnel has
    contracted to ``goal`` (Eq. 40 at t → ∞): the aim that leads there. The
    point must be strictly inside; a goal of no width has only its middle, 0."""
    lo, hi = goal
    if hi <= lo:
        return 0.0
    if not lo < point < hi:
        raise ValueError(f'point {point:.6g} not inside the goal interval [{lo:.6g}, {hi:.6g}]')
    return math.log((point - lo) / (hi - point))


# |z1| the tracked reference may reach from a start moving towards a
# performance function (x 88 % of the way across the funnel): beyond it the
# start's rate is shrunk and the law brakes the rest (docs/method.md, "Smooth funnels").
PEAK_Z1 = 2.0
NOMINAL_SPAN = 10.0      # λt over which the nominal course is sampled (s(10) = 5e-4)


def tracked_reference(start: float, start_rate: float, rate: float, t: float,
                      aim: float = 0.0) -> tuple[float, float, float]:
    """r(t), ṙ(t), r̈(t) of the reference z1 tracks in a cell (docs/method.md,
    "Smooth funnels"): r = z* + (y0 + (λ y0 + ż0) t) e^{-λt}, y0 = z0 - z*,
    from z1 = z0 = ``start`` moving at ż0 = ``start_rate`` (1/s) at t = 0,
    to z* = ``aim`` at rate λ = ``rate``; ż0 = 0 is the start at rest,
    z* = 0 the paper's end at the goal interval's middle."""
    t = max(t, 0.0)
    e = math.exp(-rate * t)
    y0 = start - aim
    slope = rate * y0 + start_rate
    return (aim + (y0 + slope * t) * e, (start_rate - rate * slope * t) * e,
            rate * (rate * slope * t - rate * y0 - 2.0 * start_rate) * e)


def reference_extremum(start: float, start_rate: float, rate: float) -> float | None:
    """λt* > 0 where ṙ = 0, if there is one: with u = λt and β = ż0/λ,
    r = (z0 + (z0 + β) u) e^{-u} has its extremum at u* = β / (z0 + β)."""
    beta = start_rate / rate
    top = start + beta
    return beta / top if top != 0.0 and beta / top > 0.0 else None


def reference_peak(start: float, start_rate: float, rate: float, aim: float = 0.0) -> float:
    """The largest |r(t)| over t >= 0: at t = 0, at the extremum, where
    r = z* + (y0 + β) e^{-u*} (closed form, ``reference_extremum`` of
    y0 = z0 - z*), or at the end, z*."""
    y0 = start - aim
    u = reference_extremum(y0, start_rate, rate)
    if u is None:
        return max(abs(start), abs(aim))
    return max(abs(start), abs(aim), abs(aim + (y0 + start_rate / rate) * math.exp(-u)))


def nominal_stiffness(funnel: Funnel, start: float, start_rate: float = 0.0,
                      samples: int = 65) -> float:
    """The largest a = 1/(x - ρ_l) + 1/(ρ_u - x) (Eq. 20, 1/unit) along the
    funnel's nominal course from z1 = ``start`` moving at ``start_rate``:
    z1 = r(t) (``tracked_reference``) in a funnel of width
    w_G + (w_0 - w_G) s(t), s(t) = (1 + λt) e^{-λt}, where
    a = (2 + 2 cosh z1) / width; sampled over λt in [0, NOMINAL_SPAN], at
    r's extremum and at the end (s = 0, r = z*, the funnel's aim)."""
    w0, wg = funnel.hi - funnel.lo, funnel.goal_hi - funnel.goal_lo
    lam, aim = funnel.rate, funnel.aim
    u = [NOMINAL_SPAN * k / (samples - 1) for k in range(samples)]
    extremum = reference_extremum(start - aim, start_rate, lam)
    if extremum is not None:
        u.append(extremum)

    def stiffness(z1: float, shape: float) -> float:
        return (2.0 + 2.0 * math.cosh(z1)) / max(wg + (w0 - wg) * shape, 1e-12)

    return max([stiffness(tracked_reference(start, start_rate, lam, ui / lam, aim)[0],
                          (1.0 + ui) * math.exp(-ui)) for ui in u] + [stiffness(aim, 0.0)])


def stiffness_weight(funnel: Funnel, start: float, bandwidth: float,
                     start_rate: float = 0.0) -> float:
    """The weight c in (0, 1] on the stiffness term for a cell (constant over
    it, as the proof needs): √c a stays under ``bandwidth`` (rad/s) along the
    nominal course; bandwidth 0 (or a wide funnel) gives the paper's c = 1."""
    if bandwidth <= 0.0:
        return 1.0
    return min(1.0, (bandwidth / nominal_stiffness(funnel, start, start_rate)) ** 2)


def _distances(x: float, rl: float, ru: float, drl: float,
               dru: float) -> tuple[float, float, float, float]:
    """x's distances to the performance functions, el = x - ρ_l and
    eu = ρ_u - x, and Eq. 20's a = 1/el + 1/eu and b = ρ̇_l/el + ρ̇_u/eu
    (ż1 = a ẋ - b). OutsideFunnel if x is not strictly inside."""
    el, eu = x - rl, ru - x
    if el <= 0.0 or eu <= 0.0:
        raise OutsideFunnel(f'state {x:.6g} outside the funnel [{rl:.6g}, {ru:.6g}]')
    return el, eu, 1.0 / el + 1.0 / eu, drl / el + dru / eu


def funnel_rate(x: float, dx: float, funnel: Funnel, t: float, start: float,
                peak: float = PEAK_Z1) -> float:
    """ż1 = a ẋ - b (Eq. 20; 1/s) of a state x moving at ẋ in the funnel at
    time t, from z1 = ``start``: the rate the tracked reference starts with,
    so that a cell begun in motion commands no step of acceleration. Shrunk
    (by bisection) where the reference would otherwise go past |z1| =
    max(|start|, ``peak``): towards a performance function, the law has to
    brake what is left. OutsideFunnel if x is not inside."""
    rl, ru, drl, dru, *_ = funnel.at(t)
    _, _, a, b = _distances(x, rl, ru, drl, dru)
    rate = a * dx - b
    bound = max(abs(start), abs(funnel.aim), peak)
    if reference_peak(start, rate, funnel.rate, funnel.aim) <= bound:
        return rate
    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if reference_peak(start, mid * rate, funnel.rate, funnel.aim) \
            <= bound else (lo, mid)
    return lo * rate


def cell_rate(x0: float, interval: tuple[float, float], goal: tuple[float, float],
              rate: float, accel: float, max_rate: float, end: float | None = None) -> float:
    """The contraction rate λ (1/s) of a cell's funnel from ``interval`` to
    ``goal`` for a state starting at ``x0`` and led to ``end`` (default the
    goal's middle): ``rate``, raised for a short move so that the nominal
    course's peak acceleration, about travel · λ² (the smooth funnel's shape
    has |s̈| <= λ²), reaches ``accel``, but at most ``max_rate``. The travel
    is the furthest the state or an edge has to go. A constant λ > 0 per cell
    is all the proof asks (docs/method.md, "Rate per cell"); accel 0 keeps
    ``rate``."""
    if accel <= 0.0:
        return rate
    end = 0.5 * (goal[0] + goal[1]) if end is None else end
    travel = max(abs(x0 - end), abs(interval[0] - goal[0]), abs(interval[1] - goal[1]))
    if travel <= 0.0:
        return max(rate, max_rate)
    return max(rate, min(max_rate, math.sqrt(accel / travel)))


class OutsideFunnel(ValueError):
    """The state is not strictly inside the performance functions: the law is
    undefined there (it happens only if the invariance already failed)."""


def funnel_coordinate(x: float, funnel: Funnel, t: float) -> float:
    """z1 = ln((x - ρ_l)/(ρ_u - x)) of Eq. 40 (OutsideFunnel if undefined)."""
    rl, ru, *_ = funnel.at(t)
    if x - rl <= 0.0 or ru - x <= 0.0:
        raise OutsideFunnel(f'state {x:.6g} outside the funnel [{rl:.6g}, {ru:.6g}]')
    return math.log((x - rl) / (ru - x))


def ppc_acceleration(x: float, dx: float, funnel: Funnel, t: float,
                     k1: float = 1.0, k2: float = 1.0, damping: float = 0.0,
                     start: float = 0.0, weight: float = 1.0, start_rate: float = 0.0
                     ) -> float:
    """The desired acceleration keeping x inside the funnel (Eqs. 18-20).

    ``damping`` ζ adds 2 ζ a to K2. ``start`` is z1 at t = 0 and
    ``start_rate`` its rate then (``funnel_rate``): z1 then tracks r(t)
    (``tracked_reference``) down to 0 instead of being pulled to 0 at once
    (docs/method.md, "Smooth funnels"). With e1 = z1 - r the proof is Eq.
    44's with e1 for z1 (V̇ = -K1 e1² - K2 z2²): e1 and z2 stay bounded, so
    z1 does, so x stays strictly inside; and r → z* (``funnel.aim``), so x
    converges to the goal interval's point at z1 = z*, its middle for z* = 0.
    start = start_rate = z* = 0 is the paper's law.

    ``weight`` c (constant over the cell, from ``stiffness_weight``) scales
    the stiffness term and the damping with it: V = ½ c e1² + ½ z2² gives
    V̇ = -c K1 e1² - K2 z2², so the same holds for any c > 0; c = 1 is the
    paper's law."""
    rl, ru, drl, dru, ddrl, ddru = funnel.at(t)
    el, eu, a, b = _distances(x, rl, ru, drl, dru)
    r, dr, ddr = tracked_reference(start, start_rate, funnel.rate, t, funnel.aim)
    z1 = math.log(el / eu)                                   # Eq. 40
    e1 = z1 - r
    v = (b + dr - k1 * e1) / a                               # Eq. 19, tracking r
    # Time derivatives (docs/method.md), for v̇.
    de1 = a * dx - b - dr
    da = -(dx - drl) / el ** 2 + (dx - dru) / eu ** 2
    db = ddrl / el - drl * (dx - drl) / el ** 2 + ddru / eu - dru * (dru - dx) / eu ** 2
    dv = ((db + ddr - k1 * de1) * a - (b + dr - k1 * e1) * da) / a ** 2
    k2 = k2 + 2.0 * damping * math.sqrt(weight) * a
    return -k2 * (dx - v) + dv - weight * a * e1             # Eq. 18 / 36
