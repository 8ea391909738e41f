"""Foundation: interfaces build and import, and cross-process ROS round trips work
in an isolated domain ."""
import subprocess
import sys
from pathlib import Path

import numpy as np
from rclpy.serialization import deserialize_message, serialize_message

from support.ros_graph import wait_until

TRIVIAL = str(Path(__file__).resolve().parents[1] / "support" / "trivial_nodes.py")


def test_interfaces_import_and_serialize():
    from nerf_nav_msgs.msg import RoverStatus
    from nerf_nav_msgs.srv import GetTerrainFeatures, RenderTopDown

    status = RoverStatus(distance_m=12.5, collisions=3, state=RoverStatus.STATE_STUCK, stuck=True)
    back = deserialize_message(serialize_message(status), RoverStatus)
    assert (back.distance_m, back.collisions, back.stuck, back.state) == (12.5, 3, True, 3)

    req = GetTerrainFeatures.Request(x_m=[1.0, 2.0], y_m=[3.0, 4.0])
    assert list(deserialize_message(serialize_message(req), GetTerrainFeatures.Request).y_m) == [3.0, 4.0]
    assert hasattr(RenderTopDown.Response(), "depth")


def test_interface_import_in_fresh_interpreter():
    # What the README promises: the sourced env imports the generated package.
    out = subprocess.run(
        [sys.executable, "-c", "from nerf_nav_msgs.srv import GetTerrainFeatures; print(GetTerrainFeatures.__name__)"],
        capture_output=True, text=True, timeout=60,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "GetTerrainFeatures"


def test_feature_service_round_trip_across_processes(ros_graph, test_node):
    from nerf_nav_msgs.srv import GetTerrainFeatures

    server = ros_graph.start_python("feature_server", [TRIVIAL, "feature_server"])
    client = test_node.create_client(GetTerrainFeatures, "/nerf/get_features")
    wait_until(lambda: client.service_is_ready() or (ros_graph.assert_alive() or False),
               timeout_s=20, spin=test_node.spin, what="/nerf/get_features")

    future = client.call_async(GetTerrainFeatures.Request(x_m=[1.0, -2.0, 3.5], y_m=[0.5, 4.0, -1.0]))
    wait_until(future.done, timeout_s=10, spin=test_node.spin, what="service response")
    response = future.result()
    assert response.success
    phi = np.asarray(response.features, dtype=np.float32).reshape(response.n_points, response.feature_dim)
    np.testing.assert_allclose(phi[:, 0], [1.0, -2.0, 3.5])
    np.testing.assert_allclose(phi[:, 2], [1.5, 2.0, 2.5])

    bad = client.call_async(GetTerrainFeatures.Request(x_m=[1.0], y_m=[]))
    wait_until(bad.done, timeout_s=10, spin=test_node.spin, what="error response")
    assert not bad.result().success and "points" in bad.result().message

    assert ros_graph.stop(server) is not None  # ended by pid, reaped


def test_rover_status_pub_sub_across_processes(ros_graph, test_node):
    from nerf_nav_msgs.msg import RoverStatus

    received = []
    test_node.create_subscription(RoverStatus, "/rover/status", received.append, 10)
    ros_graph.start_python("status_publisher", [TRIVIAL, "status_publisher"])
    wait_until(lambda: len(received) >= 5 or (ros_graph.assert_alive() or False),
               timeout_s=20, spin=test_node.spin, what="5 RoverStatus messages")
    frames = [m.frames for m in received]
    assert frames == sorted(frames) and frames[-1] > frames[0]
    assert received[-1].distance_m == 0.5 * received[-1].frames


def test_graph_is_isolated_by_domain(ros_graph, test_node):
    """A publisher in another domain is invisible to this graph."""
    from nerf_nav_msgs.msg import RoverStatus
    from support.ros_graph import RosGraph

    other = RosGraph(domain_id=(ros_graph.domain_id % 100) + 1, log_dir=ros_graph.log_dir / "other")
    other.log_dir.mkdir()
    received = []
    test_node.create_subscription(RoverStatus, "/rover/status", received.append, 10)
    try:
        child = other.start_python("status_publisher_other", [TRIVIAL, "status_publisher"])
        # Give it time to publish plenty in its own domain.
        deadline_spins = 60
        for _ in range(deadline_spins):
            test_node.spin(0.05)
        assert child.proc.poll() is None, child.log_tail()
        assert received == []
    finally:
        other.stop_all(grace_s=3.0)
