"""Each planning node alone in an isolated domain, fed synthetic messages ."""
from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path

from nerf_nav.launch.graph import node_argv
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import (
    array_to_image, camera_info_msg, grid_to_occupancy, path_msg, pose_stamped, quaternion_from_yaw,
    stamp_from_seconds,
)
from nerf_nav.paths import scenario_path
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.occupancy import cost_to_occupancy
from support.maps import BUILD_TIMEOUT_S, tiny_map_path
from support.ros_graph import poll_until, wait_matched, wait_until
from support.stereo_feed import stereo_feed


@pytest.fixture(scope="module")
def tiny_map():
    """The tiny NeRF map (built once, ~1 min, if missing: within BUILD_TIMEOUT_S)."""
    return tiny_map_path()


def _start(ros_graph, name: str, params: dict):
    return ros_graph.start_python(name, node_argv(name, params, ros_graph.log_dir / "params"))


def _odom(x: float, y: float, yaw: float, t_s: float) -> Odometry:
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp_from_seconds(t_s), "map", "base_link"
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation = quaternion_from_yaw(yaw)
    return msg


def _grid_msg(data: np.ndarray, t_s: float, origin=(0.0, 0.0, 0.0)) -> OccupancyGrid:
    grid = Grid2D(data.astype(np.float32), 1.0, *origin)
    return grid_to_occupancy(grid, cost_to_occupancy(grid.data, 10.0), stamp_from_seconds(t_s))


@pytest.mark.timeout(BUILD_TIMEOUT_S + 120 + 7 * 30 + 30)  # the map (first user builds it) + its waits
def test_nerf_server_round_trip_and_bad_requests(ros_graph, test_node, tiny_map):
    from nerf_nav_msgs.srv import GetTerrainFeatures, RenderTopDown

    _start(ros_graph, "nerf_server", {"map_path": str(tiny_map)})
    feats = test_node.create_client(GetTerrainFeatures, "/nerf/get_features")
    render = test_node.create_client(RenderTopDown, "/nerf/render_top_down")
    wait_until(lambda: feats.service_is_ready() and render.service_is_ready() or (ros_graph.assert_alive() or False),
               120, test_node.spin, "nerf_server services")

    def call(client, request):
        future = client.call_async(request)
        wait_until(future.done, 30, test_node.spin, "a response")
        return future.result()

    ok = call(feats, GetTerrainFeatures.Request(x_m=[20.0, 60.0, 100.0], y_m=[20.0, 40.0, 60.0]))
    assert ok.success and ok.n_points == 3 and ok.feature_dim == 4 * ok.n_rays
    phi = np.asarray(ok.features, dtype=np.float32).reshape(3, ok.feature_dim)
    rays = phi.reshape(3, ok.n_rays, 4)
    assert np.all((rays[..., :3] >= 0) & (rays[..., :3] <= 1)) and np.all(rays[..., 3] > 0)  # rgb, depth [m]
    outside = call(feats, GetTerrainFeatures.Request(x_m=[500.0], y_m=[40.0]))
    assert not outside.success and outside.message
    mismatch = call(feats, GetTerrainFeatures.Request(x_m=[1.0, 2.0], y_m=[1.0]))
    assert not mismatch.success and "y_m" in mismatch.message
    nan = call(feats, GetTerrainFeatures.Request(x_m=[float("nan")], y_m=[1.0]))
    assert not nan.success
    top = call(render, RenderTopDown.Request(x_min_m=10.0, y_min_m=20.0, x_max_m=30.0, y_max_m=30.0, resolution_m=0.5))
    assert top.success and (top.rgb.width, top.rgb.height) == (40, 20) and top.rgb.encoding == "rgb8"
    assert top.depth.encoding == "32FC1" and top.info.origin.position.x == 10.0
    huge = call(render, RenderTopDown.Request(x_min_m=0.0, y_min_m=0.0, x_max_m=120.0, y_max_m=80.0,
                                              resolution_m=0.01))
    assert not huge.success and "max_pixels" in huge.message


