"""Start the whole system on a ROS 2 machine:

    ros2 launch coop_transport transport.launch.py scenario:=warehouse [mode:=realtime]
        [record:=/tmp/run.mcap] [rviz:=true]

The nodes and their parameters come from transport_common.system, the same
source ``./transport run`` uses, so the two start the same system: the
planner, the simulator and one ``robot`` node per scenario robot in namespace
``robot_<i>``, every node but the simulator on the simulator clock.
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

from transport_common.resources import resolve_scenario, share_dir
from transport_common.scenario import load_scenario
from transport_common.system import system_nodes


def _rviz_available() -> bool:
    try:
        get_package_share_directory('rviz2')
        return True
    except PackageNotFoundError:
        return False


def _end_launch_when_it_exits(node: Node) -> RegisterEventHandler:
    """Any node's exit ends the launch (as ``./transport run`` does): a
    simulator that refused its parameters must not leave the robots waiting."""
    def on_exit(event, context):
        reason = f'{event.action.name} exited with code {event.returncode}'
        return [LogInfo(msg=f'{reason}: shutting the system down'),
                EmitEvent(event=Shutdown(reason=reason))]
    return RegisterEventHandler(OnProcessExit(target_action=node, on_exit=on_exit))


def _nodes(context):
    # Everything is checked before anything starts, so nothing is left behind.
    rviz = LaunchConfiguration('rviz').perform(context).lower() in ('true', '1', 'yes')
    if rviz and not _rviz_available():
        raise RuntimeError("rviz:=true but package 'rviz2' is not installed (install it with "
                           "'sudo apt install ros-jazzy-rviz2'); nothing was started")
    scenario = resolve_scenario(LaunchConfiguration('scenario').perform(context))
    n_robots = load_scenario(scenario).n_robots
    specs = system_nodes(str(scenario), n_robots,
                         mode=LaunchConfiguration('mode').perform(context),
                         record=LaunchConfiguration('record').perform(context))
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
        DeclareLaunchArgument('rviz', default_value='false',
                              description='Also start RViz with config/transport.rviz '
                                          '(refused before anything starts if rviz2 is missing)'),
        OpaqueFunction(function=_nodes),
    ])
