"""Evaluation of the rover's cores against the simulator's ground truth (imports sim; no rclpy)."""
