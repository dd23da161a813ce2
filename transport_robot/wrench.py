"""Equal wrench sharing (paper Eq. 21 / Eq. 30; docs/method.md).

Each of the N robots applies, at its contact point, 1/N of the wrench that
gives the object its desired acceleration: the force f = M_L p̈ / N and the
moment about the contact point m = (I_L θ̈ + M_L (r × p̈)) / N, with
r = p_com - p_E (world frame) and the planar cross product r × f = r_x f_y -
r_y f_x. Summed and moved back to the centre of mass this is exactly
[M_L p̈; I_L θ̈] (tested).
"""
from __future__ import annotations

import numpy as np

from transport_common.scenario import Body


def cross2(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def share_of_wrench(obj: Body, accel: np.ndarray, p_com, p_contact, n_robots: int) -> np.ndarray:
    """[fx, fy, m] (N, N, N m about the contact point, world frame) one robot
    applies to the object for the object acceleration ``accel`` = [p̈x, p̈y, θ̈]."""
    r = np.asarray(p_com, float) - np.asarray(p_contact, float)
    f = obj.mass * np.asarray(accel[:2], float)
    m = obj.inertia * float(accel[2]) + cross2(r, f)
    return np.array([f[0], f[1], m]) / n_robots
