"""The complete configuration-space cell planner (paper Section 4.1, Algorithms 1-2).

Pure modules (no rclpy) hold the algorithm; ``planner_node`` only translates
messages and ``cli`` is the ``./transport plan`` command."""
