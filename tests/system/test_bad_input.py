"""Bad input over a live graph: malformed Image / CameraInfo / OccupancyGrid, NaN odometry,
bad NeRF service requests and, last, a NaN goal, sent into a running tiny mission.

Asserted: every node stays alive (and exits 0 when the graph stops), every bad frame is
still answered (all-unknown /local_costmap, stop on /cmd_vel_stamped, the current /plan)
so the lockstep loop never waits out its timeout, the rejections are counted in
/diagnostics, the NaN goal ends the run with the terminal status REJECTED_GOAL, and the
bag holds every message the test saw on the recorded topics, its probes included.
The probes are tests/support/bad_inputs.py; docs/robustness.md lists what each does.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from nerf_nav_msgs.msg import RoverStatus
from nerf_nav_msgs.srv import GetTerrainFeatures, RenderTopDown
from sensor_msgs.msg import CameraInfo, Image

from nerf_nav.bag.reader import iter_messages
from nerf_nav.launch.processes import stop_process
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import pose_stamped, stamp_key
from nerf_nav.nodes.runtime import diagnostic_counts
from support import bad_inputs as bad
from support.launcher import launch, launch_log, node_params_file
from support.maps import BUILD_TIMEOUT_S
from support.ros_graph import poll_until, wait_matched, wait_until

pytestmark = pytest.mark.system

START_WAIT_S = 240  # > the launcher's --startup-timeout-s (180 s)
ANSWER_WAIT_S = 10  # one probe's answer (measured: well under a second)
END_WAIT_S = 60
REJECTED_GOAL = getattr(RoverStatus, "STATE_REJECTED_GOAL", 5)


class Probes:
    """Stamps no sensor frame has (sec 100000 + k), so a probe never answers for a frame."""

    def __init__(self):
        self.k = 0

    def next_stamp(self):
        from builtin_interfaces.msg import Time

        self.k += 1
        return Time(sec=100_000 + self.k, nanosec=0)


@pytest.mark.timeout(BUILD_TIMEOUT_S + START_WAIT_S + 24 * 3 * ANSWER_WAIT_S + 2 * END_WAIT_S + 60)
def test_bad_input_is_rejected_counted_and_answered_and_no_node_dies(ros_graph, test_node, tmp_path, repo_root,
                                                                   tiny_map):
    # The rover crawls and the sim-time budget is long: the mission is still running when the
    # NaN goal, the last probe, ends it.
    params = node_params_file(tmp_path, {"arc_selector": {"v_m_s": 0.05}, "sim_node": {"max_sim_time_s": 3000.0}})
    launcher = launch(repo_root, tmp_path, ros_graph.domain_id, "--params", params, "--timeout-s", "300")
    node, spin = test_node, test_node.spin
    got: dict[str, list] = {t: [] for t in ("/rover/status", "/local_costmap", "/cmd_vel_stamped", "/plan")}
    diagnostics: dict[str, dict[str, int]] = {}
    # The answers are read like the nodes read frames (the nodes' reader depth, not the contract's 1): a
    # depth-1 reader keeps only the newest sample, so a frame's answer published right after a
    # probe's would replace it before this node takes it (a CI run lost a /plan that way).
    subs = [node.create_subscription(RoverStatus, "/rover/status", got["/rover/status"].append, qos.RELIABLE),
            node.create_subscription(OccupancyGrid, "/local_costmap", got["/local_costmap"].append,
                                     qos.LOCAL_COSTMAP_IN),
            node.create_subscription(TwistStamped, "/cmd_vel_stamped", got["/cmd_vel_stamped"].append, qos.RELIABLE),
            node.create_subscription(Path, "/plan", got["/plan"].append, qos.LATCHED_IN),
            node.create_subscription(DiagnosticArray, "/diagnostics",
                                     lambda m: diagnostics.update(diagnostic_counts(m)), qos.RELIABLE)]
    # offered like the simulator's (reliable): the recorder reads the stereo topics reliably
    images = {s: node.create_publisher(Image, f"/stereo/{s}/image_rect", qos.SENSOR_OUT) for s in ("left", "right")}
    infos = {s: node.create_publisher(CameraInfo, f"/stereo/{s}/camera_info", qos.SENSOR_OUT) for s in ("left", "right")}
    odom_pub = node.create_publisher(Odometry, "/odom", qos.RELIABLE)
    local_pub = node.create_publisher(OccupancyGrid, "/local_costmap", qos.LOCAL_COSTMAP)
    global_pub = node.create_publisher(OccupancyGrid, "/global_costmap", qos.LATCHED)
    goal_pub = node.create_publisher(PoseStamped, "/goal_pose", qos.LATCHED)
    features = node.create_client(GetTerrainFeatures, "/nerf/get_features")
    render = node.create_client(RenderTopDown, "/nerf/render_top_down")
    statuses = got["/rover/status"]
    probes = Probes()
    # probes on reliable recorded topics (best-effort images are not guaranteed to reach the bag)
    sent_stamps: dict[str, list] = {"/local_costmap": [], "/global_costmap": []}
    try:
        wait_until(lambda: len(statuses) >= 2 or launcher.poll() is not None, START_WAIT_S, spin, "the run to start")
        assert launcher.poll() is None, launch_log(tmp_path)
        wait_matched(node, [*images.values(), *infos.values(), odom_pub, local_pub, global_pub, goal_pub], subs,
                     60, what="the probes' endpoints to be matched")
        frames_before = statuses[-1].frames

        def answer(topic: str, stamp, send, tries: int = 3):
            """Send (again, for best-effort parts) until `topic` carries a message stamped `stamp`."""
            key = stamp_key(stamp)
            for _ in range(tries):
                send()
                if poll_until(lambda: any(stamp_key(m.header.stamp) == key for m in got[topic]), ANSWER_WAIT_S, spin):
                    return next(m for m in got[topic] if stamp_key(m.header.stamp) == key)
                assert launcher.poll() is None, launch_log(tmp_path)
            raise AssertionError(f"no {topic} answering the probe stamped {key}")

        # 1) whole sensor frames with one bad part: each answered by an all-unknown /local_costmap
        def frame_probe(stamp, left=None, pair=None, odom=None):
            here = statuses[-1].pose.position
            left_info, right_info = pair or (bad.camera_info(stamp, "left"), bad.camera_info(stamp, "right"))

            def send():
                odom_pub.publish(odom or bad.odometry(stamp, here.x, here.y))
                infos["left"].publish(left_info)
                infos["right"].publish(right_info)
                images["left"].publish(left or bad.good_image(stamp))
                images["right"].publish(bad.good_image(stamp))
            return send

        frame_probes = []
        for name in bad.bad_images(probes.next_stamp()):
            stamp = probes.next_stamp()
            frame_probes.append((name, stamp, frame_probe(stamp, left=bad.bad_images(stamp)[name])))
        for name in bad.bad_camera_info_pairs(probes.next_stamp()):
            stamp = probes.next_stamp()
            frame_probes.append((name, stamp, frame_probe(stamp, pair=bad.bad_camera_info_pairs(stamp)[name])))
        stamp = probes.next_stamp()
        frame_probes.append(("odometry NaN x", stamp, frame_probe(stamp, odom=bad.bad_odometry(stamp)["odometry NaN x"])))
        for name, stamp, send in frame_probes:
            grid = answer("/local_costmap", stamp, send)
            assert np.all(np.frombuffer(grid.data, dtype=np.int8) == -1), name
        def count(name: str, key: str) -> int:
            return diagnostics.get(f"{name}: inputs", {}).get(f"rejected {key}", 0)

        def until_counted(send, counts: dict[tuple[str, str], int], tries: int = 5) -> None:
            """Resend until every (node, input) count reaches its value: the depth-1 topics keep
            only the newest message, so a node busy with a frame may miss a probe."""
            for _ in range(tries):
                if poll_until(lambda: all(count(n, k) >= v for (n, k), v in counts.items()), 3.0, spin):
                    return
                send()
            raise AssertionError(f"not counted: {counts} (diagnostics: {diagnostics})")

        # 2) malformed local costmaps: the arc selector answers each with a stop at once; the
        # updater (which answers with its current map) and the simulator reject them too
        for i, name in enumerate(bad.bad_grids(probes.next_stamp()), 1):
            stamp = probes.next_stamp()
            msg = bad.bad_grids(stamp)[name]
            sent_stamps["/local_costmap"].append(stamp_key(stamp))
            cmd = answer("/cmd_vel_stamped", stamp, lambda: local_pub.publish(msg), tries=1)
            assert (cmd.twist.linear.x, cmd.twist.angular.z) == (0.0, 0.0), name
            until_counted(lambda: local_pub.publish(msg), {("costmap_updater", "/local_costmap"): i,
                                                           ("sim_node", "/local_costmap"): i})
        # 3) malformed global costmaps: the planner answers each with its current path
        for i, name in enumerate(bad.bad_grids(probes.next_stamp()), 1):
            stamp = probes.next_stamp()
            msg = bad.bad_grids(stamp)[name]
            sent_stamps["/global_costmap"].append(stamp_key(stamp))
            answer("/plan", stamp, lambda: global_pub.publish(msg), tries=1)
            until_counted(lambda: global_pub.publish(msg), {("arc_selector", "/global_costmap"): i})
        # 4) bad requests to both NeRF services: refused with a reason
        for client, requests in ((features, bad.bad_feature_requests()), (render, bad.bad_render_requests())):
            for name, request in requests.items():
                future = client.call_async(request)
                wait_until(future.done, ANSWER_WAIT_S * 3, spin, f"the answer to {name}")
                assert not future.result().success and future.result().message, name
        # every rejection counted on /diagnostics (published at 1 Hz by every node)
        expected = {
            "stereo_costmap": {"rejected /stereo/left/image_rect": 4, "rejected /stereo/camera_info": 3,
                               "rejected /odom": 1},
            "arc_selector": {"rejected /local_costmap": 3, "rejected /global_costmap": 3, "rejected /odom": 1},
            "global_planner": {"rejected /global_costmap": 3, "rejected /odom": 1},
            "costmap_updater": {"rejected /local_costmap": 3},
            "sim_node": {"rejected /local_costmap": 3},
            "nerf_server": {"rejected /nerf/get_features": 4, "rejected /nerf/render_top_down": 5},
        }

        def counted() -> bool:
            return all(diagnostics.get(f"{n}: inputs", {}).get(k, 0) >= v for n, kv in expected.items()
                       for k, v in kv.items())
        assert poll_until(counted, END_WAIT_S, spin), f"rejections on /diagnostics: {diagnostics}"
        for name in (*expected, "recorder"):
            assert diagnostics[f"{name}: inputs"]["internal_errors_total"] == 0, (name, diagnostics)
        assert diagnostics["recorder: inputs"]["rejected_total"] == 0
        # the mission went on meanwhile, and no frame waited out the lockstep timeout
        wait_until(lambda: statuses[-1].frames >= frames_before + 3, END_WAIT_S, spin, "frames during the probes")
        assert statuses[-1].command_timeouts == 0 and statuses[-1].state == RoverStatus.STATE_DRIVING
        # 5) last: a NaN goal ends the run with a clear terminal status
        goal_pub.publish(pose_stamped(math.nan, 40.0, 0.0, probes.next_stamp()))
        wait_until(lambda: statuses[-1].state == REJECTED_GOAL, END_WAIT_S, spin, "the rejected-goal status")
        assert statuses[-1].message.startswith("rejected_goal:") and "nan" in statuses[-1].message
        code = launcher.wait(timeout=END_WAIT_S)
    finally:
        stop_process(launcher)
    log = launch_log(tmp_path)
    assert code == 4, log
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["outcome"] == "rejected_goal" and summary["command_timeouts"] == 0
    # no node died, and every node exited 0 when the graph stopped
    assert summary["node_failures"] == [] and summary["exit_failures"] == {}, summary["exit_codes"]
    assert len(summary["exit_codes"]) == 7
    # sim_node rejected the goal and ended the run (the planner and the arc selector reject it too,
    # unit-tested, but the graph may be stopped before they get to it)
    assert "/goal_pose rejected" in (tmp_path / "run" / "logs" / "sim_node.log").read_text(errors="replace")
    # the bag: its last status is the terminal one, and it holds what the test saw and sent
    bag = tmp_path / "bag"
    in_bag: dict[str, list] = {}
    for topic, _, msg in iter_messages(bag, ["/rover/status", "/local_costmap", "/cmd_vel_stamped", "/plan",
                                            "/global_costmap", "/goal_pose"]):
        in_bag.setdefault(topic, []).append(msg)
    assert in_bag["/rover/status"][-1].state == REJECTED_GOAL
    for topic in ("/rover/status", "/local_costmap", "/cmd_vel_stamped"):
        bag_keys = sorted((stamp_key(m.header.stamp), getattr(m, "frames", 0)) for m in in_bag[topic])
        seen = sorted((stamp_key(m.header.stamp), getattr(m, "frames", 0)) for m in got[topic])
        missing = [k for k in seen if k not in bag_keys]
        assert not missing, f"{topic}: {len(missing)} of the {len(seen)} messages the test got are not in the bag"
    for topic, stamps in sent_stamps.items():
        bag_stamps = {stamp_key(m.header.stamp) for m in in_bag[topic]}
        assert set(stamps) <= bag_stamps, f"{topic}: probes missing from the bag"
    assert len(in_bag["/goal_pose"]) == 2  # the launcher's goal and the NaN probe
