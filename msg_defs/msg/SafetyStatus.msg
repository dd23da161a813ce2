# The simulator's safety monitor: the ground truth of collisions, published every step on /safety.
std_msgs/Header header         # stamp: simulation time of the step; frame_id: world frame
uint64 collision_count         # forbidden contacts counted since start (a contact persisting over steps counts once per onset)
Contact[] contacts             # forbidden contacts present in this step
float64 max_grasp_violation    # largest weld constraint violation of the step over all grasps, m
