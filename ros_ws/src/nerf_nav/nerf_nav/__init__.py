"""nerf-nav: rover autonomy with a Neural Radiance Field of the site as global map.

Sub-packages name the architecture:
  sim/       terrain, rocks, cameras, rover (no rclpy)
  nerf/      the NeRF map: model, training, rendering, features (torch, no rclpy)
  planning/  stereo costmap, arcs, clusters, KRR, A* (numpy, no rclpy)
  bag/       rosbag2/MCAP recording and reading helpers
  nodes/     thin rclpy nodes, one per file, wiring topics to one core object
"""
