"""scripts/replay.py on the committed sample bag: every recorded message comes back
on its topic with the contract QoS (latched topics reach a late subscriber), and
bad bags get a one-line error naming the file."""
from __future__ import annotations

import subprocess
import sys

from nav_msgs.msg import OccupancyGrid, Odometry, Path
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from nerf_nav.bag.reader import summarize
from nerf_nav.nodes import qos
from support.ros_graph import wait_until


def test_replay_republishes_sample_bag(ros_graph, test_node, repo_root):
    bag = repo_root / "bags" / "sample"
    counts = {t.name: t.count for t in summarize(bag).topics}
    got = {"/odom": [], "/clock": [], "/plan": [], "/global_costmap": []}
    deep = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)  # the test spins slower than replay
    test_node.create_subscription(Odometry, "/odom", got["/odom"].append, deep)
    test_node.create_subscription(Clock, "/clock", got["/clock"].append, deep)
    test_node.create_subscription(Path, "/plan", got["/plan"].append, qos.LATCHED)
    test_node.create_subscription(OccupancyGrid, "/global_costmap", got["/global_costmap"].append, qos.LATCHED)
    replay = ros_graph.start_python("replay", [str(repo_root / "scripts" / "replay.py"), str(bag), "--rate", "20", "--wait-s", "5"])
    wait_until(lambda: replay.proc.poll() is not None, 240, test_node.spin, "the replay to finish")
    for _ in range(200):  # drain what is queued
        test_node.spin(0.01)
    assert replay.proc.returncode == 0, replay.log_tail()
    assert len(got["/odom"]) == counts["/odom"], ({k: len(v) for k, v in got.items()}, replay.log_tail())
    assert len(got["/clock"]) == counts["/clock"]
    assert got["/plan"] and got["/global_costmap"]
    stamps = [c.clock.sec + c.clock.nanosec * 1e-9 for c in got["/clock"]]
    assert stamps == sorted(stamps) and stamps[-1] > 0


def test_replay_and_bag_info_name_bad_bags(tmp_path, repo_root):
    for script in ("replay.py", "bag_info.py"):
        out = subprocess.run([sys.executable, str(repo_root / "scripts" / script), str(tmp_path / "missing")],
                             capture_output=True, text=True, timeout=60)
        assert out.returncode != 0 and "missing" in out.stderr and "Traceback" not in out.stderr
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "metadata.yaml").write_text("rosbag2_bagfile_information: {version: 9")
    out = subprocess.run([sys.executable, str(repo_root / "scripts" / "replay.py"), str(broken)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "broken" in out.stderr and "Traceback" not in out.stderr