def test_nerf_server_missing_map_exits_with_clear_error(ros_graph, tmp_path):
    child = _start(ros_graph, "nerf_server", {"map_path": str(tmp_path / "nope.nerfmap")})
    code = child.proc.wait(timeout=120)
    assert code == 1
    log = child.log_tail()
    assert "nope.nerfmap" in log and "Traceback" not in log


def _planner_io(ros_graph, test_node):
    """The global planner's topics, matched: (plans received, /global_costmap, /odom and /goal_pose publishers)."""
    plans = []
    plan_sub = test_node.create_subscription(Path, "/plan", plans.append, qos.LATCHED)
    costmap_pub = test_node.create_publisher(OccupancyGrid, "/global_costmap", qos.LATCHED)
    odom_pub = test_node.create_publisher(Odometry, "/odom", qos.RELIABLE)
    goal_pub = test_node.create_publisher(PoseStamped, "/goal_pose", qos.LATCHED)
    wait_matched(test_node, [costmap_pub, odom_pub, goal_pub], [plan_sub], 120, ros_graph)
    return plans, costmap_pub, odom_pub, goal_pub


def test_global_planner_routes_through_the_gap_and_fails_cleanly(ros_graph, test_node):
    _start(ros_graph, "global_planner", {})
    plans, costmap_pub, odom_pub, goal_pub = _planner_io(ros_graph, test_node)
    data = np.zeros((30, 50), np.float32)
    data[:, 25] = 10.0  # a lethal wall across x = 25..26 m ...
    data[24:27, 25] = 0.0  # ... with a gap at y = 24..27 m
    goal_pub.publish(pose_stamped(45.5, 5.5, 0.0, stamp_from_seconds(1.0)))
    for _ in range(10):
        test_node.spin(0.05)
    # the frame's costmap before its odometry (a planner that subscribed late): it waits for
    # the pose of that frame instead of dropping the frame
    costmap_pub.publish(_grid_msg(data, 1.0))
    for _ in range(10):
        test_node.spin(0.05)
    assert not plans
    odom_pub.publish(_odom(5.5, 5.5, 0.0, 1.0))
    wait_until(lambda: any(p.poses for p in plans), 60, test_node.spin, "a plan")
    plan = [p for p in plans if p.poses][-1]
    assert plan.header.frame_id == "map" and plan.header.stamp == stamp_from_seconds(1.0)
    xy = np.array([[q.pose.position.x, q.pose.position.y] for q in plan.poses])
    assert np.allclose(xy[0], [5.5, 5.5]) and np.allclose(xy[-1], [45.5, 5.5])
    crossing = xy[np.argmin(np.abs(xy[:, 0] - 25.5))]
    assert 23.0 <= crossing[1] <= 28.0  # through the gap
    # close the gap: no path -> an empty Path with this costmap's stamp, node alive
    data[24:27, 25] = 10.0
    odom_pub.publish(_odom(5.5, 5.5, 0.0, 3.0))
    costmap_pub.publish(_grid_msg(data, 3.0))
    wait_until(lambda: plans[-1].header.stamp == stamp_from_seconds(3.0), 60, test_node.spin, "the answer")
    assert not plans[-1].poses
    ros_graph.assert_alive()


