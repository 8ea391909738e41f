"""Every node's callbacks driven with bad messages in-process (one rclpy context, no graph):
nothing raises out of a callback, each rejection is counted for /diagnostics, and a frame
that cannot be processed is still answered. Probes: support/bad_inputs.py."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.parameter import Parameter

from nerf_nav.errors import ConfigError, InputError
from nerf_nav.nodes.conversions import stamp_from_seconds, stamp_key
from nerf_nav.nodes.runtime import InputGuard, diagnostic_counts
from nerf_nav.paths import scenario_path
from support import bad_inputs as bad
from support.maps import tiny_map_path
from support.ros_graph import next_domain_id

STAMP = stamp_from_seconds(7.0)
TINY_REGION_M = [0.0, 0.0, 120.0, 80.0]  # config/scenarios/tiny.yaml's region


@pytest.fixture(scope="module")
def context():
    import rclpy

    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=next_domain_id())
    yield ctx
    rclpy.try_shutdown(context=ctx)


class Capture:
    """Stands in for a publisher: keeps what the node publishes."""

    def __init__(self):
        self.sent = []

    def publish(self, msg):
        self.sent.append(msg)


def make(context, cls, **params):
    overrides = [Parameter(name, value=value) for name, value in params.items()]
    return cls(context=context, parameter_overrides=overrides)


def callbacks(node) -> dict:
    """{topic: the callback rclpy calls} of the node's subscriptions."""
    return {sub.topic_name: sub.callback for sub in node.subscriptions}


def services(node) -> dict:
    return {srv.srv_name: srv.callback for srv in node.services}


def rejected(node, key: str) -> int:
    return node.guard.rejected.get(key, 0)


def grids_at(t0_s: float):
    """(stamp, malformed grid) pairs, each probe with its own stamp t0_s, t0_s + 1, ..."""
    names = list(bad.bad_grids(STAMP))
    return [(stamp_from_seconds(t0_s + k), bad.bad_grids(stamp_from_seconds(t0_s + k))[name])
            for k, name in enumerate(names)]


def drive_timers(node) -> None:
    for timer in node.timers:
        timer.callback()


# --- the guard itself -------------------------------------------------------------
def test_guard_counts_rejections_and_errors_and_warns_once_per_period(context):
    import rclpy

    node = rclpy.create_node("guard_probe", context=context)
    try:
        guard = InputGuard(node, warn_period_s=60.0)
        warned = []
        node.get_logger().warning = warned.append  # type: ignore[method-assign]

        def handler(value):
            if value == "bad":
                raise InputError("field x=nan is not finite")
            if value == "bug":
                raise KeyError("oops")
            return value

        fallback = []
        cb = guard.wrap("/probe", handler, on_reject=fallback.append)
        assert cb("ok") == "ok" and not fallback
        for _ in range(3):
            assert cb("bad") is None
        assert cb("bug") is None
        assert guard.rejected == {"/probe": 3} and guard.errors == {"/probe": 1}
        assert fallback == ["bad", "bad", "bad", "bug"]  # every failed input gets its answer
        # one warning for the rejections within the period, naming field and value; the error's
        # warning shares the input's throttle
        assert len(warned) == 1 and "x=nan" in warned[0] and "/probe" in warned[0]
        status = guard.diagnostic_array().status[0]
        assert status.level == DiagnosticStatus.ERROR and status.name == "guard_probe: inputs"
        counts = diagnostic_counts(guard.diagnostic_array())["guard_probe: inputs"]
        assert counts["rejected /probe"] == 3 and counts["internal_errors /probe"] == 1
        assert counts["rejected_total"] == 3
        guard.rejected.clear()
        guard.errors.clear()
        assert guard.diagnostic_array().status[0].level == DiagnosticStatus.OK
    finally:
        node.destroy_node()


