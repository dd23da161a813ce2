"""A second publisher on a topic that must have one (transport_common/
sources.py): alone, from sequence numbers; over DDS, a robot braking on a
second /object/odom publisher and the simulator braking a robot whose
command topic has two, each naming the nodes."""
import math
import re

from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from ros_harness import executable
from scenario_fixtures import SCENARIOS
from transport_common.ros.qos import STATE_QOS
from transport_common.sources import WINDOW, SourceWatch

SCENARIO = str(SCENARIOS / 'open_room.yaml')


def test_one_publisher_is_no_alarm_two_at_once_are_and_a_restart_for_a_while():
    one = SourceWatch()
    assert not any(one.sample(n, 0.01 * n) for n in range(1, 200))
    two = SourceWatch()
    alarms = [two.sample(n, 0.01 * i) for i, n in enumerate([500, 1, 501, 2, 502, 3])]
    assert alarms[0] is False and all(alarms[1:])      # from the first forged sample on
    assert two.alarm(0.05 + WINDOW * 0.5) and not two.alarm(0.05 + WINDOW + 0.01)
    restarted = SourceWatch()
    for n in range(1, 50):
        restarted.sample(n, 0.01 * n)
    after = [restarted.sample(n, 1.0 + 0.01 * n) for n in range(1, 200)]
    assert all(after[:int(WINDOW / 0.01)]) and not any(after[int(WINDOW / 0.01) + 1:])
    assert not SourceWatch().sample(None, 0.0)   # a middleware without numbers: no alarm


def test_a_second_odometry_publisher_makes_the_robot_brake_naming_it(ros_domain, tmp_path):
    planner = ros_domain.start([executable('planner'), '--ros-args', '-p',
                                f'scenario:={SCENARIO}'], 'planner', tmp_path)
    robot = ros_domain.start([executable('robot'), '--ros-args', '-p', 'robot_id:=0', '-p',
                              f'scenario:={SCENARIO}'], 'robot', tmp_path)
    robot.wait_for_output('controller ready', timeout=120)
    probe = ros_domain.node('stand_in_sim')
    intruder = ros_domain.node('intruder')
    odom_pubs = [probe.create_publisher(Odometry, '/object/odom', STATE_QOS),
                 intruder.create_publisher(Odometry, '/object/odom', STATE_QOS)]
    js_pub = probe.create_publisher(JointState, '/robot_0/joint_states', STATE_QOS)
    efforts = []
    probe.create_subscription(JointState, '/robot_0/effort_command', efforts.append, STATE_QOS)
    probe.wait_for(lambda: probe.count_subscribers('/object/odom') > 0, 30, 'the robot')

    def publish(stamp_ms):
        odom = Odometry()
        odom.header.stamp.nanosec = stamp_ms * 1_000_000
        odom.pose.pose.position.x, odom.pose.pose.position.y = 3.0, 4.5
        odom.pose.pose.orientation.w = 1.0
        for pub in odom_pubs:          # both publish: the robot hears two sources
            pub.publish(odom)
        js = JointState(name=['base_x', 'base_y', 'base_yaw', 'joint_1'],
                        position=[4.2, 4.5, math.pi, 0.0], velocity=[0.0] * 4)
        js.header.stamp = odom.header.stamp
        js_pub.publish(js)
        return 'more than one publisher (/intruder, /stand_in_sim)' in robot.output()
    stamp = [0]

    def step():
        stamp[0] += 10
        probe.executor_.spin_once(timeout_sec=0.01)
        return publish(stamp[0])
    probe.wait_for(step, 30, 'the alarm')
    assert '/object/odom has more than one publisher (/intruder, /stand_in_sim): braking' \
        in robot.output()
    assert robot.popen.poll() is None
    assert robot.stop() == 0 and planner.stop() == 0


def test_a_second_command_publisher_makes_the_simulator_brake_that_robot(ros_domain, tmp_path):
    sim = ros_domain.start([executable('sim'), '--ros-args', '-p', f'scenario:={SCENARIO}',
                            '-p', 'mode:=realtime'], 'sim', tmp_path)
    sim.wait_for_output('realtime mode', timeout=60)
    first, second = ros_domain.node('robot_stand_in'), ros_domain.node('intruder')
    pubs = [n.create_publisher(JointState, f'/robot_{k}/effort_command', STATE_QOS)
            for n in (first, second) for k in (0, 1)]
    first.wait_for(lambda: first.count_subscribers('/robot_0/effort_command') > 0, 30, 'sim')
    names = ['base_x', 'base_y', 'base_yaw', 'joint_1']

    def send():
        for pub in pubs:   # robot_1's topic too, from both: stamp 0 answers the first state
            pub.publish(JointState(name=names, effort=[0.0] * 4))
        first.executor_.spin_once(timeout_sec=0.01)
        return 'more than one publisher (/intruder, /robot_stand_in)' in sim.output()
    first.wait_for(send, 30, 'the alarm naming both nodes')
    # Both robots' topics have the two publishers: whichever the simulator's
    # watch flags first is named (under load, robot_1's at times).
    assert re.search(r"/robot_[01]/effort_command has more than one publisher "
                     r"\(/intruder, /robot_stand_in\): every robot's drives brake", sim.output())
    assert sim.stop() == 0