@pytest.mark.timeout(120 + 2 * 60 + 30)
def test_global_planner_blocks_the_way_ahead_of_a_rover_that_makes_no_progress(ros_graph, test_node):
    child = _start(ros_graph, "global_planner", {"progress_timeout_s": 6.0, "progress_radius_m": 3.0,
                                                 "max_rate_hz": 0.01})  # no replan but the block's
    plans, costmap_pub, odom_pub, goal_pub = _planner_io(ros_graph, test_node)
    data = np.zeros((30, 50), np.float32)
    data[:, 25] = 9.0  # a costly, passable band across the site
    goal_pub.publish(pose_stamped(45.5, 15.5, 0.0, stamp_from_seconds(1.0)))

    def crossing_y(t_s: float) -> float:
        """Publish frame t_s with the rover stalled before the band; the y of its plan at the band."""
        odom_pub.publish(_odom(20.5, 15.5, 0.0, t_s))
        costmap_pub.publish(_grid_msg(data, t_s))
        wait_until(lambda: plans and plans[-1].header.stamp == stamp_from_seconds(t_s), 60, test_node.spin,
                   f"the plan of frame {t_s:g}")
        xy = np.array([[q.pose.position.x, q.pose.position.y] for q in plans[-1].poses])
        return float(xy[np.argmin(np.abs(xy[:, 0] - 25.5)), 1])

    before = [crossing_y(t) for t in (1.0, 3.0, 5.0)]
    after = [crossing_y(t) for t in (7.0, 9.0)]  # 6 s within 3 m: the way ahead is blocked
    assert all(abs(y - 15.5) < 1.5 for y in before) and all(abs(y - 15.5) > 3.0 for y in after), (before, after)
    assert poll_until(lambda: "no progress" in child.log_tail(200), 30), child.log_tail()
    ros_graph.assert_alive()


@pytest.mark.parametrize("name, params, field", [
    ("global_planner", {"max_rate_hz": 0.0}, "max_rate_hz"),
    ("arc_selector", {"plan_wait_s": -1.0}, "plan_wait_s"),
])
def test_bad_rate_parameter_is_a_clear_start_up_error(ros_graph, name, params, field):
    child = _start(ros_graph, name, params)
    code = child.proc.wait(timeout=120)
    log = child.log_tail()
    assert code == 1, log
    assert field in log and "must be a finite number > 0" in log and "Traceback" not in log


def test_arc_selector_turns_away_from_lethal_cells_toward_the_goal(ros_graph, test_node):
    _start(ros_graph, "arc_selector", {"lockstep": False})
    cmds, stamped = [], []
    cmd_sub = test_node.create_subscription(Twist, "/cmd_vel", cmds.append, qos.RELIABLE)
    stamped_sub = test_node.create_subscription(TwistStamped, "/cmd_vel_stamped", stamped.append, qos.RELIABLE)
    local_pub = test_node.create_publisher(OccupancyGrid, "/local_costmap", qos.LOCAL_COSTMAP)
    plan_pub = test_node.create_publisher(Path, "/plan", qos.LATCHED)
    odom_pub = test_node.create_publisher(Odometry, "/odom", qos.RELIABLE)
    goal_pub = test_node.create_publisher(PoseStamped, "/goal_pose", qos.LATCHED)
    # every endpoint matched: nothing below is lost to discovery on a loaded machine
    wait_matched(test_node, [local_pub, plan_pub, odom_pub, goal_pub], [cmd_sub, stamped_sub], 120, ros_graph)
    # rover at (0, 0) heading east; goal and plan up to the north-east; lethal block straight ahead
    data = np.zeros((40, 20), np.float32)  # base-frame layout: 20 m ahead x 40 m across
    data[18:22, 9:14] = 10.0  # lethal 9-14 m ahead, |y| < 2 m: blocks the straight arcs only
    # The costmap first: the selector holds it until the goal and its frame's odometry (same
    # stamp) are there, whatever order they arrive in, so the answer uses this pose.
    local_pub.publish(_grid_msg(data, 2.0, origin=(0.0, -20.0, 0.0)))
    plan_pub.publish(path_msg(np.array([[0.0, 0.0], [10.0, 10.0], [40.0, 40.0]]), None, stamp_from_seconds(2.0)))
    odom_pub.publish(_odom(0.0, 0.0, 0.0, 1.0))  # another frame's pose: not used for frame 2
    goal_pub.publish(pose_stamped(40.0, 40.0, 0.0, stamp_from_seconds(0.0)))
    for _ in range(10):
        test_node.spin(0.05)
    assert not stamped, "answered before its frame's odometry came"
    odom_pub.publish(_odom(0.0, 0.0, 0.0, 2.0))
    wait_until(lambda: cmds and stamped or (ros_graph.assert_alive() or False), 60, test_node.spin, "a command")
    assert stamped[-1].header.stamp == stamp_from_seconds(2.0)
    assert cmds[-1].linear.x > 0 and cmds[-1].angular.z > 0.05  # drives on, turning left (north)
    # a wall of lethal cells across the whole fan: no admissible arc -> turn in place toward the goal
    data[:, 4:8] = 10.0
    odom_pub.publish(_odom(0.0, 0.0, 0.0, 4.0))
    local_pub.publish(_grid_msg(data, 4.0, origin=(0.0, -20.0, 0.0)))
    wait_until(lambda: stamped[-1].header.stamp == stamp_from_seconds(4.0), 60, test_node.spin, "the next command")
    assert cmds[-1].linear.x == 0.0 and cmds[-1].angular.z > 0
    # a malformed costmap (short data) is answered at once with a stop for its frame
    bad = _grid_msg(data, 6.0, origin=(0.0, -20.0, 0.0))
    bad.data = bad.data[:10]
    local_pub.publish(bad)
    wait_until(lambda: stamped[-1].header.stamp == stamp_from_seconds(6.0), 5, test_node.spin, "the stop")
    assert (stamped[-1].twist.linear.x, stamped[-1].twist.angular.z) == (0.0, 0.0)
    ros_graph.assert_alive()


