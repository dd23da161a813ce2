"""Parameters that must not change at run time refuse it, with the reason
(transport_common/ros/node_params.py): the schema's are read-only, and
use_sim_time, which rclpy declares writable, is refused too."""
import rclpy
from rclpy.parameter import Parameter

from transport_common.ros.node_params import FIXED_AT_START, declare_parameters


def test_use_sim_time_and_the_schemas_parameters_refuse_a_change_at_run_time(ros_domain):
    rclpy.init()
    try:
        node = rclpy.create_node('parameters_probe', parameter_overrides=[
            Parameter('scenario', value='warehouse'), Parameter('use_sim_time', value=True)])
        declare_parameters(node, 'planner')
        result = node.set_parameters([Parameter('use_sim_time', value=False)])[0]
        assert not result.successful and result.reason == FIXED_AT_START
        assert node.get_parameter('use_sim_time').value is True
        assert not node.set_parameters([Parameter('max_iterations', value=5)])[0].successful
        node.destroy_node()
    finally:
        rclpy.shutdown()
