"""The sim node over DDS: lock-step stepping is exactly reproducible, stale
commands in real-time mode brake the drives, collisions are reported."""
import math

from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray

from ros_harness import executable
from scenario_fixtures import SCENARIOS
from transport_common.ros.qos import PLAN_QOS, STATE_QOS
from transport_msgs.msg import SafetyStatus


class Driver:
    """The test's stand-in for the robots' effort commands: answers every
    published state with a fixed effort per robot, stamped with that state."""

    def __init__(self, probe, n_robots, efforts):
        self.probe = probe
        self.efforts = efforts
        self.odom, self.safety, self.clock = [], [], []
        self.pubs = [probe.create_publisher(JointState, f'/robot_{k}/effort_command', STATE_QOS)
                     for k in range(n_robots)]
        self.answered = set()
        for k in range(n_robots):
            probe.create_subscription(JointState, f'/robot_{k}/joint_states',
                                      lambda m, k=k: self._answer(k, m), STATE_QOS)
        probe.create_subscription(Odometry, '/object/odom', self.odom.append, STATE_QOS)
        probe.create_subscription(SafetyStatus, '/safety', self.safety.append, STATE_QOS)
        probe.create_subscription(Clock, '/clock', self.clock.append, 10)

    def _answer(self, k, state):
        key = (k, state.header.stamp.sec, state.header.stamp.nanosec)
        if self.efforts is None or key in self.answered:
            return
        self.answered.add(key)
        cmd = JointState(name=list(state.name), effort=list(self.efforts[k]))
        cmd.header.stamp = state.header.stamp
        self.pubs[k].publish(cmd)


def _odom_time(m):
    return m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec


def _run_lockstep(ros_domain, tmp_path, tag, efforts, until):
    sim = ros_domain.start([executable('sim'), '--ros-args', '-p',
                            f'scenario:={SCENARIOS / "open_room.yaml"}', '-p', 'mode:=lockstep'],
                           f'sim_{tag}', tmp_path)
    probe = ros_domain.node(f'driver_{tag}')
    driver = Driver(probe, 2, efforts)
    probe.wait_for(lambda: driver.odom and _odom_time(driver.odom[-1]) >= until, 60,
                   f'lock-step simulation to reach t = {until} s')
    assert sim.stop() == 0, sim.output()
    # Keep one sample per time stamp (the heartbeat may repeat a state).
    by_time = {}
    for m in driver.odom:
        by_time.setdefault(_odom_time(m), (m.pose.pose.position.x, m.pose.pose.position.y,
                                           m.pose.pose.orientation.z))
    return by_time, driver


def test_lockstep_runs_are_identical(ros_domain, tmp_path):
    efforts = [[8.0, 3.0, 0.5, 0.1], [8.0, 3.0, -0.5, 0.0]]
    a, driver = _run_lockstep(ros_domain, tmp_path, 'a', efforts, until=0.5)
    b, _ = _run_lockstep(ros_domain, tmp_path, 'b', efforts, until=0.5)
    common = sorted(set(a) & set(b))
    assert len(common) >= 45  # every 10 ms (the default period) for 0.5 s
    assert [a[t] for t in common] == [b[t] for t in common]
    assert a[common[-1]][0] > a[common[0]][0] + 1e-3  # it did move under the efforts
    # State first, then the clock: the last clock tick is not ahead of the last state.
    assert driver.clock and driver.clock[-1].clock.sec * 1.0 <= max(common) + 1e-9


def test_realtime_starts_when_every_robot_answered_and_brakes_without_commands(
        ros_domain, tmp_path):
    sim = ros_domain.start([executable('sim'), '--ros-args', '-p', 'scenario:=open_room', '-p',
                            'mode:=realtime'], 'sim', tmp_path)
    probe = ros_domain.node()
    driver = Driver(probe, 2, None)
    # Nobody answers: the world waits at t = 0 (re-publishing it) instead of running.
    sim.wait_for_output('realtime: waiting at t = 0.000 s for the effort command of robot_0, '
                        'robot_1', timeout=60)
    assert all(_odom_time(m) == 0.0 for m in driver.odom)
    # An answer from each robot to the state of t = 0 (resent until heard), then silence.
    def answer_first_state():
        for pub in driver.pubs:
            pub.publish(JointState(name=['base_x', 'base_y', 'base_yaw', 'joint_1'],
                                   effort=[0.0] * 4))
        return 'running in real time' in sim.output()
    probe.wait_for(answer_first_state, 60, 'the simulator to start running')
    probe.wait_for(lambda: driver.odom and _odom_time(driver.odom[-1]) > 0.5, 60,
                   'real-time simulation to run 0.5 s')
    sim.wait_for_output('stale or missing effort command', timeout=10)
    first, last = driver.odom[0].pose.pose.position, driver.odom[-1].pose.pose.position
    assert math.hypot(last.x - first.x, last.y - first.y) < 1e-9   # braked at rest: still
    assert sim.stop() == 0


