"""The robot nodes over DDS with the real simulator: a malformed plan moves
nothing; stale or NaN state means zero effort. (The whole transport over DDS,
and what each robot listens to, are in test_run.py.)"""
import math

from geometry_msgs.msg import Pose2D
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from ros_harness import executable
from scenario_fixtures import SCENARIOS
from transport_common.ros.qos import PLAN_QOS, STATE_QOS
from transport_msgs.msg import Cell, CellPlan, Interval, PolygonWithHoles, Ring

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


def _cell(theta=(-0.05, 0.9), joints=((-1.0, 0.1), (-1.0, 0.1)), square=(2.0, 3.5, 6.0, 5.5)):
    x0, y0, x1, y1 = square
    cell = Cell(theta=Interval(lo=theta[0], hi=theta[1]),
                joints=[Interval(lo=lo, hi=hi) for lo, hi in joints])
    cell.region.append(PolygonWithHoles(outer=Ring(x=[x0, x1, x1, x0], y=[y0, y0, y1, y1])))
    return cell


MALFORMED = {
    'NaN': [_cell(theta=(float('nan'), 1.0))],
    'empty region': [_cell(square=(2.0, 3.5, 2.0, 3.5))],
    'joint counts': [_cell(joints=((-1.0, 0.1),))],
    'cells that do not overlap': [_cell(), _cell(square=(7.0, 3.5, 9.0, 5.5))],
}


def test_malformed_plans_are_rejected_and_nothing_moves(ros_domain, tmp_path):
    procs = _start_system(ros_domain, tmp_path, with_planner=False)
    probe = ros_domain.node()
    pub = probe.create_publisher(CellPlan, '/plan', PLAN_QOS)
    efforts = []
    for k in range(2):
        probe.create_subscription(JointState, f'/robot_{k}/effort_command', efforts.append,
                                  STATE_QOS)
    probe.wait_for(lambda: probe.count_subscribers('/plan') >= 2, 60, 'the robots to subscribe')
    for n, (kind, cells) in enumerate(MALFORMED.items(), start=1):
        plan = CellPlan(status=CellPlan.STATUS_FOUND, scenario='open_room', joint_counts=[1, 1],
                        start=Pose2D(x=3.0, y=4.5), goal=Pose2D(x=7.0, y=4.5, theta=1.0),
                        cells=cells)
        pub.publish(plan)
        for proc in procs[1:]:
            probe.wait_for(lambda: proc.output().count('rejected') >= n, 60,
                           f'{proc.log_path.stem} to reject the plan with {kind}')
    # No effort was ever sent, so the lock-step simulation never stepped.
    probe.wait_for(lambda: 'waiting at t = 0.000 s' in procs[0].output(), 30,
                   'the simulator to wait for commands')
    assert efforts == []
    for proc in procs:
        assert proc.stop() == 0, proc.output()


def _state(stamp_sec, nan=False):
    odom = Odometry()
    odom.header.stamp.sec = stamp_sec
    odom.header.frame_id = 'map'
    odom.pose.pose.position.x, odom.pose.pose.position.y = 3.0, 4.5
    odom.pose.pose.orientation.w = 1.0
    js = JointState(name=['base_x', 'base_y', 'base_yaw', 'joint_1'],
                    position=[4.2, 4.5, math.pi, 0.0],
                    velocity=[float('nan') if nan else 0.0, 0.0, 0.0, 0.0])
    js.header.stamp.sec = stamp_sec
    return odom, js


