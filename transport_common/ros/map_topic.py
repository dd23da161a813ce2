"""A workspace from a latched ``nav_msgs/OccupancyGrid`` (the planner's and
the simulator's parameter ``map_topic``): the map a map_server or a SLAM
node serves on ``/map`` instead of the scenario's own workspace. The
polygons are made as from a map file (transport_common.occupancy:
conservative, every occupied or unknown cell inside an obstacle), so the
planner and the simulator, each converting the same message, build the same
walls."""
from __future__ import annotations

from nav_msgs.msg import OccupancyGrid
from rclpy.node import Node
from rclpy.wait_for_message import wait_for_message

from transport_common.kinematics import quaternion_xyzw_to_yaw
from transport_common.occupancy import MapError, map_workspace, occupancy_from_grid
from transport_common.parameters import ParameterError
from transport_common.ros.qos import PLAN_QOS
from transport_common.scenario import MapInfo, Scenario, ScenarioError, scenario_on_map

MAP_QOS = PLAN_QOS   # as map_server publishes: reliable, transient local, keep last 1


def scenario_on_map_msg(scenario: Scenario, msg: OccupancyGrid, topic: str) -> Scenario:
    """``scenario`` with the workspace of ``msg`` (received on ``topic``);
    ScenarioError naming the topic and the field when it cannot be used."""
    info = msg.info
    o = info.origin
    yaw = quaternion_xyzw_to_yaw(o.orientation.x, o.orientation.y, o.orientation.z,
                                 o.orientation.w)
    try:
        grid = occupancy_from_grid(msg.data, info.width, info.height, info.resolution,
                                   (o.position.x, o.position.y, yaw), topic)
    except MapError as exc:
        raise ScenarioError(exc.file, exc.field, exc.problem) from None
    ws = map_workspace(grid)
    return scenario_on_map(scenario, ws.boundary, ws.obstacles,
                           MapInfo(topic, ws.cells, len(ws.obstacles), ws.growth), topic)


def wait_for_map(node: Node, scenario: Scenario, topic: str, timeout: float) -> Scenario:
    """``scenario`` on the first map on ``topic`` (waited for up to
    ``timeout`` s of wall time: a node without its map must not start on
    the wrong walls). ParameterError when none comes."""
    node.get_logger().info(f'waiting for the map on {topic} (nav_msgs/OccupancyGrid, '
                           f'transient local; up to {timeout:g} s)')
    ok, msg = wait_for_message(OccupancyGrid, node, topic, qos_profile=MAP_QOS,
                               time_to_wait=timeout)
    if not ok or msg is None:
        raise ParameterError(f'parameter map_topic: no map on {topic} within {timeout:g} s')
    out = scenario_on_map_msg(scenario, msg, topic)
    m = out.workspace.map_info
    assert m is not None
    node.get_logger().info(
        f'map from {topic}: {msg.info.width} x {msg.info.height} cells of '
        f'{msg.info.resolution:g} m, {m.cells} blocked, {m.obstacles} obstacles '
        f'(grown by at most {m.growth:.3f} m)')
    return out