# --- arc_selector -------------------------------------------------------------------
def test_arc_selector_rejects_bad_input_and_answers_bad_costmaps_with_a_stop(context):
    from nerf_nav.nodes.arc_selector_node import ArcSelectorNode

    node = make(context, ArcSelectorNode, lockstep=True)
    try:
        node.cmd_pub, node.stamped_pub = Capture(), Capture()
        cb = callbacks(node)
        for msg in bad.bad_odometry(STAMP).values():
            cb["/odom"](msg)
        assert rejected(node, "/odom") == 3 and not node.odom
        goals = bad.bad_goals(STAMP)
        for name in ("goal NaN", "goal inf"):
            cb["/goal_pose"](goals[name])
        assert rejected(node, "/goal_pose") == 2 and node.goal_xy is None
        cb["/plan"](bad.bad_paths(STAMP)["path NaN waypoint"])
        assert rejected(node, "/plan") == 1
        for msg in bad.bad_grids(STAMP).values():
            cb["/global_costmap"](msg)
        assert rejected(node, "/global_costmap") == 3
        # a malformed local costmap: a stop for its frame at once (lockstep never waits for it)
        for stamp, msg in grids_at(10.0):
            cb["/local_costmap"](msg)
            assert stamp_key(node.stamped_pub.sent[-1].header.stamp) == stamp_key(stamp)
            assert node.stamped_pub.sent[-1].twist.linear.x == 0.0 and node.stamped_pub.sent[-1].twist.angular.z == 0.0
        assert rejected(node, "/local_costmap") == 3 and len(node.cmd_pub.sent) == 3
        assert not node.pending
        drive_timers(node)
        counts = diagnostic_counts(node.guard.diagnostic_array())["arc_selector: inputs"]
        assert counts["rejected_total"] == 12 and counts["internal_errors_total"] == 0
    finally:
        node.destroy_node()


def test_arc_selector_with_a_good_goal_then_a_nan_goal_stops(context):
    from nerf_nav.nodes.arc_selector_node import ArcSelectorNode

    node = make(context, ArcSelectorNode, lockstep=False, global_layer="none")
    try:
        node.cmd_pub, node.stamped_pub = Capture(), Capture()
        cb = callbacks(node)
        cb["/goal_pose"](bad.pose_stamped(60.0, 30.0, 0.0, STAMP))
        cb["/odom"](bad.odometry(STAMP, x=30.0, y=30.0))
        cb["/local_costmap"](bad.good_grid(STAMP, 40, 20, origin=(30.0, 10.0, 0.0), cost=0.0))
        assert node.cmd_pub.sent[-1].linear.x > 0  # drives toward the goal
        cb["/goal_pose"](bad.bad_goals(STAMP)["goal NaN"])
        assert node.goal_xy is None
        t2 = stamp_from_seconds(8.0)
        cb["/odom"](bad.odometry(t2, x=30.0, y=30.0))
        node.plan_wait_s = 0.0  # no goal: the frame is answered by the fallback, with a stop
        cb["/local_costmap"](bad.good_grid(t2, 40, 20, origin=(30.0, 10.0, 0.0), cost=0.0))
        drive_timers(node)
        assert stamp_key(node.stamped_pub.sent[-1].header.stamp) == stamp_key(t2)
        assert node.cmd_pub.sent[-1].linear.x == 0.0
    finally:
        node.destroy_node()


@pytest.mark.parametrize("params, field", [({"plan_wait_s": 0.0}, "plan_wait_s"),
                                           ({"plan_wait_s": math.nan}, "plan_wait_s")])
def test_arc_selector_rejects_bad_parameters_at_start_up(context, params, field):
    from nerf_nav.nodes.arc_selector_node import ArcSelectorNode

    with pytest.raises(ConfigError, match=field):
        make(context, ArcSelectorNode, **params)


# --- stereo_costmap -------------------------------------------------------------------
def _frame(node, stamp, left=None, right=None, infos=None, odom=None):
    cb = callbacks(node)
    left_info, right_info = infos or (bad.camera_info(stamp, "left"), bad.camera_info(stamp, "right"))
    cb["/odom"](odom or bad.odometry(stamp))
    cb["/stereo/left/camera_info"](left_info)
    cb["/stereo/right/camera_info"](right_info)
    cb["/stereo/left/image_rect"](left or bad.good_image(stamp))
    cb["/stereo/right/image_rect"](right or bad.good_image(stamp))


