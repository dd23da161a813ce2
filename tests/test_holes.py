"""The position law converges in cells with holes (docs/method.md, "Holes";
the generator and the figures: bench/holes.py): a generated family of
regions with one to three holes and starts aligned with a hole and the
target, nearly aligned, a hand's width from a hole or anywhere; and the
whole team, in closed loop on MuJoCo, past pillars on its start-goal line.
(The exactly aligned pillar over DDS: tests/test_run.py.)"""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / 'bench'))

from holes import closed_loop_scenarios, position_cases, run_closed_loop, run_position_case  # noqa: E402

CASES = position_cases(8, 3)          # 24 cases; bench/holes.py runs more
LIMIT = 60.0                          # s of simulated time


def test_the_family_mixes_hole_counts_and_start_kinds():
    kinds = {c.kind for c in CASES}
    holes = {len(c.region.interiors) for c in CASES}
    assert kinds == {'aligned', 'nearly', 'hand', 'anywhere'} and holes == {1, 2, 3}


@pytest.mark.parametrize('case', CASES, ids=lambda c: f'{len(c.region.interiors)}-holes-{c.kind}')
def test_the_position_law_reaches_the_target_inside_the_region(case):
    reached, seconds, why = run_position_case(case, LIMIT)
    assert reached, f'start {case.start}, target {case.target}: {why}'
    assert seconds < LIMIT


@pytest.mark.parametrize('index', [0, 1, 2], ids=['aligned-1-pillar', 'nearly-2-pillars',
                                                   'aligned-3-pillars'])
def test_the_team_passes_pillars_on_its_line_in_closed_loop(index):
    ok, goal_time, why, _ = run_closed_loop(closed_loop_scenarios(3)[index])
    assert ok, why