def _lone_robot(ros_domain, tmp_path, *params):
    """The planner and robot_0 with ``params``, and a probe standing in for the
    simulator: (planner, robot, probe, odom publisher, joint-state publisher,
    the effort commands received)."""
    planner = ros_domain.start([executable('planner'), '--ros-args', '-p',
                                f'scenario:={SCENARIO}'], 'planner', tmp_path)
    robot = ros_domain.start([executable('robot'), '--ros-args', '-p', 'robot_id:=0', '-p',
                              f'scenario:={SCENARIO}', *params], 'robot', tmp_path)
    robot.wait_for_output('controller ready', timeout=120)
    probe = ros_domain.node()
    odom_pub = probe.create_publisher(Odometry, '/object/odom', STATE_QOS)
    js_pub = probe.create_publisher(JointState, '/robot_0/joint_states', STATE_QOS)
    efforts = []
    probe.create_subscription(JointState, '/robot_0/effort_command', efforts.append, STATE_QOS)
    probe.wait_for(lambda: probe.count_subscribers('/robot_0/joint_states') > 0, 30,
                   'the robot to subscribe')
    return planner, robot, probe, odom_pub, js_pub, efforts


def test_stale_or_nan_state_means_zero_effort(ros_domain, tmp_path):
    planner, robot, probe, odom_pub, js_pub, efforts = _lone_robot(
        ros_domain, tmp_path, '-p', 'state_timeout:=0.3')

    def send(stamp, nan=False):
        odom, js = _state(stamp, nan)
        odom_pub.publish(odom)
        js_pub.publish(js)

    send(1)
    probe.wait_for(lambda: efforts, 30, 'an effort command answering the state')
    assert efforts[0].header.stamp.sec == 1 and any(e != 0.0 for e in efforts[0].effort)
    # No new state: past the timeout the robot stops and says so.
    robot.wait_for_output('stopping (braking)', timeout=30)
    probe.wait_for(lambda: len(efforts) > 1, 30, 'the stop command')
    assert all(e == 0.0 for e in efforts[-1].effort)
    # A state with NaN: zero effort, with a warning.
    n = len(efforts)
    send(2, nan=True)
    probe.wait_for(lambda: any(m.header.stamp.sec == 2 for m in efforts[n:]), 30,
                   'the answer to the NaN state')
    answer = next(m for m in efforts[n:] if m.header.stamp.sec == 2)
    assert all(e == 0.0 for e in answer.effort)
    robot.wait_for_output('NaN', timeout=10)
    assert robot.stop() == 0 and planner.stop() == 0


def test_a_late_state_is_not_acted_on(ros_domain, tmp_path):
    """Under use_sim_time, a state older than max_state_age on /clock gets zero effort."""
    from rosgraph_msgs.msg import Clock
    planner, robot, probe, odom_pub, js_pub, efforts = _lone_robot(
        ros_domain, tmp_path, '-p', 'use_sim_time:=true')
    clock_pub = probe.create_publisher(Clock, '/clock', 10)
    probe.wait_for(lambda: probe.count_subscribers('/clock') > 0, 30, 'the robot on /clock')
    clock = Clock()
    clock.clock.sec = 5
    clock_pub.publish(clock)   # the simulator's time is 5 s ...
    odom, js = _state(1)       # ... and this state is of 1 s

    def send_and_check():  # resent until heard: the first may precede discovery
        clock_pub.publish(clock)
        odom_pub.publish(odom)
        js_pub.publish(js)
        return 'state 4000.0 ms old' in robot.output()
    probe.wait_for(send_and_check, 30, 'the robot to refuse the late state')
    probe.wait_for(lambda: efforts, 30, 'its answer')
    assert all(e == 0.0 for e in efforts[-1].effort)
    assert robot.stop() == 0 and planner.stop() == 0


