# One contact seen by the simulator's safety monitor.
string body1                   # e.g. "robot_0/base", "object", "wall", "obstacle_2"
string body2
float64 distance               # signed distance between the geoms, m (negative: penetration)
geometry_msgs/Point position   # contact point, world frame, m
