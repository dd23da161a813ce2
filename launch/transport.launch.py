"""Start the whole system on a ROS 2 machine:

    ros2 launch coop_transport transport.launch.py scenario:=warehouse [mode:=realtime]
        [record:=/tmp/run.mcap] [rviz:=true]

The nodes and their parameters come from transport_common.system, the same
source ``./transport run`` uses, so the two start the same system: the
planner, the simulator and one ``robot`` node per scenario robot in namespace
``robot_<i>``, every node but the simulator on the simulator clock.
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from transport_common.resources import resolve_scenario, share_dir
from transport_common.scenario import load_scenario
from transport_common.system import system_nodes


def _nodes(context):
    scenario = resolve_scenario(LaunchConfiguration('scenario').perform(context))
    n_robots = load_scenario(scenario).n_robots
    specs = system_nodes(str(scenario), n_robots,
                         mode=LaunchConfiguration('mode').perform(context),
                         record=LaunchConfiguration('record').perform(context))
    return [Node(package='coop_transport', executable=spec.executable, name=spec.name,
                 namespace=spec.namespace or None, output='screen',
                 parameters=[spec.all_parameters()])
            for spec in specs]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='warehouse',
                              description='Scenario YAML file or shipped scenario name'),
        DeclareLaunchArgument('mode', default_value='lockstep',
                              description='Simulator mode: lockstep or realtime'),
        DeclareLaunchArgument('record', default_value='',
                              description='MCAP file the simulator records every topic to'),
        DeclareLaunchArgument('rviz', default_value='false',
                              description='Also start RViz with config/transport.rviz'),
        OpaqueFunction(function=_nodes),
        Node(package='rviz2', executable='rviz2', name='rviz', output='screen',
             arguments=['-d', str(share_dir() / 'config' / 'transport.rviz')],
             parameters=[{'use_sim_time': True}],
             condition=IfCondition(LaunchConfiguration('rviz'))),
    ])