def test_stereo_costmap_answers_every_bad_frame_with_an_unknown_costmap(context):
    from nerf_nav.nodes.stereo_costmap_node import StereoCostmapNode

    node = make(context, StereoCostmapNode)
    try:
        node.pub = Capture()
        probes = []
        t = 20.0
        for name, image in bad.bad_images(stamp_from_seconds(t)).items():
            probes.append((name, stamp_from_seconds(t), {"left": image}))
            t += 1.0
        for name, pair in bad.bad_camera_info_pairs(stamp_from_seconds(t)).items():
            s = stamp_from_seconds(t)
            probes.append((name, s, {"infos": (bad.camera_info(s, "left", fx=pair[0].p[0]),
                                               bad.camera_info(s, "right", fx=pair[1].p[0],
                                                               baseline_m=0.0 if "baseline" in name else 0.3))}))
            t += 1.0
        for name in bad.bad_odometry(stamp_from_seconds(t)):
            s = stamp_from_seconds(t)
            probes.append((name, s, {"odom": bad.bad_odometry(s)[name]}))
            t += 1.0
        for name, stamp, parts in probes:
            if "left" in parts:
                parts["left"].header.stamp = stamp
            _frame(node, stamp, **parts)
            assert node.pub.sent, name
            answer = node.pub.sent[-1]
            assert stamp_key(answer.header.stamp) == stamp_key(stamp), name
            assert np.all(np.frombuffer(answer.data, dtype=np.int8) == -1), name
            assert all(math.isfinite(v) for v in (answer.info.origin.position.x, answer.info.origin.position.y))
        assert len(node.pub.sent) == len(probes) == node.unknown_frames
        assert node.guard.total == len(probes)
        assert rejected(node, "/odom") == 3 and rejected(node, "/stereo/left/image_rect") == 4
        assert rejected(node, "/stereo/camera_info") == 3
    finally:
        node.destroy_node()


# --- global_planner ----------------------------------------------------------------------
def test_global_planner_rejects_bad_input_and_goals_outside_its_map(context):
    from nerf_nav.nodes.global_planner_node import GlobalPlannerNode

    node = make(context, GlobalPlannerNode)
    try:
        node.pub = Capture()
        cb = callbacks(node)
        for msg in bad.bad_odometry(STAMP).values():
            cb["/odom"](msg)
        assert rejected(node, "/odom") == 3 and not node.poses
        grid = bad.good_grid(STAMP, 40, 60, origin=(0.0, 0.0, 0.0), cost=0.0)
        cb["/odom"](bad.odometry(STAMP, x=5.0, y=5.0))
        cb["/global_costmap"](grid)  # waits for the goal
        for msg in bad.bad_goals(STAMP).values():
            cb["/goal_pose"](msg)
        assert rejected(node, "/goal_pose") == 3 and node.goal_xy is None and not node.pub.sent
        cb["/goal_pose"](bad.pose_stamped(50.0, 30.0, 0.0, STAMP))
        assert node.pub.sent and node.pub.sent[-1].poses  # the waiting costmap planned
        n = len(node.pub.sent)
        for stamp, msg in grids_at(9.0):
            cb["/global_costmap"](msg)  # answered with the current path, for its stamp
            assert stamp_key(node.pub.sent[-1].header.stamp) == stamp_key(stamp)
        assert rejected(node, "/global_costmap") == 3 and len(node.pub.sent) == n + 3
        cb["/goal_pose"](bad.bad_goals(STAMP)["goal outside the map"])
        assert node.goal_xy is None  # a rejected goal clears the goal: nothing planned toward it
    finally:
        node.destroy_node()


def test_global_planner_answers_the_costmaps_it_can_no_longer_keep_waiting(context):
    from nerf_nav.nodes.global_planner_node import MAX_WAITING, GlobalPlannerNode

    node = make(context, GlobalPlannerNode)
    try:
        node.pub = Capture()
        cb = callbacks(node)
        cb["/goal_pose"](bad.pose_stamped(50.0, 30.0, 0.0, STAMP))
        stamps = [stamp_from_seconds(20.0 + k) for k in range(MAX_WAITING + 3)]
        for stamp in stamps:  # costmaps whose odometry never comes (a burst of probes)
            cb["/global_costmap"](bad.good_grid(stamp, 40, 60, origin=(0.0, 0.0, 0.0), cost=0.0))
        # the oldest 3 left the bounded queue, each answered with the current path for its stamp
        assert [stamp_key(m.header.stamp) for m in node.pub.sent] == [stamp_key(s) for s in stamps[:3]]
        assert len(node.waiting) == MAX_WAITING
        cb["/odom"](bad.odometry(stamps[-1], x=5.0, y=5.0))  # a waiting one gets its odometry: planned
        assert stamp_key(node.pub.sent[-1].header.stamp) == stamp_key(stamps[-1]) and node.pub.sent[-1].poses
    finally:
        node.destroy_node()


