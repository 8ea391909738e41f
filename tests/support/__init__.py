"""Test support: isolated ROS graphs (fresh domain id, localhost discovery, pid cleanup)."""
