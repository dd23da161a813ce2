"""RViz markers of a plan: each cell's region as line strips (outer ring and
holes), its index as text, and the start and goal poses as arrows."""
from __future__ import annotations

import colorsys
import math

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from transport_common.plan import CellPlan
from transport_common.scenario import Scenario


def _color(i: int, n: int, alpha: float = 0.9) -> ColorRGBA:
    r, g, b = colorsys.hsv_to_rgb(0.7 * i / max(1, n - 1), 0.8, 0.9)
    return ColorRGBA(r=r, g=g, b=b, a=alpha)


def _arrow(pose, ns: str, marker_id: int, frame_id: str, color: ColorRGBA) -> Marker:
    x, y, theta = pose
    m = Marker(ns=ns, id=marker_id, type=Marker.ARROW, action=Marker.ADD)
    m.header.frame_id = frame_id
    m.pose.position.x, m.pose.position.y = float(x), float(y)
    m.pose.orientation.z, m.pose.orientation.w = math.sin(theta / 2), math.cos(theta / 2)
    m.scale.x, m.scale.y, m.scale.z = 0.6, 0.08, 0.08
    m.color = color
    return m


def plan_markers(plan: CellPlan, scenario: Scenario, frame_id: str) -> MarkerArray:
    """Markers of the cells (namespace ``cells``, ``cell_ids``) and of the start
    and goal (``start``, ``goal``), in ``frame_id``."""
    out = MarkerArray()
    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id = frame_id
    out.markers.append(clear)
    n = len(plan.cells)
    marker_id = 0
    for i, cell in enumerate(plan.cells):
        for poly in cell.region.geoms:
            for ring in [poly.exterior, *poly.interiors]:
                m = Marker(ns='cells', id=marker_id, type=Marker.LINE_STRIP, action=Marker.ADD)
                m.header.frame_id = frame_id
                m.pose.orientation.w = 1.0
                m.scale.x = 0.02
                m.color = _color(i, n)
                m.points = [Point(x=float(x), y=float(y), z=0.0) for x, y in ring.coords]
                out.markers.append(m)
                marker_id += 1
        c = cell.region.representative_point()
        t = Marker(ns='cell_ids', id=i, type=Marker.TEXT_VIEW_FACING, action=Marker.ADD)
        t.header.frame_id = frame_id
        t.pose.position.x, t.pose.position.y, t.pose.position.z = c.x, c.y, 0.1
        t.pose.orientation.w = 1.0
        t.scale.z = 0.25
        t.color = _color(i, n, 1.0)
        t.text = str(i + 1)
        out.markers.append(t)
    out.markers.append(_arrow(scenario.start_object, 'start', 0, frame_id,
                              ColorRGBA(r=0.2, g=0.8, b=0.2, a=1.0)))
    out.markers.append(_arrow(scenario.goal_object, 'goal', 0, frame_id,
                              ColorRGBA(r=1.0, g=0.5, b=0.0, a=1.0)))
    return out
