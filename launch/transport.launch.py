"""Start the whole system on a ROS 2 machine:

    ros2 launch coop_transport transport.launch.py scenario:=warehouse [mode:=realtime]
        [record:=/tmp/run.mcap] [rviz:=true] [end_after_result:=true] [serve:=true]
        [map_topic:=/map] [key_file:=/path/run.key]

The nodes and their parameters come from transport_common.system, the same
source ``./transport run`` uses, so the two start the same system: the
planner, the simulator and one ``robot`` node per scenario robot in namespace
``robot_<i>``, every node but the simulator on the simulator clock.

The launch runs until Ctrl-C (the object at rest at the goal is held there);
with ``end_after_result:=true`` the simulator ends at the first result (the
goal, or a plan that is not found) and the launch with it: exit status 0 at
the goal, 1 on a plan not found (the simulator exits 3 or 4 there).
Every parameter is checked before any node starts (a refused one: exit
status 1, nothing started); a node that exits with an error ends the launch
with exit status 1. With ``serve:=true`` the planner serves goals on the
action ``/transport_object`` after the scenario's own (docs/usage.md, "Goals as
actions"), as ``./transport serve`` does; end_after_result cannot be combined
with it. The planner and the robots authenticate /plan and /ready with a key
(docs/robustness.md, "Authentication"): ``key_file:=`` names one (to start
further nodes with the same key), none given makes a new one for the
launch in a private temporary directory, ``key_file:=none`` runs
unauthenticated (each node says so).
"""
from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    LogInfo,
    OpaqueFunction,
    RegisterEventHandler,
)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from transport_common.parameters import ParameterError
from transport_common.resources import resolve_scenario, share_dir
from transport_common.scenario import load_scenario
from transport_common.system import check_node_parameters, system_nodes


def _rviz_available() -> bool:
    try:
        get_package_share_directory('rviz2')
        return True
    except PackageNotFoundError:
        return False


def _end_launch_when_it_exits(node: Node) -> RegisterEventHandler:
    """Any node's exit ends the launch (as ``./transport run`` does): a
    simulator that refused its parameters must not leave the robots waiting.
    An exit with an error also fails the launch: launch sets its exit status
    to 1 for an exception raised by a handler."""
    def on_exit(event, context):
        reason = f'{event.action.name} exited with code {event.returncode}'
        if event.returncode != 0 and not getattr(context, 'is_shutdown', False):
            raise RuntimeError(f'{reason}: the system is shut down (see its log above)')
        if event.returncode is not None and event.returncode < 0:
            # Shutting down, a node that stops on SIGINT exits 0: a signal's
            # status means launch had to escalate to SIGTERM or SIGKILL.
            raise RuntimeError(f'{event.action.name} did not stop on SIGINT and was killed '
                               f'(signal {-event.returncode}): the launch fails')
        return [LogInfo(msg=f'{reason}: shutting the system down'),
                EmitEvent(event=Shutdown(reason=reason))]
    return RegisterEventHandler(OnProcessExit(target_action=node, on_exit=on_exit))


def _key_file(context) -> str:
    """The run's key: key_file:=, or 'none' for an unauthenticated system, or
    else a new key for this launch (as ./transport run makes one per run)."""
    given = LaunchConfiguration('key_file').perform(context)
    if given == 'none':
        return ''
    if given:
        return given
    import tempfile
    from pathlib import Path

    from transport_common.authentication import create_key_file
    return str(create_key_file(Path(tempfile.mkdtemp(prefix='coop_transport_')) / 'run.key'))


def _flag(context, name: str) -> bool:
    text = LaunchConfiguration(name).perform(context).lower()
    if text not in ('true', 'false', '1', '0', 'yes', 'no'):
        raise RuntimeError(f'{name}:={text} is not true or false; nothing was started')
    return text in ('true', '1', 'yes')


def _nodes(context):
    # Everything is checked before anything starts, so nothing is left behind.
    rviz = LaunchConfiguration('rviz').perform(context).lower() in ('true', '1', 'yes')
    if rviz and not _rviz_available():
        raise RuntimeError("rviz:=true but package 'rviz2' is not installed (install it with "
                           "'sudo apt install ros-jazzy-rviz2'); nothing was started")
    scenario = resolve_scenario(LaunchConfiguration('scenario').perform(context))
    n_robots = load_scenario(scenario).n_robots
    end = _flag(context, 'end_after_result')
    serve = _flag(context, 'serve')
    map_topic = LaunchConfiguration('map_topic').perform(context)
    if end and serve:
        raise RuntimeError('end_after_result:=true and serve:=true: a launch serving goals '
                           'runs until Ctrl-C; nothing was started')
    specs = system_nodes(str(scenario), n_robots,
                         mode=LaunchConfiguration('mode').perform(context),
                         record=LaunchConfiguration('record').perform(context),
                         planner_parameters={'serve': serve, 'map_topic': map_topic},
                         sim_parameters={'end_after_result': end, 'map_topic': map_topic},
                         key_file=_key_file(context))
    try:
        check_node_parameters(specs)
    except ParameterError as exc:
        raise RuntimeError(f'{exc}; nothing was started') from None
    nodes = [Node(package='coop_transport', executable=spec.executable, name=spec.name,
                  namespace=spec.namespace or None, output='screen',
                  parameters=[spec.all_parameters()])
             for spec in specs]
    if rviz:
        nodes.append(Node(package='rviz2', executable='rviz2', name='rviz', output='screen',
                          arguments=['-d', str(share_dir() / 'config' / 'transport.rviz')],
                          parameters=[{'use_sim_time': True}]))
    return nodes + [_end_launch_when_it_exits(node) for node in nodes]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='warehouse',
                              description='Scenario YAML file or shipped scenario name'),
        DeclareLaunchArgument('mode', default_value='lockstep',
                              description='Simulator mode: lockstep or realtime'),
        DeclareLaunchArgument('record', default_value='',
                              description='MCAP file the simulator records every topic to'),
        DeclareLaunchArgument('end_after_result', default_value='false',
                              description='End the launch at the first result (the object at '
                                          'rest at the goal, or a plan not found), for '
                                          'scripted use; otherwise it runs until Ctrl-C'),
        DeclareLaunchArgument('map_topic', default_value='',
                              description='A latched nav_msgs/OccupancyGrid topic (e.g. /map) '
                                          'whose map replaces the scenario\'s workspace for the '
                                          'planner and the simulator'),
        DeclareLaunchArgument('key_file', default_value='',
                              description='File of the run\'s key (64 hex digits, mode 0600; '
                                          'docs/robustness.md, "Authentication"): the planner '
                                          'and the robots authenticate /plan and /ready with '
                                          'it; empty: a new key for this launch; none: '
                                          'unauthenticated'),
        DeclareLaunchArgument('serve', default_value='false',
                              description='Serve goals on the action /transport_object '
                                          '(transport_msgs/action/TransportObject) after the '
                                          'scenario\'s own, until Ctrl-C'),
        DeclareLaunchArgument('rviz', default_value='false',
                              description='Also start RViz with config/transport.rviz '
                                          '(refused before anything starts if rviz2 is missing)'),
        OpaqueFunction(function=_nodes),
    ])
