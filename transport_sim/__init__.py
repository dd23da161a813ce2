"""The MuJoCo simulator standing in for the hardware.

Pure modules (no rclpy) hold the model generation and physics; ``sim_node``
only translates messages."""