def test_team_pushed_into_a_wall_is_reported(ros_domain, tmp_path):
    # Both bases pushed towards -y: in open_room the team starts 4.5 m above the wall y = 0.
    _, driver = _run_lockstep(ros_domain, tmp_path, 'wall',
                              [[0.0, -400.0, 0.0, 0.0], [0.0, -400.0, 0.0, 0.0]], until=2.5)
    hits = [s for s in driver.safety if s.collision_count > 0]
    assert hits, 'no collision reported'
    bodies = {(c.body1, c.body2) for s in hits for c in s.contacts}
    assert any('wall' in pair for pair in bodies), bodies


def test_recording_holds_every_topic_and_replays(ros_domain, tmp_path):
    from mcap_ros2.reader import read_ros2_messages
    path = tmp_path / 'run.mcap'
    sim = ros_domain.start([executable('sim'), '--ros-args', '-p', 'scenario:=open_room', '-p',
                            f'record:={path}'], 'sim', tmp_path)
    probe = ros_domain.node()
    driver = Driver(probe, 2, [[1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    footprints, walls = [], []
    probe.create_subscription(MarkerArray, '/footprint', footprints.append, STATE_QOS)
    probe.create_subscription(MarkerArray, '/workspace_markers', walls.append, PLAN_QOS)
    probe.wait_for(lambda: driver.odom and _odom_time(driver.odom[-1]) >= 0.2 and walls, 60,
                   'the simulation to reach 0.2 s')
    assert sim.stop() == 0, sim.output()
    # RViz's view: open_room has one obstacle; 2 robots of a base and 2 links, and the object.
    assert len(walls[0].markers) == 2 and {m.ns for m in walls[0].markers} == {'workspace'}
    assert footprints and all(len(f.markers) == 7 for f in footprints)
    assert path.exists() and not path.with_name('run.mcap.part').exists()
    topics, odom = set(), []
    for m in read_ros2_messages(str(path)):
        topics.add(m.channel.topic)
        if m.channel.topic == '/object/odom':
            odom.append(m.ros_msg)
    assert {'/object/odom', '/clock', '/safety', '/robot_0/joint_states',
            '/robot_1/grasp_wrench', '/robot_0/effort_command'} <= topics
    assert len(odom) >= 40
    assert odom[-1].pose.pose.position.x > odom[0].pose.pose.position.x  # pushed along +x


def test_a_rogue_effort_is_clipped_to_the_effort_limit(ros_domain, tmp_path):
    """1e6 N on both bases for 0.1 s: clipped to 1000 N (effort_limit), the
    team moves at most 1000 N x 0.1 s / its mass, and the simulator says so."""
    rogue = [[1e6, 0.0, 0.0, 0.0], [1e6, 0.0, 0.0, 0.0]]
    by_time, driver = _run_lockstep(ros_domain, tmp_path, 'rogue', rogue, until=0.1)
    t = sorted(by_time)
    moved, elapsed = by_time[t[-1]][0] - by_time[t[0]][0], t[-1] - t[0]
    team_mass = 44.0   # kg: object 1, two bases 20, links 0.5 and 1
    # At most 2 x 1000 N on the team (1e6 N would have moved it tens of metres).
    assert 0.0 < moved < 1.2 * 0.5 * 2000.0 / team_mass * elapsed ** 2
    assert 'beyond effort_limit 1000: clipped' in (tmp_path / 'sim_rogue.log').read_text()


def test_end_after_result_ends_the_simulator_at_the_goal_and_on_a_plan_not_found(
        ros_domain, tmp_path):
    """What ``ros2 launch ... end_after_result:=true`` relies on: the real
    nodes transport open_room and the simulator exits 0 by itself, its
    recording finished; on an infeasible plan it exits at once, with 3 (as
    ./transport run says it)."""
    from transport_common.system import system_nodes
    runs = {'open_room': ('the object rests at the goal', 0),
            'doorway_infeasible': ('the plan is not found (status 1', 3)}
    for name, (result, code) in runs.items():
        scenario = SCENARIOS / f'{name}.yaml'
        record = tmp_path / f'{name}.mcap'
        specs = system_nodes(str(scenario), 2, record=str(record),
                             sim_parameters={'end_after_result': True})
        procs = [ros_domain.start([executable(s.executable), *s.ros_arguments()],
                                  f'{name}_{s.label}', tmp_path) for s in specs]
        sim = procs[1]
        assert sim.wait(timeout=300) == code, sim.output()
        assert f'result: {result}' in sim.output() and record.exists()
        for proc in procs:
            proc.stop()
