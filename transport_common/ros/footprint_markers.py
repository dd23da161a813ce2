"""RViz markers of the workspace (walls and obstacles) and of the system's
footprint at a configuration (object, bases, links), as line strips in the
world frame."""
from __future__ import annotations

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from transport_common.footprint import placed_polygons
from transport_common.scenario import Configuration, Scenario

_OBJECT = ColorRGBA(r=0.1, g=0.4, b=0.9, a=1.0)
_ROBOT = ColorRGBA(r=0.95, g=0.45, b=0.1, a=1.0)
_WALL = ColorRGBA(r=0.2, g=0.2, b=0.2, a=1.0)


def _strip(coords, ns: str, marker_id: int, frame_id: str, color: ColorRGBA,
           width: float, stamp=None) -> Marker:
    m = Marker(ns=ns, id=marker_id, type=Marker.LINE_STRIP, action=Marker.ADD)
    m.header.frame_id = frame_id
    if stamp is not None:
        m.header.stamp = stamp
    m.pose.orientation.w = 1.0
    m.scale.x = width
    m.color = color
    m.points = [Point(x=float(x), y=float(y), z=0.0) for x, y in coords]
    return m


def workspace_markers(scenario: Scenario, frame_id: str) -> MarkerArray:
    """The boundary and every obstacle (namespace ``workspace``)."""
    rings = [scenario.workspace.boundary, *scenario.workspace.obstacles]
    return MarkerArray(markers=[_strip([*r, r[0]], 'workspace', i, frame_id, _WALL, 0.04)
                                for i, r in enumerate(rings)])


def footprint_markers(scenario: Scenario, config: Configuration, frame_id: str,
                      stamp=None) -> MarkerArray:
    """Every component's outline at ``config`` (namespace ``footprint``, one id
    per component, so successive arrays replace each other in RViz)."""
    out = MarkerArray()
    for i, (name, poly) in enumerate(placed_polygons(scenario, config).items()):
        color = _OBJECT if name == 'object' else _ROBOT
        out.markers.append(_strip(poly.exterior.coords, 'footprint', i, frame_id, color,
                                  0.02, stamp))
    return out
