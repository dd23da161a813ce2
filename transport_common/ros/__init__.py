"""ROS 2 glue shared by every node: QoS profiles, parameter declaration,
conversions between the plan's data classes and transport_msgs."""