def test_global_planner_declares_a_walled_off_goal_unreachable_once(context):
    from nerf_nav.nodes.global_planner_node import GlobalPlannerNode

    node = make(context, GlobalPlannerNode, unreachable_after_replans=2)
    try:
        node.pub, node.unreachable_pub = Capture(), Capture()
        cb = callbacks(node)
        cb["/goal_pose"](bad.pose_stamped(50.0, 30.0, 0.0, STAMP))
        for k in range(4):
            stamp = stamp_from_seconds(10.0 + 2 * k)  # 2 s apart: every frame replans at 1 Hz
            grid = bad.good_grid(stamp, 40, 60, origin=(0.0, 0.0, 0.0), cost=0.0)
            data = np.asarray(grid.data, np.int8).reshape(40, 60)
            data[:, 30] = 100  # a lethal wall across the map between the rover and the goal
            grid.data = data.ravel().tolist()
            cb["/odom"](bad.odometry(stamp, x=5.0, y=5.0))
            cb["/global_costmap"](grid)
            assert stamp_key(node.pub.sent[-1].header.stamp) == stamp_key(stamp) and not node.pub.sent[-1].poses
        assert len(node.unreachable_pub.sent) == 1  # declared on the 2nd frame, once
        assert "unreachable" in node.unreachable_pub.sent[0].data
    finally:
        node.destroy_node()


@pytest.mark.parametrize("params, field", [({"max_rate_hz": 0.0}, "max_rate_hz"),
                                           ({"max_rate_hz": -1.0}, "max_rate_hz"),
                                           ({"replace_margin": -0.5}, "replace_margin"),
                                           ({"unreachable_after_replans": -1}, "unreachable_after_replans")])
def test_global_planner_rejects_bad_parameters_at_start_up(context, params, field):
    from nerf_nav.nodes.global_planner_node import GlobalPlannerNode

    with pytest.raises(ConfigError, match=field):
        make(context, GlobalPlannerNode, **params)


# --- costmap_updater ----------------------------------------------------------------------
def _render_response(w: int = 120, h: int = 80):
    from nerf_nav_msgs.srv import RenderTopDown

    from nerf_nav.nodes.conversions import array_to_image

    r = RenderTopDown.Response(success=True, camera_z_m=50.0)
    rng = np.random.default_rng(0)
    r.rgb = array_to_image(rng.integers(60, 200, (h, w, 3), dtype=np.uint8), STAMP, "map")
    r.depth = array_to_image(np.full((h, w), 49.0, np.float32) + rng.normal(0, 0.1, (h, w)).astype(np.float32),
                             STAMP, "map")
    r.info.resolution, r.info.width, r.info.height = 1.0, w, h
    return r


def _features_response(n: int, dim: int = 8):
    from nerf_nav_msgs.srv import GetTerrainFeatures

    rng = np.random.default_rng(1)
    phi = rng.uniform(0.1, 1.0, (n, dim)).astype(np.float32)
    return GetTerrainFeatures.Response(success=True, n_points=n, n_rays=dim // 4, feature_dim=dim,
                                       features=phi.ravel())


def test_costmap_updater_rejects_malformed_nerf_answers_and_bad_local_costmaps(context):
    from nerf_nav.nodes.costmap_updater_node import CostmapUpdaterNode

    node = make(context, CostmapUpdaterNode, region_m=TINY_REGION_M, method="krr_nerf", prior_calibration="none")
    try:
        node.pub, node.clusters_pub = Capture(), Capture()
        short = _render_response()
        short.rgb.data = short.rgb.data[:100]
        mismatched = _render_response()
        mismatched.depth = _render_response(60, 40).depth
        nan_origin = _render_response()
        nan_origin.info.origin.position.x = math.nan
        for response in (short, mismatched, nan_origin):
            node._on_response(response)
        assert node.core.prior is None and rejected(node, "/nerf/render_top_down response") == 3
        node._on_response(_render_response())
        assert node.core.prior is not None and node.core.prior.shape == (80, 120)
        n = int(np.prod(node.core.prior.shape))
        wrong_n = _features_response(n - 1)
        short_features = _features_response(n)
        short_features.features = short_features.features[:-3]
        nan_features = _features_response(n)
        values = np.asarray(nan_features.features)
        values[5] = math.nan
        nan_features.features = values
        for response in (wrong_n, short_features, nan_features):
            node._on_response(response)  # the reshape of a malformed answer used to kill the node
        assert node.core.features is None and rejected(node, "/nerf/get_features response") == 3
        node._on_response(_features_response(n))
        assert node.core.features is not None and node.core.features.shape[:2] == (80, 120)
        node._finish_init()
        assert node.core.ready and len(node.pub.sent) == 1
        cb = callbacks(node)
        for stamp, msg in grids_at(3.0):
            cb["/local_costmap"](msg)  # rejected, answered with the current map for its frame
            assert stamp_key(node.pub.sent[-1].header.stamp) == stamp_key(stamp)
        assert rejected(node, "/local_costmap") == 3 and len(node.pub.sent) == 4
        cb["/local_costmap"](bad.good_grid(stamp_from_seconds(9.0)))
        assert len(node.pub.sent) == 5 and node.guard.errors == {}
    finally:
        node.destroy_node()



