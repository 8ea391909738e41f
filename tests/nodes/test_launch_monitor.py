"""The launcher's readiness check (nerf_nav.launch.monitor), against nodes of this process."""
import rclpy
from nav_msgs.msg import Odometry

from nerf_nav.launch.monitor import RunMonitor
from nerf_nav.nodes import qos
from support.ros_graph import wait_until


def test_ready_only_once_frame_subscribers_are_subscribed(ros_graph, test_node):
    # A node is visible before its start-up is done (the planner compiles A* first); the goal
    # (and with it frame 0, on volatile topics) must wait for the node's subscriptions.
    monitor = RunMonitor(goal_xy=(1.0, 0.0), context=test_node.context)
    late = rclpy.create_node("global_planner", context=test_node.context)
    try:
        wait_until(lambda: "global_planner" in monitor.get_node_names(), 30, test_node.spin, "the node")
        lacking = monitor.missing(["global_planner"])
        assert "global_planner on /odom" in lacking
        assert not any(item.startswith("arc_selector") for item in lacking)  # not part of this graph
        late.create_subscription(Odometry, "/odom", lambda _msg: None, qos.RELIABLE)
        wait_until(lambda: "global_planner on /odom" not in monitor.missing(["global_planner"]), 30,
                   test_node.spin, "the subscription seen")
    finally:
        late.destroy_node()
        monitor.destroy_node()
