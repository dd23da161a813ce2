"""Which /ready announcements count (transport_common.announcements): every
one of an honest run, and a random flood moves no cell's start."""
import numpy as np

from transport_common.announcements import Announcements, cell_starts, counted
from transport_system.recording import ReadyRecord

DELAY = 0.02


def _honest(n_robots=2, n_cells=6):
    """Each robot ready for cell c at 2c s (+0.1 s for robot 1), received 5 ms later."""
    return [ReadyRecord(k, c, 2.0 * c + 0.1 * k, 2.0 * c + 0.1 * k + 0.005)
            for c in range(1, n_cells) for k in range(n_robots)]


def test_every_honest_announcement_counts():
    honest = _honest()
    a = counted(honest, 2, 6, DELAY)
    assert a.accepted == sorted(honest, key=lambda r: r.received) and a.refused == 0
    assert np.allclose(a.starts[1:], [2.0 * c + 0.1 + DELAY for c in range(1, 6)])


def test_a_flood_of_implausible_announcements_and_replays_moves_no_cell():
    honest = _honest()
    rng = np.random.default_rng(7)
    arrivals = np.sort(rng.uniform(0.0, 12.0, 5000))
    # Random robots and cells, stamps far in the past or ahead of the states:
    past = rng.uniform(-50.0, -1.0, arrivals.size)
    ahead = arrivals + rng.uniform(1.5, 50.0, arrivals.size)
    flood = [ReadyRecord(int(rng.integers(-1, 4)), int(rng.integers(-1, 9)),
                         float(p if rng.random() < 0.5 else f), float(t))
             for t, p, f in zip(arrivals, past, ahead)]
    # ... and replays of the honest ones, a thousand each, 1 ms apart.
    replays = [ReadyRecord(r.robot_id, r.cell_index, r.stamp, r.received + 0.001 * i)
               for r in honest for i in range(1, 1000)]
    a = counted(honest + flood + replays, 2, 6, DELAY)
    assert np.array_equal(a.starts, cell_starts(honest, 2, 6, DELAY))
    # A replay counts at most once every REPEAT_INTERVAL (0.05 s): 19 per honest one.
    assert len(a.accepted) <= 20 * len(honest) and a.refused >= len(flood)


def test_a_plausible_forgery_counts_as_it_does_for_the_robots():
    """The limit of an unauthenticated topic (docs/robustness.md, "Security"): an
    announcement a robot could have made counts, for the robots as here."""
    honest = _honest()
    forged = ReadyRecord(1, 2, 4.0, 4.0)   # robot_1 "ready for cell 2" 0.1 s early
    a = counted(honest + [forged], 2, 6, DELAY)
    assert a.starts[2] == 4.0 + DELAY


def test_the_rules_say_why():
    a = Announcements(2, 4, DELAY)
    assert 'no robot_2' in a.offer(ReadyRecord(2, 1, 1.0), 1.0)
    assert 'no cell 4' in a.offer(ReadyRecord(0, 4, 1.0), 1.0)
    assert 'older than the plan' in a.offer(ReadyRecord(0, 1, -1.0), 1.0)
    assert 'ahead of the latest state' in a.offer(ReadyRecord(0, 1, 5.0), 1.0)
    assert 'more than two ahead' in a.offer(ReadyRecord(0, 3, 1.0), 1.0)
    assert a.offer(ReadyRecord(0, 1, 1.0), 1.0) == ''
    assert a.offer(ReadyRecord(1, 1, 1.2), 1.2) == ''     # cell 1 starts at 1.22 s
    assert 'before cell 1 started' in a.offer(ReadyRecord(0, 2, 1.1), 1.3)
    assert 'a repeat' in a.offer(ReadyRecord(0, 1, 1.0), 1.03)
    assert a.offer(ReadyRecord(0, 1, 1.0), 1.3) == ''