def test_costmap_updater_oracle_publishes_the_simulators_true_costmap(context):
    """Method 'oracle': the true costmap comes from sim_node's /sim/true_costmap and the
    published global costmap is the world's ground truth on the OccupancyGrid scale."""
    from nerf_nav.nodes.costmap_updater_node import CostmapUpdaterNode
    from nerf_nav.nodes.sim_node import SimNode
    from nerf_nav.planning.occupancy import cost_to_occupancy
    from nerf_nav.sim.scenario import load_scenario
    from nerf_nav.sim.world import World

    sim = make(context, SimNode, scenario_path=str(scenario_path("tiny.yaml")))
    try:
        sim.truth_pub = Capture()
        sim.publish_true_costmap()
        truth_msg = sim.truth_pub.sent[0]
    finally:
        sim.destroy_node()
    assert stamp_key(truth_msg.header.stamp) == (0, 0) and truth_msg.header.frame_id == "map"
    node = make(context, CostmapUpdaterNode, region_m=TINY_REGION_M, method="oracle")
    try:
        node.pub, node.clusters_pub = Capture(), Capture()
        node._on_response(_render_response())
        node._on_response(_features_response(int(np.prod(node.core.prior.shape))))
        node.step_init()
        assert node.core.next_step() == "truth" and not node.core.ready and not node.pub.sent  # waits for it
        callbacks(node)["/sim/true_costmap"](truth_msg)
        node.step_init()
        assert node.core.ready and len(node.pub.sent) == 1
        truth = World.from_scenario(load_scenario(scenario_path("tiny.yaml"))).ground_truth(1.0)
        expected = cost_to_occupancy(np.minimum(truth.cost, 10.0).astype(np.float32), 10.0)
        assert np.array_equal(np.frombuffer(node.pub.sent[0].data, dtype=np.int8).reshape(80, 120), expected)
    finally:
        node.destroy_node()


def test_costmap_updater_needs_a_region(context):
    from nerf_nav.errors import NerfNavError
    from nerf_nav.nodes.costmap_updater_node import CostmapUpdaterNode

    with pytest.raises(NerfNavError, match="region_m"):
        make(context, CostmapUpdaterNode)
    with pytest.raises(NerfNavError, match="region_m"):
        make(context, CostmapUpdaterNode, region_m=[0.0, 0.0, -1.0, 80.0])

# --- nerf_server -------------------------------------------------------------------------
def test_nerf_server_answers_every_bad_request_with_a_failure(context):
    from nerf_nav_msgs.srv import GetTerrainFeatures, RenderTopDown

    from nerf_nav.nodes.nerf_server_node import NerfServerNode

    node = make(context, NerfServerNode, map_path=str(tiny_map_path()), max_points=1000)
    try:
        srv = services(node)
        for name, request in bad.bad_feature_requests(max_points=1000).items():
            response = srv["/nerf/get_features"](request, GetTerrainFeatures.Response())
            assert not response.success and response.message, name
        for name, request in bad.bad_render_requests().items():
            response = srv["/nerf/render_top_down"](request, RenderTopDown.Response())
            assert not response.success and response.message, name
        assert rejected(node, "/nerf/get_features") == 4 and rejected(node, "/nerf/render_top_down") == 5
        assert node.guard.errors == {}
        ok = srv["/nerf/get_features"](GetTerrainFeatures.Request(x_m=[50.0], y_m=[40.0]), GetTerrainFeatures.Response())
        assert ok.success and ok.n_points == 1
    finally:
        node.destroy_node()


