"""The planning cores never import rclpy."""
import importlib
import subprocess
import sys


def test_planning_import_does_not_load_rclpy():
    code = ("import sys\n"
            "for m in ['grid', 'occupancy', 'stereo_costmap', 'arcs', 'arc_cycle', 'camera_mount', 'costmap_updater', 'clusters', 'krr', 'global_costmap', 'astar']:\n"
            "    __import__('nerf_nav.planning.' + m)\n"
            "assert 'rclpy' not in sys.modules, 'rclpy imported'\n")
    subprocess.run([sys.executable, "-c", code], check=True)
    assert importlib.import_module("nerf_nav.planning.astar")
