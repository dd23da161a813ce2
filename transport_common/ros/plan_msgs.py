"""Conversions between the plan's data classes and ``transport_msgs/CellPlan``."""
from __future__ import annotations

import math

from geometry_msgs.msg import Pose2D
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.polygon import orient

from transport_common.plan import CellPlan, PlanCell, PlanError, PlanStats, PlanStatus, Task
from transport_common.scenario import Scenario
from transport_msgs.msg import Cell, Interval, PlannerStats, PolygonWithHoles, Ring
from transport_msgs.msg import CellPlan as CellPlanMsg

STATUS_TO_MSG = {PlanStatus.FOUND: CellPlanMsg.STATUS_FOUND,
                 PlanStatus.INFEASIBLE: CellPlanMsg.STATUS_INFEASIBLE,
                 PlanStatus.LIMIT: CellPlanMsg.STATUS_LIMIT}
STATUS_FROM_MSG = {v: k for k, v in STATUS_TO_MSG.items()}


def _ring_msg(coords) -> Ring:
    pts = list(coords)[:-1]  # shapely repeats the first vertex; the message does not
    return Ring(x=[float(p[0]) for p in pts], y=[float(p[1]) for p in pts])


def _polygon_msg(poly: Polygon) -> PolygonWithHoles:
    poly = orient(poly, 1.0)
    return PolygonWithHoles(outer=_ring_msg(poly.exterior.coords),
                            holes=[_ring_msg(h.coords) for h in poly.interiors])


def _ring_coords(ring: Ring, where: str) -> list[tuple[float, float]]:
    if len(ring.x) != len(ring.y) or len(ring.x) < 3:
        raise PlanError(f'{where}: a ring needs >= 3 vertices with as many x as y')
    pts = list(zip(ring.x, ring.y))
    if not all(math.isfinite(v) for p in pts for v in p):
        raise PlanError(f'{where}: non-finite vertex')
    return pts


def plan_to_msg(plan: CellPlan, scenario: Scenario, frame_id: str) -> CellPlanMsg:
    """The message for ``plan`` (header stamp left for the publisher to set):
    its start and goal are the plan's task, else the scenario's."""
    msg = CellPlanMsg(plan_id=plan.plan_id)
    task = plan.task or Task(scenario.start_object, scenario.start_joints,
                             scenario.goal_object)
    msg.header.frame_id = frame_id
    msg.status = STATUS_TO_MSG[plan.status]
    msg.scenario = plan.scenario
    msg.reason = plan.reason
    msg.joint_counts = list(scenario.joint_counts)
    msg.start = Pose2D(x=task.start_object[0], y=task.start_object[1],
                       theta=task.start_object[2])
    msg.start_joints = [float(v) for qk in task.start_joints for v in qk]
    msg.goal = Pose2D(x=task.goal_object[0], y=task.goal_object[1], theta=task.goal_object[2])
    for cell in plan.cells:
        msg.cells.append(Cell(
            theta=Interval(lo=cell.theta[0], hi=cell.theta[1]),
            joints=[Interval(lo=lo, hi=hi) for box in cell.joints for lo, hi in box],
            region=[_polygon_msg(p) for p in cell.region.geoms]))
    s = plan.stats
    msg.stats = PlannerStats(seconds=s.seconds, iterations=s.iterations, slices=s.slices,
                             cells=s.cells, unclassified_volume=s.unclassified_volume)
    return msg


def plan_from_msg(msg: CellPlanMsg) -> CellPlan:
    """The plan in ``msg``; raises PlanError (one line) for a malformed message:
    unknown status, NaN, an empty region, joint intervals that do not match
    ``joint_counts``."""
    if msg.status not in STATUS_FROM_MSG:
        raise PlanError(f'unknown status {msg.status}')
    counts = list(msg.joint_counts)
    cells = []
    for i, c in enumerate(msg.cells):
        where = f'cells[{i}]'
        if len(c.joints) != sum(counts):
            raise PlanError(f'{where}: {len(c.joints)} joint intervals, joint_counts '
                            f'{counts} need {sum(counts)}')
        for iv in [c.theta, *c.joints]:
            if not (math.isfinite(iv.lo) and math.isfinite(iv.hi)) or iv.lo > iv.hi:
                raise PlanError(f'{where}: invalid interval [{iv.lo}, {iv.hi}]')
        boxes, pos = [], 0
        for n in counts:
            boxes.append(tuple((iv.lo, iv.hi) for iv in c.joints[pos:pos + n]))
            pos += n
        polys = [Polygon(_ring_coords(p.outer, f'{where}.region'),
                         [_ring_coords(h, f'{where}.region') for h in p.holes])
                 for p in c.region]
        region = MultiPolygon(polys)
        if region.is_empty or not region.is_valid or region.area <= 0.0:
            raise PlanError(f'{where}: empty or invalid region')
        cells.append(PlanCell(theta=(c.theta.lo, c.theta.hi), joints=tuple(boxes),
                              region=region))
    s = msg.stats
    return CellPlan(scenario=msg.scenario, status=STATUS_FROM_MSG[msg.status],
                    stats=PlanStats(seconds=s.seconds, iterations=s.iterations,
                                    slices=s.slices, cells=s.cells,
                                    unclassified_volume=s.unclassified_volume),
                    cells=tuple(cells), reason=msg.reason, plan_id=msg.plan_id,
                    task=_task_from_msg(msg, counts))


def _task_from_msg(msg: CellPlanMsg, counts: list[int]) -> Task:
    """The start and goal the message's plan answers (PlanError when
    start_joints does not fit joint_counts or a value is not finite)."""
    values = [msg.start.x, msg.start.y, msg.start.theta, msg.goal.x, msg.goal.y,
              msg.goal.theta, *msg.start_joints]
    if not all(math.isfinite(v) for v in values):
        raise PlanError('start or goal: non-finite value')
    if len(msg.start_joints) != sum(counts):
        raise PlanError(f'start_joints: {len(msg.start_joints)} values, joint_counts '
                        f'{counts} need {sum(counts)}')
    joints, pos = [], 0
    for n in counts:
        joints.append(tuple(float(v) for v in msg.start_joints[pos:pos + n]))
        pos += n
    return Task((msg.start.x, msg.start.y, msg.start.theta), tuple(joints),
                (msg.goal.x, msg.goal.y, msg.goal.theta))
