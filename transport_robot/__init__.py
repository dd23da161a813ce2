"""The robots: one distributed controller per mobile manipulator (paper Section 4.2).

Pure modules (no rclpy) hold the control law; ``robot_node`` only translates messages."""
