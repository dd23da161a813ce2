"""Reservations between teams (transport_fleet/reservation.py).

The swept area of a cell must hold the team's whole footprint at every
configuration of the cell (the certificate the rule between teams rests on),
and a team may hold an area only where no other team's meets it."""
from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, box

from scenario_fixtures import REPO
from transport_common.footprint import placed_polygons
from transport_common.model import Configuration
from transport_common.plan import PlanCell
from transport_common.scenario import load_scenario
from transport_fleet.reservation import ReservationBook, swept_area
from transport_planner.approximation import build_virtual_robot


def _cell(x0: float, theta=(0.2, 0.6), joints=((-0.3, 0.1), (0.0, 0.4))) -> PlanCell:
    return PlanCell(theta=theta, joints=((joints[0],), (joints[1],)),
                    region=MultiPolygon([box(x0, 3.0, x0 + 1.5, 4.0)]))


def test_a_cells_swept_area_holds_the_team_at_every_configuration_of_the_cell():
    scenario = load_scenario(REPO / 'config' / 'scenarios' / 'open_room.yaml')
    vr = build_virtual_robot(scenario)
    cell = _cell(3.0)
    area = swept_area(vr, cell)
    rng = np.random.default_rng(7)
    corners = [(x, y) for x in (3.0, 4.5) for y in (3.0, 4.0)]
    for k in range(300):
        x, y = corners[k] if k < 4 else (rng.uniform(3.0, 4.5), rng.uniform(3.0, 4.0))
        theta = (0.2, 0.6)[k % 2] if k < 8 else rng.uniform(0.2, 0.6)
        q = ((rng.uniform(-0.3, 0.1),), (rng.uniform(0.0, 0.4),))
        footprint = shapely.union_all(list(placed_polygons(
            scenario, Configuration(x, y, theta, q)).values()))
        assert area.buffer(1e-9).contains(footprint), (x, y, theta, q)
    # ... and is not much more than it: within the parts' reach of the region
    reach = max(float(np.max(np.linalg.norm(p.vertices, axis=1))) + p.radius_theta
                for p in vr.parts)
    assert area.within(cell.region.buffer(reach))
    assert area.area < 4.0 * cell.region.buffer(1.5).area


def test_a_team_holds_an_area_only_where_no_other_teams_meets_it():
    scenario = load_scenario(REPO / 'config' / 'scenarios' / 'open_room.yaml')
    vr = build_virtual_robot(scenario)
    near, far = swept_area(vr, _cell(3.0)), swept_area(vr, _cell(4.0))
    apart = swept_area(vr, _cell(9.0))
    assert near.intersects(far) and not near.intersects(apart)
    book = ReservationBook()
    assert book.reserve('north', 0, near) is None
    assert book.reserve('north', 1, far) is None            # a team's own areas may meet
    assert book.reserve('south', 0, far) == 'north'         # refused, naming who holds it
    assert 0 not in book.held.get('south', {})
    assert book.reserve('south', 0, apart) is None
    book.release('north', 0)
    assert book.reserve('south', 1, far) == 'north'         # north still holds cell 1
    book.release('north', 1)
    assert book.reserve('south', 1, far) is None
