"""One sample of every transport_msgs type, and a publisher process for them.

Run as a script, it publishes each sample on /test/<Type> (reliable,
transient local, so a late subscriber still gets it) and spins until SIGINT.
The test compares what it receives with ``samples()``.
"""
from __future__ import annotations

import sys

from geometry_msgs.msg import Point, Pose2D

from transport_msgs.msg import (
    Cell,
    CellPlan,
    Contact,
    Interval,
    PlannerStats,
    PolygonWithHoles,
    Ready,
    Ring,
    SafetyStatus,
)


def samples() -> dict:
    ring = Ring(x=[0.0, 1.5, 1.5, 0.0], y=[0.0, 0.0, 2.25, 2.25])
    hole = Ring(x=[0.5, 0.5, 1.0], y=[0.5, 1.0, 0.5])
    poly = PolygonWithHoles(outer=ring, holes=[hole])
    cell = Cell(theta=Interval(lo=1.47, hi=1.867),
                joints=[Interval(lo=-0.1, hi=0.567), Interval(lo=-0.567, hi=0.1)],
                region=[poly])
    stats = PlannerStats(seconds=1.25, iterations=42, slices=17, cells=1,
                         unclassified_volume=0.125)
    plan = CellPlan(status=CellPlan.STATUS_FOUND, scenario='warehouse', reason='',
                    joint_counts=[1, 1], start=Pose2D(x=0.9, y=2.0, theta=1.57),
                    start_joints=[0.0, 0.0], goal=Pose2D(x=5.0, y=8.0, theta=4.663),
                    cells=[cell], stats=stats)
    plan.header.frame_id = 'map'
    ready = Ready(robot_id=1, cell_index=7)
    ready.stamp.sec = 12
    ready.stamp.nanosec = 500
    contact = Contact(body1='robot_0/base', body2='wall', distance=-0.002,
                      position=Point(x=1.0, y=2.0, z=0.0))
    safety = SafetyStatus(collision_count=3, contacts=[contact], max_grasp_violation=1e-4)
    safety.header.frame_id = 'map'
    return {'Interval': Interval(lo=-1.0, hi=2.0), 'Ring': ring, 'PolygonWithHoles': poly,
            'Cell': cell, 'PlannerStats': stats, 'CellPlan': plan, 'Ready': ready,
            'Contact': contact, 'SafetyStatus': safety}


def main() -> int:
    # The product's node life cycle (transport_common/ros/runner.py): stop
    # signals noted before rclpy.init, so a SIGINT at any moment ends it with 0.
    from rclpy.node import Node

    from transport_common.ros.qos import PLAN_QOS
    from transport_common.ros.runner import run_node

    pubs = []

    def make_node() -> Node:
        node = Node('every_message_publisher')
        for name, msg in samples().items():
            pub = node.create_publisher(type(msg), f'/test/{name}', PLAN_QOS)
            pub.publish(msg)
            pubs.append(pub)
        node.get_logger().info(f'published {len(pubs)} message types')
        return node

    return run_node('every_message_publisher', make_node)


if __name__ == '__main__':
    sys.exit(main())
