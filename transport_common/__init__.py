"""Code shared by the planner, the robots and the simulator.

Pure modules (no rclpy): ``scenario`` (the scenario model), ``kinematics``,
``footprint`` (the collision rule), ``plan`` (the cell plan's data classes and
JSON format), ``parameters`` (the node parameter schema), ``resources``.
ROS glue lives in the ``transport_common.ros`` subpackage only.
"""
