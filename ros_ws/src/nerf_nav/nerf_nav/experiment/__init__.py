"""The paper's experiment (method.md section 8): run grids and their aggregation (no rclpy)."""
