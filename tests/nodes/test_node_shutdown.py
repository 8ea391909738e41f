"""Every node exits 0 on SIGINT and on SIGTERM, also when the signal lands while it is busy
with a callback (the stereo costmap on a stream of real frames)."""
from __future__ import annotations

import signal
import time

import pytest
from nav_msgs.msg import OccupancyGrid

from nerf_nav.launch.graph import node_argv
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import array_to_image, camera_info_msg, stamp_from_seconds
from nerf_nav.paths import scenario_path
from support import bad_inputs as bad
from support.ros_graph import wait_matched, wait_until
from support.stereo_feed import stereo_feed

EXIT_WAIT_S = 20  # the node takes the signal within 0.1 s of its current callback's end


def _start(ros_graph, name: str, params: dict):
    return ros_graph.start_python(name, node_argv(name, params, ros_graph.log_dir / "params"))


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_idle_nodes_exit_0_on_a_signal(ros_graph, test_node, tmp_path, sig):
    tiny = str(scenario_path("tiny.yaml"))
    children = [_start(ros_graph, "global_planner", {}), _start(ros_graph, "arc_selector", {}),
                _start(ros_graph, "sim_node", {"scenario_path": tiny}),
                _start(ros_graph, "recorder", {"bag_path": str(tmp_path / "bag")})]
    names = {"global_planner", "arc_selector", "sim_node", "recorder"}
    wait_until(lambda: names <= set(test_node.get_node_names()) or (ros_graph.assert_alive() or False), 120,
               test_node.spin, "the nodes")
    # Idle means built: a node is named before its build ends, and the simulator's build (world,
    # renderer) can outlast EXIT_WAIT_S on a loaded host. Its last step latches the true costmap.
    truth = []
    test_node.create_subscription(OccupancyGrid, "/sim/true_costmap", truth.append, qos.LATCHED)
    wait_until(lambda: bool(truth) or (ros_graph.assert_alive() or False), 120, test_node.spin,
               "the simulator's build (its latched /sim/true_costmap)")
    for child in children:
        child.proc.send_signal(sig)
    for child in children:
        code = child.proc.wait(timeout=EXIT_WAIT_S)
        assert code == 0, f"{child.name} exited {code}:\n{child.log_tail()}"
        assert "Traceback" not in child.log_tail(200), child.log_tail()
    assert (tmp_path / "bag" / "metadata.yaml").exists()  # the recorder closed its bag


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_busy_stereo_costmap_exits_0_on_a_signal_mid_frame(ros_graph, test_node, sig):
    child = _start(ros_graph, "stereo_costmap", {})
    feed = stereo_feed(test_node)
    grids, grid_sub, pubs, infos, odom_pub, frame = (
        feed.grids, feed.grid_sub, feed.pubs, feed.infos, feed.odom_pub, feed.frame)
    x, y, _, yaw, _, _ = frame.pose
    wait_matched(test_node, [*pubs.values(), *infos.values(), odom_pub], [grid_sub], 90, ros_graph)

    def send(t_s: float) -> None:
        stamp = stamp_from_seconds(t_s)
        odom_pub.publish(bad.odometry(stamp, x, y, yaw))
        for side, info in (("left", frame.left_info), ("right", frame.right_info)):
            infos[side].publish(camera_info_msg(info, stamp, info["frame_id"]))
        pubs["left"].publish(array_to_image(frame.left_rgb, stamp, "l"))
        pubs["right"].publish(array_to_image(frame.right_rgb, stamp, "r"))

    t = 1.0
    deadline = time.monotonic() + 60
    while not grids and time.monotonic() < deadline:  # the node is processing frames ...
        send(t)
        t += 1.0
        for _ in range(4):
            test_node.spin(0.05)
    assert grids, "no local costmap"
    for _ in range(3):  # ... a few more queued, then the signal lands in the middle of one
        send(t)
        t += 1.0
    child.proc.send_signal(sig)
    code = child.proc.wait(timeout=EXIT_WAIT_S)
    assert code == 0, f"exited {code}:\n{child.log_tail()}"
    assert "Traceback" not in child.log_tail(200), child.log_tail()
    # one log line per shutdown stage: a node killed mid-shutdown would leave the stage it was in
    tail = child.log_tail(200)
    assert "[stereo_costmap] shutdown: publishers flushed in" in tail, tail
    assert "[stereo_costmap] shutdown: node destroyed and rclpy shut down in" in tail, tail
