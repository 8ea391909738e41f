"""Our launcher (ros2 launch is not installable from PyPI): process supervision
(`processes`, no rclpy) and the run monitor node (`monitor`)."""
