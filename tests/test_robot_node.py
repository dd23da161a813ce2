"""The robot nodes over DDS with the real planner and simulator: the
transport completes; each robot listens only to the plan, the object's state,
its own joint states and the ready topic; a malformed plan moves nothing."""
import math

from geometry_msgs.msg import Pose2D
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from transport_msgs.msg import Cell, CellPlan, Interval, Ready, SafetyStatus

from ros_harness import executable
from scenario_fixtures import SCENARIOS
from transport_common.ros.qos import PLAN_QOS, STATE_QOS, ready_sub_qos

SCENARIO = str(SCENARIOS / 'open_room.yaml')


def _start_system(ros_domain, tmp_path, with_planner=True):
    procs = []
    if with_planner:
        procs.append(ros_domain.start([executable('planner'), '--ros-args', '-p',
                                       f'scenario:={SCENARIO}'], 'planner', tmp_path))
    procs.append(ros_domain.start([executable('sim'), '--ros-args', '-p',
                                   f'scenario:={SCENARIO}'], 'sim', tmp_path))
    for k in range(2):
        procs.append(ros_domain.start([executable('robot'), '--ros-args', '-p', f'robot_id:={k}',
                                       '-p', f'scenario:={SCENARIO}'], f'robot_{k}', tmp_path))
    return procs


def test_transport_completes_and_robots_listen_only_to_their_inputs(ros_domain, tmp_path):
    procs = _start_system(ros_domain, tmp_path)
    probe = ros_domain.node()
    odom, safety, ready = [], [], []
    probe.create_subscription(Odometry, '/object/odom', odom.append, STATE_QOS)
    probe.create_subscription(SafetyStatus, '/safety', safety.append, STATE_QOS)
    probe.create_subscription(Ready, '/ready', ready.append, ready_sub_qos(2))

    def at_goal():
        if not odom:
            return False
        p = odom[-1].pose.pose
        return math.hypot(p.position.x - 7.0, p.position.y - 4.5) < 0.01 and \
            abs(math.remainder(2 * math.atan2(p.orientation.z, p.orientation.w) - 1.0,
                               2 * math.pi)) < 0.01
    probe.wait_for(at_goal, 240, 'the object at the goal (7.0, 4.5, 1.0)')
    assert safety and safety[-1].collision_count == 0
    assert {(r.robot_id, r.cell_index) for r in ready} == {(0, 1), (1, 1)}

    for k in range(2):
        subs = {name for name, _ in probe.get_subscriber_names_and_types_by_node(
            'robot', f'/robot_{k}')} - {'/parameter_events'}
        assert subs == {'/plan', '/object/odom', f'/robot_{k}/joint_states', '/ready'}, subs
        pubs = {name for name, _ in probe.get_publisher_names_and_types_by_node(
            'robot', f'/robot_{k}')} - {'/parameter_events', '/rosout'}
        assert pubs == {f'/robot_{k}/effort_command', '/ready'}, pubs
    for proc in procs:
        assert proc.stop() == 0, proc.output()


def test_malformed_plan_is_rejected_and_nothing_moves(ros_domain, tmp_path):
    procs = _start_system(ros_domain, tmp_path, with_planner=False)
    probe = ros_domain.node()
    plan = CellPlan(status=CellPlan.STATUS_FOUND, scenario='open_room', joint_counts=[1, 1],
                    start=Pose2D(x=3.0, y=4.5), goal=Pose2D(x=7.0, y=4.5, theta=1.0))
    plan.cells.append(Cell(theta=Interval(lo=float('nan'), hi=1.0),
                           joints=[Interval(lo=-1.0, hi=0.1), Interval(lo=-1.0, hi=0.1)]))
    pub = probe.create_publisher(CellPlan, '/plan', PLAN_QOS)
    pub.publish(plan)
    efforts = []
    probe.create_subscription(JointState, '/robot_0/effort_command', efforts.append, STATE_QOS)
    for k in (1, 2):
        procs[k].wait_for_output('rejected malformed plan', timeout=60)
    # No effort was ever sent, so the lock-step simulation never stepped.
    probe.wait_for(lambda: 'waiting at t = 0.000 s' in procs[0].output(), 30,
                   'the simulator to wait for commands')
    assert efforts == []
    for proc in procs:
        assert proc.stop() == 0, proc.output()
