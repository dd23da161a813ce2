"""Start the whole system: ros2 launch coop_transport transport.launch.py scenario:=warehouse

The nodes and their parameters come from transport_common.system, the same
source the ./transport command line uses."""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from transport_common.resources import resolve_scenario
from transport_common.scenario import load_scenario
from transport_common.system import system_nodes


def _nodes(context):
    scenario = resolve_scenario(LaunchConfiguration('scenario').perform(context))
    use_sim_time = LaunchConfiguration('use_sim_time').perform(context).lower() == 'true'
    n_robots = load_scenario(scenario).n_robots
    return [Node(package='coop_transport', executable=spec.executable, name=spec.name,
                 namespace=spec.namespace or None, output='screen',
                 parameters=[{**spec.parameters, 'use_sim_time': use_sim_time}])
            for spec in system_nodes(str(scenario), n_robots)]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='warehouse',
                              description='Scenario YAML file or shipped scenario name'),
        DeclareLaunchArgument('use_sim_time', default_value='true',
                              description='Run every node on the simulator clock (/clock)'),
        OpaqueFunction(function=_nodes),
    ])
