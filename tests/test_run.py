"""The whole system end to end, as real processes in isolated domains:
``./transport run`` transports the object in lock-step mode and repeats
exactly; nodes started in any order (a robot after the plan was published,
the planner last) behave the same; robots listen only to their inputs and
send robots x (cells - 1) ready messages; an infeasible scenario exits 3 with
nothing moving; invalid input exits 2 with nothing written."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from scenario_fixtures import REPO, SCENARIOS, TWO_CELLS, TWO_CELLS_FLAGS
from system_harness import System
from transport_common.plan import read_plan
from transport_common.system import system_nodes
from transport_system.recording import RecordingError, read_recording

SCENARIO = SCENARIOS / 'open_room.yaml'
METRIC_FIELDS = {'reached_goal': bool, 'position_error': float, 'orientation_error': float,
                 'collisions': int, 'invariance_violations': int, 'ready_messages': int,
                 'robots': int, 'cells': int, 'sim_time': float, 'wall_time': float,
                 'planner_seconds': float, 'max_grasp_violation': float,
                 'max_internal_force': float, 'control_rate': float, 'state_age': dict,
                 'narrowest_way': dict, 'thin_ways': list}
PLOTS = ('path.png', 'object.png', 'joints.png', 'forces.png')


def _run(out, scenario=SCENARIO, *extra, timeout=600, video=False):
    """``./transport run``; without ``video``, with ``--no-video`` (only the
    first run's video is looked at: rendering one takes as long as the run)."""
    cmd = [sys.executable, '-m', 'transport_system.run', str(scenario), '--out', str(out),
           *extra, *(() if video else ('--no-video',))]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                          env=dict(os.environ, PYTHONUNBUFFERED='1'))


def _deterministic(metrics: dict) -> dict:
    return {k: v for k, v in metrics.items() if k not in ('wall_time', 'planner_seconds')}


def _measured(metrics: dict) -> dict:
    """What a run's recording says, without how the runner saw it end (a test
    harness that is not ./transport run has no outcome)."""
    return {k: v for k, v in _deterministic(metrics).items()
            if k not in ('outcome', 'outcome_detail')}


@pytest.fixture(scope='module')
def first_run(tmp_path_factory):
    out = tmp_path_factory.mktemp('run') / 'a'
    proc = _run(out, SCENARIO, *TWO_CELLS_FLAGS, video=True)
    return out, proc


def test_run_transports_to_the_goal_safely(first_run):
    out, proc = first_run
    assert proc.returncode == 0, proc.stderr[-3000:]
    metrics = json.loads((out / 'metrics.json').read_text())
    for name, kind in METRIC_FIELDS.items():
        assert isinstance(metrics[name], kind), (name, metrics[name])
    assert metrics['reached_goal'] and metrics['collisions'] == 0
    assert metrics['invariance_violations'] == 0
    assert metrics['outcome'] == 'goal' and metrics['outcome_detail'] == ''
    assert (out / '.coop_transport_run').exists()   # a later run may replace it
    assert metrics['position_error'] <= 0.01 and metrics['orientation_error'] <= 0.01
    assert metrics['robots'] == 2 and metrics['cells'] >= 2
    # Lean communication: one announcement per robot per transition, on the wire.
    assert metrics['ready_messages'] == metrics['robots'] * (metrics['cells'] - 1)
    plan = read_plan(out / 'plan.json')
    assert plan.status == 'found' and len(plan.cells) == metrics['cells']
    for name in PLOTS:
        assert (out / name).stat().st_size > 10_000, name
    assert (out / 'run.mcap').stat().st_size > 0 and not list(out.glob('*.part'))
    _assert_playable_video(out / 'run.mp4', metrics['sim_time'])
    assert metrics['control_rate'] == pytest.approx(100.0, rel=0.01)   # lock-step, 100 Hz
    assert metrics['state_age'] == {'median': 0.0, 'p99': 0.0, 'max': 0.0}
    assert 'cell 2/2' in proc.stderr  # progress was shown
    assert 'reached the goal' in proc.stderr
    assert 'result: the object rests at the goal at t = ' in \
        (out / 'logs' / 'sim.log').read_text()   # the result in the logs, once
    # A normal run warns of nothing: a ROS user reads a WARN as something wrong.
    for log in (out / 'logs').glob('*.log'):
        wrong = [ln for ln in log.read_text().splitlines() if '[WARN]' in ln or '[ERROR]' in ln]
        assert wrong == [], (log.name, wrong[:3])


