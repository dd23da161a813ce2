"""The workspace from a latched nav_msgs/OccupancyGrid (parameter
``map_topic``), as a map_server serves ``/map``: the grid's cells in the
message's order, the same polygons as from the map file, and over DDS the
planner planning on the map's walls (not the scenario's) and the simulator
building them, or stopping in one line when no map comes."""
import numpy as np
import pytest
from nav_msgs.msg import OccupancyGrid

from ros_harness import REPO, executable
from transport_common.occupancy import MapError, occupancy_from_grid, read_map_server
from transport_common.plan import PlanStatus
from transport_common.ros.map_topic import MAP_QOS, scenario_on_map_msg
from transport_common.ros.plan_msgs import plan_from_msg
from transport_common.ros.qos import PLAN_QOS
from transport_common.scenario import ScenarioError, load_scenario
from transport_msgs.msg import CellPlan

MAPS = REPO / 'config' / 'maps'


def _grid_msg(path=MAPS / 'warehouse_floor.yaml') -> OccupancyGrid:
    """The map file as map_server would serve it (trinary: 0 free, 100 occupied)."""
    grid = read_map_server(path)
    msg = OccupancyGrid()
    msg.header.frame_id = 'map'
    rows, cols = grid.blocked.shape
    msg.info.width, msg.info.height, msg.info.resolution = cols, rows, grid.resolution
    msg.info.origin.position.x, msg.info.origin.position.y = grid.origin[:2]
    msg.info.origin.orientation.w = 1.0
    # The message's rows start at the origin (lowest y); the image's at the top.
    msg.data = np.where(grid.blocked[::-1], 100, 0).astype(np.int8).ravel().tolist()
    return msg


def test_grid_cells_are_read_from_the_origin_row_and_unknown_is_blocked():
    values = [0] * 12
    values[0] = 100          # the cell at the origin: lowest y, lowest x
    values[11] = -1          # the last: highest y, highest x (unknown)
    values[5] = 19           # below map_server's free threshold: free
    values[6] = 20
    grid = occupancy_from_grid(values, 4, 3, 0.5, (1.0, 2.0, 0.0), '/map')
    assert grid.blocked.shape == (3, 4)
    assert grid.blocked[2, 0] and grid.blocked[0, 3]      # image rows: the top first
    assert not grid.blocked[1, 1] and grid.blocked[1, 2]
    assert grid.blocked.sum() == 3


@pytest.mark.parametrize('kwargs, field', [
    ({'resolution': 0.0}, 'info.resolution'),
    ({'width': 0}, 'info.width'),
    ({'values': [0] * 5}, 'data'),
    ({'origin': (float('nan'), 0.0, 0.0)}, 'info.origin'),
])
def test_bad_grids_are_refused_naming_the_topic_and_field(kwargs, field):
    args = {'values': [0] * 12, 'width': 4, 'height': 3, 'resolution': 0.5,
            'origin': (0.0, 0.0, 0.0), 'source': '/map', **kwargs}
    with pytest.raises(MapError) as err:
        occupancy_from_grid(**args)
    assert err.value.file == '/map' and err.value.field == field


def test_the_served_map_gives_the_walls_of_the_map_file():
    from_file = load_scenario(MAPS / 'warehouse_map.yaml')
    on_topic = scenario_on_map_msg(from_file, _grid_msg(), '/map')
    assert len(on_topic.workspace.obstacles) == len(from_file.workspace.obstacles)
    assert on_topic.workspace.free.symmetric_difference(from_file.workspace.free).area < 1e-9
    assert on_topic.workspace.map_info.source == '/map'


def test_a_map_without_room_for_the_start_is_refused_naming_the_topic():
    scenario = load_scenario(MAPS / 'warehouse_map.yaml')
    msg = _grid_msg()
    msg.data = [100] * len(msg.data)
    with pytest.raises(ScenarioError) as err:
        scenario_on_map_msg(scenario, msg, '/map')
    assert '/map' in str(err.value)


def _box_scenario(tmp_path):
    """warehouse_map.yaml with an empty 18 x 12 m box as its own workspace:
    whatever walls the nodes use come from the map topic."""
    text = (MAPS / 'warehouse_map.yaml').read_text().replace(
        'workspace:\n  map: warehouse_floor.yaml',
        'workspace:\n  boundary: [[0, 0], [18, 0], [18, 12], [0, 12]]\n  obstacles: []  #')
    path = tmp_path / 'box.yaml'
    path.write_text(text)
    assert not load_scenario(path).workspace.obstacles
    return path


def test_planner_and_simulator_take_their_walls_from_the_map_topic(ros_domain, tmp_path):
    scenario = _box_scenario(tmp_path)
    probe = ros_domain.node('map_server_stand_in')
    map_pub = probe.create_publisher(OccupancyGrid, '/map', MAP_QOS)
    map_pub.publish(_grid_msg())
    plans = []
    probe.create_subscription(CellPlan, '/plan', plans.append, PLAN_QOS)
    args = ['--ros-args', '-p', f'scenario:={scenario}', '-p', 'map_topic:=/map']
    planner = ros_domain.start([executable('planner'), *args], 'planner', tmp_path)
    sim = ros_domain.start([executable('sim'), *args], 'sim', tmp_path)
    probe.wait_for(lambda: plans, 180, 'the plan')
    plan = plan_from_msg(plans[0])
    assert plan.status == PlanStatus.FOUND
    walls = load_scenario(MAPS / 'warehouse_map.yaml').workspace
    for cell in plan.cells:   # the object's positions keep clear of the map's shelves
        assert cell.region.intersection(walls.free).area == pytest.approx(cell.region.area)
    sim.wait_for_output('map from /map', timeout=60)
    assert f'{len(walls.obstacles)} obstacles' in sim.output()
    assert f'{len(walls.obstacles)} obstacles' in planner.output()
    assert sim.stop() == 0 and planner.stop() == 0


def test_no_map_stops_the_node_in_one_line(ros_domain, tmp_path):
    planner = ros_domain.start([executable('planner'), '--ros-args', '-p',
                                f'scenario:={_box_scenario(tmp_path)}', '-p', 'map_topic:=/map',
                                '-p', 'map_timeout:=1.0'], 'planner', tmp_path)
    assert planner.wait(timeout=60) == 2
    assert 'parameter map_topic: no map on /map within 1 s' in planner.output()
    assert 'Traceback' not in planner.output()
