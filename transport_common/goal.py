"""When the object is at its goal: within 1 cm and 0.01 rad, and at rest
(the run's outcome, metrics.json, and the simulator's end_after_result)."""
from __future__ import annotations

import math

import numpy as np

from transport_common.plan import TWO_PI

GOAL_POSITION_TOLERANCE = 0.01     # m: object centre of mass to the goal position
GOAL_ORIENTATION_TOLERANCE = 0.01  # rad
GOAL_SPEED_TOLERANCE = 0.01        # m/s and rad/s: "at the goal" means at rest there


def goal_errors(pose: np.ndarray, goal) -> tuple[np.ndarray, np.ndarray]:
    """Position (m) and wrapped orientation (rad) errors of poses (n, 3)."""
    pose = np.atleast_2d(pose)
    pos = np.hypot(pose[:, 0] - goal[0], pose[:, 1] - goal[1])
    ori = np.abs(np.remainder(pose[:, 2] - goal[2] + math.pi, TWO_PI) - math.pi)
    return pos, ori


def at_goal(pose: np.ndarray, twist: np.ndarray, goal) -> np.ndarray:
    """(n,) boolean: at the goal pose within the tolerances, and at rest."""
    pos, ori = goal_errors(pose, goal)
    twist = np.atleast_2d(twist)
    return ((pos <= GOAL_POSITION_TOLERANCE) & (ori <= GOAL_ORIENTATION_TOLERANCE)
            & (np.hypot(twist[:, 0], twist[:, 1]) <= GOAL_SPEED_TOLERANCE)
            & (np.abs(twist[:, 2]) <= GOAL_SPEED_TOLERANCE))
