"""The planner on warehouses it was not tuned on (bench/layouts.py): every
layout that is infeasible by construction is proved infeasible, and OMPL
finds no path there either; feasible ones give plans whose every cell is
free; the same input gives the same plan whatever the machine's load."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parent.parent / 'bench'
sys.path.insert(0, str(BENCH))

from layouts import layout  # noqa: E402

from transport_common.scenario import scenario_from_dict  # noqa: E402
from transport_planner.decomposition import PlannerConfig, plan_scenario  # noqa: E402
from transport_planner.validation import plan_violations  # noqa: E402

SEEDS = range(36)
INFEASIBLE = [s for s in SEEDS if layout(s).infeasible_by_construction]
FEASIBLE_FAST = [4, 5, 7, 8]   # quick grids and L-halls; the benchmark covers the rest


def test_generator_is_seeded_and_mixes_kinds_teams_and_verdicts():
    assert layout(3).scenario == layout(3).scenario
    kinds = {layout(s).kind for s in SEEDS}
    teams = {layout(s).team for s in SEEDS}
    assert kinds == {'serpentine', 'grid', 'l_hall'} and teams == {'pair', 'three', 'four'}
    assert 0.25 <= len(INFEASIBLE) / len(SEEDS) <= 0.5
    for s in SEEDS:
        scenario_from_dict(layout(s).scenario)   # valid: start and goal free


@pytest.mark.parametrize('seed', INFEASIBLE[::2])   # every other; the benchmark: all
def test_infeasible_by_construction_is_proved(seed):
    lay = layout(seed)
    scenario = scenario_from_dict(lay.scenario, lay.name)
    plan = plan_scenario(scenario, PlannerConfig(max_iterations=2000)).plan
    assert plan.status == 'infeasible', (lay.name, lay.infeasible_by_construction, plan.reason)


@pytest.mark.parametrize('seed', INFEASIBLE[::4])   # every fourth; the benchmark: all, 60 s
def test_ompl_finds_no_path_where_infeasible_by_construction(seed, tmp_path):
    # OMPL (no safety margin, so its problem is easier) finds no path either.
    path = layout(seed).write(tmp_path)
    out = subprocess.run([sys.executable, str(BENCH / 'planner_vs_ompl.py'), '--one', 'ompl',
                          str(path), '--ompl-time', '1'], capture_output=True, text=True,
                         timeout=120)
    result = json.loads([ln for ln in out.stdout.splitlines() if ln.startswith('{')][-1])
    assert result['status'] == 'timeout', (seed, result)


@pytest.mark.parametrize('seed', FEASIBLE_FAST)
def test_feasible_layout_gives_a_free_plan(seed):
    lay = layout(seed)
    scenario = scenario_from_dict(lay.scenario, lay.name)
    plan = plan_scenario(scenario, PlannerConfig()).plan
    assert plan.status == 'found', (lay.name, plan.reason)
    assert plan_violations(scenario, plan) == []


def test_same_plan_on_an_idle_and_a_loaded_machine(tmp_path):
    # The default limits are work limits: two CPU-bound processes beside the
    # planner change its timings, never its answer.
    lay = layout(16)
    path = lay.write(tmp_path)

    def plan_json(name):
        out = tmp_path / name
        subprocess.run([sys.executable, '-m', 'transport_planner.cli', str(path), '--out',
                        str(out), '--quiet'], check=True, capture_output=True, timeout=600)
        data = json.loads(out.read_text())
        data['stats'].pop('seconds')
        return data
    idle = plan_json('idle.json')
    burners = [subprocess.Popen([sys.executable, '-c', 'while True: pass'])
               for _ in range(2)]
    try:
        loaded = plan_json('loaded.json')
    finally:
        for b in burners:
            b.kill()
            b.wait()
    assert idle['status'] == 'found'
    assert idle == loaded