def test_stereo_costmap_publishes_grid_in_map_and_rejects_bad_frames(ros_graph, test_node):
    _start(ros_graph, "stereo_costmap", {})
    feed = stereo_feed(test_node)
    grids, grid_sub, pubs, infos, odom_pub, frame = (
        feed.grids, feed.grid_sub, feed.pubs, feed.infos, feed.odom_pub, feed.frame)
    x, y, _, yaw, _, _ = frame.pose

    def send(t_s: float, right_rgb: np.ndarray) -> None:
        stamp = stamp_from_seconds(t_s)
        odom = _odom(x, y, yaw, t_s)
        odom_pub.publish(odom)
        for side, info in (("left", frame.left_info), ("right", frame.right_info)):
            infos[side].publish(camera_info_msg(info, stamp, info["frame_id"]))
        pubs["left"].publish(array_to_image(frame.left_rgb, stamp, "stereo_left_optical"))
        pubs["right"].publish(array_to_image(right_rgb, stamp, "stereo_right_optical"))

    def send_until_costmap(t_s: float, right_rgb: np.ndarray | None = None) -> OccupancyGrid:
        # best-effort images: resend the same stamp if nothing comes back (a loaded machine loses frames)
        stamp = stamp_from_seconds(t_s)
        for _ in range(6):
            send(t_s, frame.right_rgb if right_rgb is None else right_rgb)
            if poll_until(lambda: any(g.header.stamp == stamp for g in grids), 10, test_node.spin):
                return next(g for g in grids if g.header.stamp == stamp)
            ros_graph.assert_alive()
        raise AssertionError(f"no local costmap for the frame stamped {t_s} s")

    wait_matched(test_node, [*pubs.values(), *infos.values(), odom_pub], [grid_sub], 90, ros_graph)
    g = send_until_costmap(2.0)
    assert g.header.stamp == stamp_from_seconds(2.0) and g.header.frame_id == "map"
    assert (g.info.resolution, g.info.width, g.info.height) == (1.0, 20, 40)  # 20 m ahead x 40 m across
    # origin = the grid corner 20 m to the rover's right, with the rover's yaw
    ox = x + 20.0 * math.sin(yaw)
    oy = y - 20.0 * math.cos(yaw)
    assert abs(g.info.origin.position.x - ox) < 1e-6 and abs(g.info.origin.position.y - oy) < 1e-6
    values = np.frombuffer(g.data, dtype=np.int8)
    assert (values >= 0).sum() > 20 and set(np.unique(values)) <= set(range(-1, 101))
    # Mismatched size: rejected with a warning naming the reason, and still answered (lockstep):
    # an all-unknown costmap with the frame's stamp, at the last good pose.
    bad = send_until_costmap(3.0, frame.right_rgb[:, :-8])
    assert np.all(np.frombuffer(bad.data, dtype=np.int8) == -1)
    assert (bad.info.width, bad.info.height) == (20, 40)
    assert abs(bad.info.origin.position.x - ox) < 1e-6 and abs(bad.info.origin.position.y - oy) < 1e-6
    log = ros_graph.children[0]
    wait_until(lambda: "frame rejected" in log.log_tail(), 10, test_node.spin, "the rejection warning")
    good = send_until_costmap(4.0)
    assert (np.frombuffer(good.data, dtype=np.int8) >= 0).sum() > 20
    ros_graph.assert_alive()


