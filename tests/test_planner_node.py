"""The planner node publishes the plan once on the latched /plan topic; late
subscribers (a test probe, a robot node) still receive it."""
import signal

import shapely
from visualization_msgs.msg import MarkerArray

from ros_harness import executable
from scenario_fixtures import SCENARIOS
from transport_common.ros.plan_msgs import plan_from_msg
from transport_common.ros.qos import PLAN_QOS
from transport_common.scenario import load_scenario
from transport_msgs.msg import CellPlan


def _start_planner(ros_domain, tmp_path, scenario):
    proc = ros_domain.start([executable('planner'), '--ros-args', '-p',
                             f'scenario:={SCENARIOS / scenario}.yaml'], 'planner', tmp_path)
    proc.wait_for_output('published on /plan', timeout=120)
    return proc


def test_plan_reaches_late_subscribers(ros_domain, tmp_path):
    planner = _start_planner(ros_domain, tmp_path, 'open_room')
    # Both subscribers join after the plan was published.
    probe = ros_domain.node()
    got, markers = [], []
    probe.create_subscription(CellPlan, '/plan', got.append, PLAN_QOS)
    probe.create_subscription(MarkerArray, '/plan_markers', markers.append, PLAN_QOS)
    probe.wait_for(lambda: got and markers, 30, 'the latched plan and markers')
    msg = got[0]
    assert msg.status == CellPlan.STATUS_FOUND
    assert msg.scenario == 'open_room' and list(msg.joint_counts) == [1, 1]
    assert msg.header.frame_id == 'map'
    plan = plan_from_msg(msg)
    scenario = load_scenario(SCENARIOS / 'open_room.yaml')
    sx, sy, st = scenario.start_object
    assert plan.cells[0].contains(sx, sy, st, scenario.start_joints)
    assert plan.cells[-1].region.covers(shapely.Point(*scenario.goal_object[:2]))
    assert any(m.ns == 'cells' for m in markers[0].markers)

    robot = ros_domain.start([executable('robot'), '--ros-args', '-p', 'robot_id:=0', '-p',
                              f'scenario:={SCENARIOS / "open_room"}.yaml'], 'robot', tmp_path)
    robot.wait_for_output(f'received plan 0: status found, {len(plan.cells)} cells', timeout=30)
    assert robot.stop() == 0
    assert planner.stop() == 0


def test_infeasible_plan_is_published_with_its_reason(ros_domain, tmp_path):
    planner = _start_planner(ros_domain, tmp_path, 'corridor_infeasible')
    probe = ros_domain.node()
    got = []
    probe.create_subscription(CellPlan, '/plan', got.append, PLAN_QOS)
    probe.wait_for(lambda: got, 30, 'the latched plan')
    assert got[0].status == CellPlan.STATUS_INFEASIBLE
    assert 'no chain of over-approximation cells' in got[0].reason
    assert len(got[0].cells) == 0
    assert 'plan infeasible' in planner.output()
    # SIGUSR1 writes every thread's stack to the log and stops nothing.
    planner.popen.send_signal(signal.SIGUSR1)
    planner.wait_for_output('most recent call first', timeout=10)
    assert planner.popen.poll() is None and 'in _spin' in planner.output()
    assert planner.stop() == 0
