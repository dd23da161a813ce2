"""Prescribed performance control (paper Eqs. 17-20 for the orientation,
Eqs. 35-39 for the joints; docs/method.md).

A scalar state x with dynamics ẍ = a must stay strictly between two
*performance functions* that shrink exponentially from the current cell's
interval [l, u] to the goal interval [l_G, u_G] (Eq. 17 / 39):

    ρ_l(t) = l_G + (l - l_G) e^{-λ t},   ρ_u(t) = u_G + (u - u_G) e^{-λ t}.

With z1 = ln((x - ρ_l)/(ρ_u - x)) (Eq. 40), a = 1/(x - ρ_l) + 1/(ρ_u - x) and
b = ρ̇_l/(x - ρ_l) + ρ̇_u/(ρ_u - x) (Eq. 20), so that ż1 = a ẋ - b, the virtual
velocity v = (b - K1 z1)/a (Eq. 19) and the acceleration

    a_des = -K2 (ẋ - v) + v̇ - a z1            (Eq. 18 without the inertia)

give V̇ = -K1 z1² - K2 z2² for V = ½ z1² + ½ z2², z2 = ẋ - v (Eq. 44): x never
reaches a performance function and converges to the goal interval's middle.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Funnel:
    """Performance functions from [lo, hi] at t = 0 to [goal_lo, goal_hi];
    rate ``rate`` (1/s). Units of the state (rad or m)."""

    lo: float
    hi: float
    goal_lo: float
    goal_hi: float
    rate: float

    def at(self, t: float) -> tuple[float, float, float, float, float, float]:
        """(ρ_l, ρ_u, ρ̇_l, ρ̇_u, ρ̈_l, ρ̈_u) at time t >= 0 (Eq. 17)."""
        e = math.exp(-self.rate * max(t, 0.0))
        rl = self.goal_lo + (self.lo - self.goal_lo) * e
        ru = self.goal_hi + (self.hi - self.goal_hi) * e
        drl, dru = -self.rate * (rl - self.goal_lo), -self.rate * (ru - self.goal_hi)
        return rl, ru, drl, dru, -self.rate * drl, -self.rate * dru

    def contains(self, x: float, t: float) -> bool:
        rl, ru, *_ = self.at(t)
        return rl < x < ru


class OutsideFunnel(ValueError):
    """The state is not strictly inside the performance functions: the law is
    undefined there (it happens only if the invariance already failed)."""


def ppc_acceleration(x: float, dx: float, funnel: Funnel, t: float,
                     k1: float = 1.0, k2: float = 1.0) -> float:
    """The desired acceleration keeping x inside the funnel (Eqs. 18-20)."""
    rl, ru, drl, dru, ddrl, ddru = funnel.at(t)
    el, eu = x - rl, ru - x
    if el <= 0.0 or eu <= 0.0:
        raise OutsideFunnel(f'state {x:.6g} outside the funnel [{rl:.6g}, {ru:.6g}]')
    z1 = math.log(el / eu)                                   # Eq. 40
    a = 1.0 / el + 1.0 / eu                                  # Eq. 20
    b = drl / el + dru / eu
    v = (b - k1 * z1) / a                                    # Eq. 19
    # Time derivatives (docs/method.md), for v̇.
    dz1 = a * dx - b
    da = -(dx - drl) / el ** 2 + (dx - dru) / eu ** 2
    db = ddrl / el - drl * (dx - drl) / el ** 2 + ddru / eu - dru * (dru - dx) / eu ** 2
    dv = ((db - k1 * dz1) * a - (b - k1 * z1) * da) / a ** 2
    return -k2 * (dx - v) + dv - a * z1                      # Eq. 18 / 36