def test_a_second_plan_changes_nothing_and_kills_nothing(ros_domain, tmp_path):
    """After the real plan: its copy with one region shifted by 1 m (a
    plausible forgery), the same as a later plan (plan_id 1), a malformed
    plan and the real plan again. The robot
    logs each, keeps its plan, and still answers states with effort."""
    planner, robot, probe, odom_pub, js_pub, efforts = _lone_robot(ros_domain, tmp_path)
    plans = []
    probe.create_subscription(CellPlan, '/plan', plans.append, PLAN_QOS)
    probe.wait_for(lambda: plans, 30, 'the real plan (latched)')
    real = plans[0]
    forged = CellPlan(status=real.status, scenario=real.scenario,
                      joint_counts=list(real.joint_counts), start=real.start, goal=real.goal,
                      start_joints=list(real.start_joints), cells=list(real.cells))
    shifted = Cell(theta=real.cells[0].theta, joints=list(real.cells[0].joints))
    for poly in real.cells[0].region:
        shifted.region.append(PolygonWithHoles(
            outer=Ring(x=[v + 1.0 for v in poly.outer.x], y=list(poly.outer.y)),
            holes=list(poly.holes)))
    forged.cells[0] = shifted
    # The same forgery as a later plan (a served goal's id): refused too, as
    # the robot's transport has not ended (at its goal, or held).
    later = CellPlan(plan_id=1, status=real.status, scenario=real.scenario,
                     joint_counts=list(real.joint_counts), start=real.start, goal=real.goal,
                     start_joints=list(real.start_joints), cells=list(forged.cells))
    malformed = CellPlan(status=CellPlan.STATUS_FOUND, scenario='open_room',
                         joint_counts=[1, 1], cells=MALFORMED['NaN'])
    pub = probe.create_publisher(CellPlan, '/plan', PLAN_QOS)
    probe.wait_for(lambda: pub.get_subscription_count() >= 2, 30, 'the robot to match /plan')
    for msg, answer in ((forged, 'a different plan 0 arrived while executing plan 0: ignored'),
                        (later, 'rejected plan 1: plan 0 has not reached its goal'),
                        (malformed, 'rejected malformed plan'),
                        (real, 'the same plan again')):
        pub.publish(msg)
        robot.wait_for_output(answer, timeout=30)
    assert robot.popen.poll() is None, robot.output()
    odom, js = _state(1)

    def send_and_check():  # resent until heard
        odom_pub.publish(odom)
        js_pub.publish(js)
        return bool(efforts)
    probe.wait_for(send_and_check, 30, 'an effort command after the second plans')
    assert any(e != 0.0 for e in efforts[0].effort)
    assert robot.stop() == 0 and planner.stop() == 0


def test_joint_states_are_read_by_name_and_refused_when_they_do_not_fit(ros_domain, tmp_path):
    planner, robot, probe, odom_pub, js_pub, efforts = _lone_robot(ros_domain, tmp_path)

    def send(stamp, js):
        odom, _ = _state(stamp)
        js.header.stamp.sec = stamp
        odom_pub.publish(odom)
        js_pub.publish(js)

    def answer(stamp):
        return next((m for m in efforts if m.header.stamp.sec == stamp), None)

    # The same state with its joints permuted: read by name, answered in order.
    _, js = _state(1)
    order = [3, 0, 2, 1]
    permuted = JointState(name=[js.name[i] for i in order],
                          position=[js.position[i] for i in order],
                          velocity=[js.velocity[i] for i in order])
    probe.wait_for(lambda: (send(1, permuted), answer(1))[-1] is not None, 30,
                   'the answer to the permuted state')
    assert list(answer(1).name) == ['base_x', 'base_y', 'base_yaw', 'joint_1']
    assert any(e != 0.0 for e in answer(1).effort)
    assert 'refused a joint state' not in robot.output()
    # Arrays of the wrong length, or a joint that is not this robot's: refused.
    short = JointState(name=list(js.name), position=list(js.position)[:3],
                       velocity=list(js.velocity))
    foreign = JointState(name=['base_x', 'base_y', 'base_yaw', 'joint_9'],
                         position=list(js.position), velocity=list(js.velocity))
    for stamp, bad, words in ((2, short, '3 positions and 4 velocities for 4 joints'),
                              (3, foreign, "are not this robot's")):
        # Resent until its warning shows (the warnings are throttled to one every 2 s).
        probe.wait_for(lambda: (send(stamp, bad), words in robot.output())[-1], 30,
                       f'the warning "{words}"')
        assert answer(stamp) is None
    # Then no state at all: it brakes as for a stale state.
    robot.wait_for_output('stopping (braking)', timeout=30)
    assert robot.stop() == 0 and planner.stop() == 0
