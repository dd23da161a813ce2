"""The measurements the benchmark scripts make from a run: what they report
must be what happened (bench/command_skew.py, bench/cell_times.py, bench/speed.py)."""
import sys
from pathlib import Path

import numpy as np
from shapely.geometry import MultiPolygon, box

from transport_common.plan import PlanCell

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / 'bench'))
from cell_times import _narrowest_overlap  # noqa: E402
from command_skew import answered_stamps  # noqa: E402
from speed import longest_slow  # noqa: E402


def test_the_command_in_force_is_the_newest_received():
    # (arrival, answered stamp): two commands arrive together at 0.02 s, and
    # one for an older state arrives late, at 0.035 s: it does not replace
    # the newer one in force.
    commands = np.array([[0.01, 0.0], [0.02, 0.01], [0.02, 0.02], [0.035, 0.005],
                         [0.04, 0.03]])
    t = np.array([0.005, 0.01, 0.015, 0.02, 0.03, 0.036, 0.04])
    assert answered_stamps(t, commands).tolist() == [-np.inf, 0.0, 0.0, 0.02, 0.02, 0.02, 0.03]
    # With a 20 ms command delay each takes effect at its stamp + 20 ms (or
    # on arrival when later): the one answering 0.01 s from 0.03 s on.
    assert answered_stamps(t, commands, delay=0.02).tolist() == \
        [-np.inf, -np.inf, -np.inf, 0.0, 0.01, 0.01, 0.02]


def test_the_longest_slow_stretch_outside_the_last_cell_and_its_distance_from_the_goal():
    t = np.arange(10) * 0.01
    speed = np.array([0.1, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    cell = np.array([0, 0, 0, 0, 0, 1, 1, 2, 2, 2])          # 3 cells: the last not counted
    xy = np.column_stack([np.arange(10) * 0.1, np.zeros(10)])
    longest, since, far = longest_slow(t, np.full(10, 0.01), speed, cell, 3, xy, (1.0, 0.0))
    assert round(longest, 6) == 0.03 and since == 0.01
    assert round(far, 6) == 0.9                               # at x = 0.1 m, 0.9 m from the goal


def test_the_narrowest_joint_overlap_of_two_cells():
    region = MultiPolygon([box(0, 0, 1, 1)])
    a = PlanCell((0.0, 0.1), (((0.0, 0.2),), ((0.0, 0.5), (0.1, 0.3))), region)
    b = PlanCell((0.0, 0.1), (((0.15, 0.4),), ((0.2, 0.6), (0.0, 0.2))), region)
    assert round(_narrowest_overlap(a, b), 9) == 0.05