# --- sim_node ---------------------------------------------------------------------------
@pytest.mark.parametrize("goal", ["goal NaN", "goal inf", "goal outside the map"])
def test_sim_node_ends_the_run_on_a_rejected_goal(context, goal):
    from nerf_nav_msgs.msg import RoverStatus

    from nerf_nav.nodes.sim_node import SimNode

    node = make(context, SimNode, scenario_path=str(scenario_path("tiny.yaml")))
    try:
        node.status_pub = Capture()
        cb = callbacks(node)
        cb["/goal_pose"](bad.bad_goals(STAMP)[goal])
        assert rejected(node, "/goal_pose") == 1 and not node.loop.started
        status = node.status_pub.sent[-1]
        assert status.state == getattr(RoverStatus, "STATE_REJECTED_GOAL", 5)
        assert status.message.startswith("rejected_goal:") and status.frames == 0
        cb["/goal_pose"](bad.pose_stamped(95.0, 40.0, 0.0, STAMP))  # the run has ended: no start
        assert not node.loop.started and node.loop.awaiting is None
        node.loop.sent_wall_s = -1e9
        drive_timers(node)  # the terminal status is repeated for late listeners
        assert node.status_pub.sent[-1].state == status.state
    finally:
        node.destroy_node()


def test_sim_node_ends_the_run_when_the_planner_proves_the_goal_unreachable(context):
    from nerf_nav_msgs.msg import RoverStatus
    from std_msgs.msg import String

    from nerf_nav.nodes.sim_node import SimNode

    node = make(context, SimNode, scenario_path=str(scenario_path("tiny.yaml")), lockstep=False)
    try:
        node.status_pub = Capture()
        cb = callbacks(node)
        cb["/goal_unreachable"](String(data="before the start"))  # no run yet: nothing to end
        assert node.loop.rejected_goal is None
        cb["/goal_pose"](bad.pose_stamped(95.0, 40.0, 0.0, STAMP))
        assert node.loop.started
        cb["/goal_unreachable"](String(data=""))
        assert rejected(node, "/goal_unreachable") == 1 and node.loop.rejected_goal is None
        cb["/goal_unreachable"](String(data="goal (95.00, 40.00) unreachable: no path"))
        status = node.status_pub.sent[-1]
        assert status.state == getattr(RoverStatus, "STATE_REJECTED_GOAL", 5)
        assert status.message == "rejected_goal: goal (95.00, 40.00) unreachable: no path"
    finally:
        node.destroy_node()


def test_sim_node_rejects_bad_costmaps_and_commands(context):
    from nerf_nav.nodes.sim_node import SimNode

    node = make(context, SimNode, scenario_path=str(scenario_path("tiny.yaml")), lockstep=False)
    try:
        cb = callbacks(node)
        for msg in bad.bad_grids(STAMP).values():
            cb["/local_costmap"](msg)
        assert rejected(node, "/local_costmap") == 3 and node.local_costmap is None
        cb["/cmd_vel"](bad.bad_twists(STAMP)["twist NaN"])
        assert rejected(node, "/cmd_vel") == 1 and node.guard.errors == {}
    finally:
        node.destroy_node()


@pytest.mark.parametrize("params, field", [({"replan_period_s": 0.0}, "replan_period_s"),
                                           ({"lockstep_timeout_s": -1.0}, "lockstep_timeout_s")])
def test_sim_node_rejects_bad_parameters_at_start_up(context, params, field):
    from nerf_nav.nodes.sim_node import SimNode

    with pytest.raises(ConfigError, match=field):
        make(context, SimNode, scenario_path=str(scenario_path("tiny.yaml")), **params)


# --- recorder -----------------------------------------------------------------------------
def test_recorder_refuses_unknown_topics_and_drains_what_is_queued(context, tmp_path):
    from nerf_nav.nodes.recorder_node import RecorderNode

    with pytest.raises(ConfigError, match="/not_a_topic"):
        make(context, RecorderNode, bag_path=str(tmp_path / "bag_a"), topics=["/odom", "/not_a_topic"])
    node = make(context, RecorderNode, bag_path=str(tmp_path / "bag_b"), topics=["/odom"])
    try:
        cb = callbacks(node)
        cb["/odom"](b"\x00\x01 not cdr")  # raw: written as received (the bag keeps what was sent)
        assert node.writer.counts["/odom"] == 1 and node.guard.total == 0

        class Idle:
            def spin_once(self, timeout_sec=None):
                pass
        assert node.drain(Idle()) == 0  # nothing queued: returns after drain_quiet_s
    finally:
        node.destroy_node()