@pytest.mark.timeout(BUILD_TIMEOUT_S + 240 + 60 + 30)
# krr_nerf: the per-cluster KRR, whose restriction to the observed clusters is checked
# (krr_nerf's shared regression spreads over every cluster by design, unit-tested in its core)
@pytest.mark.parametrize("method", ["krr_nerf", "none"])
def test_costmap_updater_spreads_observations_or_not(ros_graph, test_node, tiny_map, method):
    _start(ros_graph, "nerf_server", {"map_path": str(tiny_map)})
    # calibration off: it lifts every unseen cell on purpose (unit-tested), which would hide the
    # cluster restriction checked here
    _start(ros_graph, "costmap_updater", {"method": method, "region_m": [0.0, 0.0, 120.0, 80.0],  # tiny.yaml's
                                          "prior_calibration": "none"})
    grids, clusters = [], []
    grid_sub = test_node.create_subscription(OccupancyGrid, "/global_costmap", grids.append, qos.LATCHED)
    test_node.create_subscription(OccupancyGrid, "/global_costmap/clusters", clusters.append, qos.LATCHED)
    local_pub = test_node.create_publisher(OccupancyGrid, "/local_costmap", qos.LOCAL_COSTMAP)
    wait_until(lambda: grids and clusters or (ros_graph.assert_alive() or False), 240, test_node.spin,
               "the prior costmap and the clusters")
    # the volatile observation must not be lost to discovery on a loaded machine
    wait_matched(test_node, [local_pub], [grid_sub], 120, ros_graph)
    prior = grids[0]
    assert prior.header.frame_id == "map" and (prior.info.width, prior.info.height, prior.info.resolution) == (120, 80, 1.0)
    prior_values = np.frombuffer(prior.data, dtype=np.int8).reshape(80, 120).astype(int)
    assert prior_values.max() <= 2  # the intensity prior is cheap everywhere
    # a 10 m x 10 m observation of cost 6 at x 30..40, y 30..40 (map-aligned local grid)
    local = np.full((10, 10), 6.0, np.float32)
    local_pub.publish(_grid_msg(local, 5.0, origin=(30.0, 30.0, 0.0)))
    wait_until(lambda: grids[-1].header.stamp == stamp_from_seconds(5.0), 60, test_node.spin, "the update")
    after = np.frombuffer(grids[-1].data, dtype=np.int8).reshape(80, 120).astype(int)
    if method == "none":
        assert np.array_equal(after, prior_values)  # the baseline never changes its map
    else:
        assert np.all(after[30:40, 30:40] == 60)  # observed cells take the observed cost
        labels = np.frombuffer(clusters[0].data, dtype=np.int8).reshape(80, 120)
        touched = np.unique(labels[30:40, 30:40])
        spread = np.isin(labels, touched)
        spread[30:40, 30:40] = False
        assert (after[spread] > prior_values[spread]).mean() > 0.5  # raised beyond the field of view
        assert np.array_equal(after[~np.isin(labels, touched)], prior_values[~np.isin(labels, touched)])
