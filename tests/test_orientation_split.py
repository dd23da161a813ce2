"""A found plan's cells split in orientation where that widens their regions
or the room along the object's way (transport_planner/orientation_split.py;
docs/method.md, "Orientation splits")."""
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from scenario_fixtures import SCENARIOS
from transport_common.plan import PlanStatus, largest_polygon
from transport_common.scenario import load_scenario, scenario_from_dict
from transport_common.way_room import way_rooms
from transport_planner.cell_geometry import CellGeometry, region_width
from transport_planner.decomposition import PlannerConfig, plan_scenario
from transport_planner.orientation_split import WIDENING, SplitConfig, split_orientations
from transport_planner.validation import plan_violations

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / 'bench'))
from aisles import aisle_layout  # noqa: E402


@pytest.fixture(scope='module')
def warehouse():
    scenario = load_scenario(SCENARIOS / 'warehouse.yaml')
    return scenario, plan_scenario(scenario, PlannerConfig(orientation_splits=0)).plan


def _parent(cell, cells):
    """The found cell ``cell`` was split from: the same joint boxes, an
    orientation interval holding ``cell``'s."""
    return next(c for c in cells if c.joints == cell.joints
                and c.theta[0] <= cell.theta[0] and cell.theta[1] <= c.theta[1])


def test_split_cells_are_free_connected_and_wider(warehouse):
    scenario, found = warehouse
    split = plan_scenario(scenario, PlannerConfig(orientation_splits=8)).plan
    assert split.status == PlanStatus.FOUND
    assert len(found.cells) < len(split.cells) <= len(found.cells) + 8
    # Sampled configurations free, consecutive cells overlapping, the start
    # in the first cell and the goal in the last.
    assert plan_violations(scenario, split, n_random=30) == []
    widened = 0
    for cell in split.cells:
        parent = _parent(cell, found.cells)
        region, before = largest_polygon(cell.region), largest_polygon(parent.region)
        # A half keeps its cell's region (safe for it: the half's
        # configurations are the cell's), so no overlap of the chain shrinks.
        assert before.difference(region).area < 1e-9
        widened += region_width(region) >= WIDENING * region_width(before)
    assert widened >= 1


def test_the_number_of_splits_is_bounded(warehouse):
    scenario, found = warehouse
    one = plan_scenario(scenario, PlannerConfig(orientation_splits=1)).plan
    assert [c.theta for c in one.cells] != [c.theta for c in found.cells]   # one split made
    assert len(one.cells) <= len(found.cells) + 1
    assert plan_violations(scenario, one, n_random=30) == []


def _least_room(scenario, plan) -> float:
    """The least room along the object's way over the legs that run
    straight in their cells (way_room.py)."""
    rooms = way_rooms(plan.cells, scenario.start_object, scenario.goal_object)
    return min(r.least for r in rooms if r.straight)


def test_a_dock_cell_that_leaves_a_sliver_in_the_aisle_is_split_for_room():
    # bench/aisles.py's layout 12: the whole open band of the MovingAI floor
    # and a 2 m row aisle; the found plan's cell from the dock into the aisle
    # holds orientations 0.53 rad wide, and leaves the object 1 cm there.
    scenario = scenario_from_dict(aisle_layout(12).scenario)
    config = PlannerConfig()
    found = plan_scenario(scenario, replace(config, orientation_splits=0)).plan
    assert found.status == PlanStatus.FOUND
    geometry = CellGeometry(scenario, config.safety_margin)
    cells = split_orientations(geometry, scenario, found.cells, SplitConfig(
        config.orientation_splits, config.slice_overlap, config.min_region_overlap))
    split = replace(found, cells=cells)
    assert _least_room(scenario, found) < 0.05
    assert _least_room(scenario, split) > 0.15
    assert plan_violations(scenario, split, n_random=30) == []
