"""rosbag2 (MCAP storage) recording and reading via `rosbags`; no rclpy here."""