def _assert_playable_video(path, sim_time: float) -> None:
    """Read the video back: 800 x 600 frames, one per speedup / FPS s of the
    run (a run under 30 s in real time: the video lasts as long as the run)."""
    import imageio_ffmpeg

    from transport_system.video import FPS, SIZE, speedup_for
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    frames = sum(1 for _ in reader)
    assert tuple(meta['size']) == (int(SIZE[0] * 100), int(SIZE[1] * 100))
    assert meta['fps'] == pytest.approx(FPS)
    assert frames == pytest.approx(sim_time * FPS / speedup_for(sim_time), abs=2)
    if sim_time <= 30.0:   # as long as the run
        assert frames / FPS == pytest.approx(sim_time, abs=2 / FPS)   # two frames


def test_a_recording_cut_short_is_a_recording_error(first_run, tmp_path):
    out, _ = first_run
    data = (out / 'run.mcap').read_bytes()
    n_robots = json.loads((out / 'metrics.json').read_text())['robots']
    for name, content in (('cut.mcap', data[: len(data) // 2]), ('text.mcap', b'not mcap')):
        (tmp_path / name).write_bytes(content)
        with pytest.raises(RecordingError, match=f'{name}: unreadable recording'):
            read_recording(tmp_path / name, n_robots)


def test_a_topic_of_another_type_is_a_recording_error(tmp_path):
    # The effort commands' stamps are read from their bytes as a JointState
    # header's: a recording whose command topic holds another type is refused
    # by name, never read as stamps.
    from nav_msgs.msg import Odometry

    from transport_common.ros.recorder import McapRecorder
    path = tmp_path / 'foreign.mcap'
    recorder = McapRecorder(path)
    recorder.write('/robot_0/effort_command', Odometry(), 1_000_000)
    recorder.close()
    with pytest.raises(RecordingError, match='topic /robot_0/effort_command holds '
                       'nav_msgs/msg/Odometry, not sensor_msgs/msg/JointState'):
        read_recording(path, 1)


def test_the_recording_is_read_as_the_messages_decoded_in_log_order(first_run):
    # read_recording takes the file's order and reads the effort commands'
    # header stamps without decoding the rest: the same as decoding every
    # message in log-time order.
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    from transport_common.ros.interfaces import EFFORT_COMMAND, robot_topics
    out, _ = first_run
    n_robots = json.loads((out / 'metrics.json').read_text())['robots']
    rec = read_recording(out / 'run.mcap', n_robots)
    own = robot_topics(n_robots)
    commands = {t: [] for t, (_, name) in own.items() if name == EFFORT_COMMAND}
    with open(out / 'run.mcap', 'rb') as stream:
        for _, channel, message in make_reader(stream).iter_messages(topics=list(commands)):
            stamp = deserialize_message(message.data, JointState).header.stamp
            commands[channel.topic].append((message.log_time * 1e-9,
                                            (stamp.sec * 1_000_000_000 + stamp.nanosec) * 1e-9))
    assert sum(len(c) for c in commands.values()) > 0
    for topic, decoded in commands.items():
        assert np.array_equal(rec.commands[own[topic][0]], np.array(decoded).reshape(-1, 2))
    assert list(rec.t) == sorted(rec.t) and [r.stamp for r in rec.ready] == sorted(
        r.stamp for r in rec.ready)


@pytest.mark.parametrize('order', [
    ('planner', 'wait_plan', 'sim', 'robot_0', 'robot_1'),   # robots join after the plan
    ('robot_1', 'robot_0', 'sim', 'planner'),                # the planner last
], ids=['robots-after-plan', 'planner-last'])
def test_any_start_order_gives_the_same_run(first_run, ros_domain, tmp_path, order):
    """Lock-step runs repeat exactly: the same nodes started in another
    order measure exactly what the first run measured."""
    out, _ = first_run
    expected = json.loads((out / 'metrics.json').read_text())
    system = System(ros_domain, tmp_path, SCENARIO, planner_parameters=TWO_CELLS)
    system.start_in_order(order)
    system.sim_time_at_least(expected['sim_time'] + 0.01)
    # The graph, while it runs, exactly as docs/ros-interface.md says (ros2 node info):
    # each robot listens to the plan, the object's state, its own joint states
    # and /ready, and (use_sim_time) /clock; it says only its command and
    # /ready, besides ROS's own /rosout and /parameter_events.
    monitor = system.monitor
    for k in range(2):
        subs = {name for name, _ in monitor.get_subscriber_names_and_types_by_node(
            'robot', f'/robot_{k}')}
        assert subs == {'/plan', '/object/odom', f'/robot_{k}/joint_states', '/ready',
                        '/clock'}, subs
        pubs = {name for name, _ in monitor.get_publisher_names_and_types_by_node(
            'robot', f'/robot_{k}')}
        assert pubs == {f'/robot_{k}/effort_command', '/ready', '/rosout',
                        '/parameter_events'}, pubs
    system.stop_all()
    assert _measured(system.metrics().deterministic()) == _measured(expected)


def test_infeasible_scenario_exits_3_and_nothing_moves(tmp_path):
    out = tmp_path / 'infeasible'
    proc = _run(out, SCENARIOS / 'corridor_infeasible.yaml')
    assert proc.returncode == 3, proc.stderr[-3000:]
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['plan_status'] == 'infeasible' and metrics['cells'] == 0
    assert not metrics['reached_goal'] and metrics['ready_messages'] == 0
    assert read_plan(out / 'plan.json').status == 'infeasible'
    rec = read_recording(out / 'run.mcap', metrics['robots'])
    assert rec.t[-1] >= 0.5  # the simulation ran while the robots held still
    assert np.abs(rec.pose - rec.pose[0]).max() < 1e-6
    for joints in rec.joints:
        assert np.abs(joints - joints[0]).max() < 1e-6
    # The result in the logs, from the node that knows it (without end_after_result).
    assert 'result: the plan is not found (status 1' in (out / 'logs' / 'sim.log').read_text()
    for k in range(metrics['robots']):
        assert 'holding still' in (out / 'logs' / f'robot_{k}.log').read_text()


@pytest.mark.parametrize('args, message', [
    (['--mode', 'fast'], "invalid choice: 'fast'"),
    (['--time-limit', '-1'], '--time-limit: must be in'),
    (['--planner-time-limit', '-1'], 'parameter time_limit'),
    (['--max-slices', '3'], 'parameter max_slices'),
    (['--min-region-width', '-0.1'], 'parameter min_region_width'),
    (['--robot-param', 'damping=-1'], 'parameter damping'),
    (['--robot-param', 'robot_id=3'], '--robot-param'),
    (['--robot-param', 'nonsense'], 'expected NAME=VALUE'),
    (['--control-period', '0.5'], '--control-period'),
])
def test_bad_flags_exit_2_and_write_nothing(tmp_path, args, message):
    out = tmp_path / 'never'
    proc = _run(out, SCENARIO, *args)
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert 'Traceback' not in proc.stderr and not out.exists()


def test_invalid_scenario_exits_2_naming_file_field_and_value(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(SCENARIO.read_text().replace('mass: 1.0', 'mass: -1.0', 1))
    out = tmp_path / 'never'
    proc = _run(out, bad)
    assert proc.returncode == 2, proc.stderr
    line, = proc.stderr.strip().splitlines()
    assert str(bad) in line and 'object.mass' in line and '-1.0' in line, line
    assert not out.exists()


def test_ros_arguments_match_what_launch_passes():
    """The run and the launch file share system_nodes; the run's command line
    gives each node the name, namespace and parameters launch_ros would."""
    specs = system_nodes('/s.yaml', 2, mode='realtime', record='/r.mcap')
    assert [s.label for s in specs] == ['planner', 'sim', 'robot_0', 'robot_1']
    robot = specs[2].ros_arguments()
    assert robot[:5] == ['--ros-args', '-r', '__node:=robot', '-r', '__ns:=/robot_0']
    assert {'scenario:=/s.yaml', 'robot_id:=0', 'use_sim_time:=true'} <= set(robot[6::2])
    sim = specs[1].ros_arguments()
    assert {'mode:=realtime', 'record:=/r.mcap', 'use_sim_time:=false'} <= set(sim[4::2])
    # In real time each robot computes its commands for the instant the simulator applies them.
    assert specs[2].parameters['command_lead'] == 0.04
    delayed = system_nodes('/s.yaml', 2, mode='realtime', sim_parameters={'command_delay': 0.02})
    assert delayed[3].parameters['command_lead'] == 0.02
    assert 'command_lead' not in system_nodes('/s.yaml', 2)[2].parameters   # lock-step: none


def test_node_parameters_are_checked_before_any_node_starts():
    """What the launch file checks first (a node refusing mode:=bogus used to
    leave a launch that exited 0 after the others stopped)."""
    from transport_common.parameters import ParameterError
    from transport_common.system import check_node_parameters
    check_node_parameters(system_nodes(str(SCENARIO), 2, sim_parameters={
        'end_after_result': True}))
    with pytest.raises(ParameterError, match="sim: parameter mode: 'bogus' is not one of"):
        check_node_parameters(system_nodes(str(SCENARIO), 2, mode='bogus'))
    with pytest.raises(ParameterError, match="robot_0: unknown parameter 'gain'"):
        check_node_parameters(system_nodes(str(SCENARIO), 2, robot_parameters={'gain': 1}))


def test_planner_flags_pass_through_to_the_planner_node():
    from transport_common.parameters import node_schema
    from transport_common.system import system_nodes
    from transport_system.run import _parser, planner_parameters
    specs = node_schema('planner')
    args = _parser(specs).parse_args(['s.yaml', '--out', 'o', '--min-region-width', '0.2',
                                      '--max-slices', '500', '--safety-margin', '0.05'])
    params = planner_parameters(args, specs)
    assert params['min_region_width'] == 0.2 and params['max_slices'] == 500
    assert params['safety_margin'] == 0.05
    assert params['time_limit'] == specs['time_limit'].default == 0.0   # work limits decide
    planner = system_nodes('s.yaml', 2, planner_parameters=params)[0]
    ros_args = planner.ros_arguments()
    for text in ('min_region_width:=0.2', 'max_slices:=500', 'safety_margin:=0.05',
                 'time_limit:=0.0'):
        assert text in ros_args


def test_robot_and_sim_flags_pass_through_to_every_robot_and_the_simulator():
    from transport_common.parameters import node_schema
    from transport_common.system import system_nodes
    from transport_system.run import _parser, robot_parameters, sim_parameters
    args = _parser(node_schema('planner')).parse_args(
        ['s.yaml', '--out', 'o', '--robot-param', 'damping=0.5', '--robot-param',
         'governor_max_speed=2', '--control-period', '0.005'])
    robots, sim = robot_parameters(args), sim_parameters(args)
    assert robots == {'damping': 0.5, 'governor_max_speed': 2.0} and sim == {
        'control_period': 0.005}
    specs = system_nodes('s.yaml', 2, robot_parameters=robots, sim_parameters=sim)
    for spec in specs[2:]:
        assert {'damping:=0.5', 'governor_max_speed:=2.0'} <= set(spec.ros_arguments())
    assert 'control_period:=0.005' in specs[1].ros_arguments()


def _aligned_pillar(tmp_path):
    """open_room's team with a pillar exactly between start and goal, all on
    one line: the straight line in the disk runs through the hole's puncture."""
    import yaml
    data = yaml.safe_load((SCENARIOS / 'open_room.yaml').read_text())
    data['name'] = 'aligned_pillar'
    data['workspace']['obstacles'] = [[[4.6, 3.6], [5.4, 3.6], [5.4, 4.4], [4.6, 4.4]]]
    data['start']['object'] = [2.0, 4.0, 0.0]
    data['goal']['object'] = [8.0, 4.0, 0.0]
    path = tmp_path / 'aligned_pillar.yaml'
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_a_pillar_exactly_between_start_and_goal_is_passed_over_dds(tmp_path):
    """The route around the puncture (docs/method.md, "Holes"): the whole
    system goes round the pillar instead of stalling in front of it.

    With a stall timeout of 1 s: simulated time stands still until the
    robots have prepared the plan (a large floor: tens of CPU seconds each);
    a timeout of 1 s once ended a run "stuck at None s" before the
    simulation began, and it is ten times longer until simulated time first
    moves."""
    out = tmp_path / 'run'
    proc = _run(out, _aligned_pillar(tmp_path), '--no-progress-time', '10',
                '--stall-timeout', '1')
    assert proc.returncode == 0, proc.stderr
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['outcome'] == 'goal' and metrics['reached_goal']
    assert metrics['collisions'] == 0 and metrics['invariance_violations'] == 0
    assert metrics['sim_time'] < 30.0
    assert not (out / 'run.mp4').exists() and (out / 'path.png').exists()   # --no-video


def test_a_run_without_progress_ends_stalled_and_says_where(tmp_path):
    """A governor slowed to 1 mm/s makes no 1 cm of progress in 5 s."""
    out = tmp_path / 'run'
    proc = _run(out, SCENARIO, *TWO_CELLS_FLAGS, '--no-progress-time', '5',
                '--robot-param', 'governor_max_speed=0.001')
    assert proc.returncode == 1, proc.stderr
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['outcome'] == 'stalled' and not metrics['reached_goal']
    assert 'no progress for 5.0 s of simulated time in cell ' in metrics['outcome_detail']
    # Where: the distance to the cell's target, the goal or the next transition
    # point (the team may wait in an early cell for room to switch).
    assert re.search(r'[0-9.]+ m from (the goal|the transition point to cell [0-9]+)',
                     metrics['outcome_detail'])
    assert metrics['sim_time'] < 30.0          # well before the 120 s limit
    assert metrics['collisions'] == 0 and metrics['invariance_violations'] == 0
    assert 'stalled: no progress' in proc.stderr


def test_progress_watch_resets_on_transitions_and_on_coming_closer():
    from transport_common.progress import ProgressWatch
    from transport_common.scenario import load_scenario
    from transport_planner.decomposition import PlannerConfig, plan_scenario
    scenario = load_scenario(SCENARIO)
    plan = plan_scenario(scenario, PlannerConfig()).plan
    watch = ProgressWatch(plan, scenario.start_object, scenario.goal_object, window=1.0)
    far = (0.0, 0.0)
    assert watch.update(0.0, 0, far) is None
    assert watch.update(0.9, 0, far) is None
    assert 'no progress for 1.0 s' in watch.update(1.0, 0, far)
    closer = (watch.targets[0][0] - 1.0, watch.targets[0][1])
    assert watch.update(1.5, 0, closer) is None          # came closer: reset
    assert watch.update(2.4, 0, closer) is None
    if len(plan.cells) > 1:
        assert watch.update(2.6, 1, closer) is None      # a transition: reset


def test_the_recording_holds_every_topic_the_shipped_layout_and_rviz_config_show(first_run):
    """Opening run.mcap with config/foxglove_layout.json (or the RViz config)
    shows the walls, the plan's cells and the footprint, not an empty scene."""
    import re

    from mcap.reader import make_reader
    out, _ = first_run
    layout = json.loads((REPO / 'config' / 'foxglove_layout.json').read_text())
    shown = set()
    for config in layout['configById'].values():
        shown |= set(config.get('topics', {}))
        paths = [p['value'] for p in config.get('paths', [])] + \
            ([config['topicPath']] if 'topicPath' in config else [])
        shown |= {re.match(r'(/[\w/]+?)(\.|$)', p).group(1) for p in paths}
    rviz = (REPO / 'config' / 'transport.rviz').read_text()
    shown |= set(re.findall(r'Value: (/[\w/]+)', rviz))
    assert {'/workspace_markers', '/plan_markers', '/footprint'} <= shown
    with open(out / 'run.mcap', 'rb') as stream:
        summary = make_reader(stream).get_summary()
        counts = summary.statistics.channel_message_counts
        recorded = {c.topic for i, c in summary.channels.items() if counts.get(i, 0) > 0}
    shown = {t for t in shown if not re.match(r'/robot_[2-9]', t)}   # a two-robot run
    assert shown <= recorded, shown - recorded
