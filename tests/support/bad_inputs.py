"""Malformed messages and service requests, by type: the probes of the bad-input tests
(tests/unit/nodes/test_node_callbacks.py drives node callbacks with them in-process,
tests/system/test_bad_input.py sends them over a live graph; docs/robustness.md lists them).

Every builder takes the stamp to give the message, so a probe never shares a stamp with a
real sensor frame unless the test wants it to.
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from sensor_msgs.msg import CameraInfo, Image

from nerf_nav.nodes.conversions import (
    array_to_image, camera_info_msg, grid_to_occupancy, path_msg, pose_stamped, quaternion_from_yaw,
)
from nerf_nav.planning.grid import Grid2D

NAN, INF = math.nan, math.inf


def good_image(stamp, width: int = 32, height: int = 24) -> Image:
    return array_to_image(np.full((height, width, 3), 128, np.uint8), stamp, "stereo_left_optical")


def bad_images(stamp) -> dict[str, Image]:
    """Image probes: wrong encoding, short data, huge dimensions, wrong step."""
    wrong_encoding = good_image(stamp)
    wrong_encoding.encoding = "yuv422"
    short = good_image(stamp)
    short.data = short.data[: len(short.data) // 2]
    huge = good_image(stamp)
    huge.width, huge.height, huge.step = 1_000_000, 1_000_000, 3_000_000
    wrong_step = good_image(stamp)
    wrong_step.step = wrong_step.width  # < 3 * width for rgb8
    return {"image wrong encoding": wrong_encoding, "image short data": short,
            "image huge dimensions": huge, "image wrong step": wrong_step}


def camera_info(stamp, side: str, fx: float = 200.0, baseline_m: float = 0.3, width: int = 32,
                height: int = 24) -> CameraInfo:
    tx = 0.0 if side == "left" else -fx * baseline_m
    info = {"width": width, "height": height, "K": [[fx, 0, width / 2], [0, fx, height / 2], [0, 0, 1]],
            "P": [[fx, 0, width / 2, tx], [0, fx, height / 2, 0], [0, 0, 1, 0]]}
    return camera_info_msg(info, stamp, f"stereo_{side}_optical")


def bad_camera_info_pairs(stamp) -> dict[str, tuple[CameraInfo, CameraInfo]]:
    """CameraInfo probes (left, right): zero or NaN focal length, zero baseline."""
    return {"camera_info zero focal length": (camera_info(stamp, "left", fx=0.0), camera_info(stamp, "right", fx=0.0)),
            "camera_info NaN focal length": (camera_info(stamp, "left", fx=NAN), camera_info(stamp, "right", fx=NAN)),
            "camera_info zero baseline": (camera_info(stamp, "left", baseline_m=0.0),
                                          camera_info(stamp, "right", baseline_m=0.0))}


def good_grid(stamp, h: int = 10, w: int = 10, origin=(30.0, 30.0, 0.0), cost: float = 2.0) -> OccupancyGrid:
    grid = Grid2D(np.full((h, w), cost, np.float32), 1.0, *origin)
    return grid_to_occupancy(grid, np.full((h, w), int(cost * 10), np.int8), stamp)


def bad_grids(stamp) -> dict[str, OccupancyGrid]:
    """OccupancyGrid probes: short data, zero resolution, NaN origin."""
    short = good_grid(stamp)
    short.data = short.data[:7]
    zero_res = good_grid(stamp)
    zero_res.info.resolution = 0.0
    nan_origin = good_grid(stamp)
    nan_origin.info.origin.position.x = NAN
    return {"grid short data": short, "grid zero resolution": zero_res, "grid NaN origin": nan_origin}


def odometry(stamp, x: float = 30.0, y: float = 40.0, yaw: float = 0.0) -> Odometry:
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, "map", "base_link"
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation = quaternion_from_yaw(yaw)
    return msg


def bad_odometry(stamp) -> dict[str, Odometry]:
    """Odometry probes: NaN and inf position, NaN orientation."""
    nan_orientation = odometry(stamp)
    nan_orientation.pose.pose.orientation.z = NAN
    return {"odometry NaN x": odometry(stamp, x=NAN), "odometry inf y": odometry(stamp, y=INF),
            "odometry NaN orientation": nan_orientation}


def bad_goals(stamp) -> dict[str, PoseStamped]:
    """Goal probes: NaN, inf, outside the map."""
    return {"goal NaN": pose_stamped(NAN, 40.0, 0.0, stamp), "goal inf": pose_stamped(95.0, INF, 0.0, stamp),
            "goal outside the map": pose_stamped(5000.0, 40.0, 0.0, stamp)}


def bad_paths(stamp) -> dict[str, Path]:
    msg = path_msg(np.array([[0.0, 0.0], [10.0, 10.0]]), None, stamp)
    msg.poses[1].pose.position.x = NAN
    return {"path NaN waypoint": msg}


def bad_twists(stamp) -> dict[str, Twist | TwistStamped]:
    twist = Twist()
    twist.linear.x = NAN
    stamped = TwistStamped()
    stamped.header.stamp = stamp
    stamped.twist.angular.z = INF
    return {"twist NaN": twist, "twist_stamped inf": stamped}


def bad_feature_requests(max_points: int = 65536):
    """GetTerrainFeatures probes: mismatched lengths, NaN, inf, a batch over max_points."""
    from nerf_nav_msgs.srv import GetTerrainFeatures

    n = max_points + 1
    return {"features mismatched lengths": GetTerrainFeatures.Request(x_m=[1.0, 2.0], y_m=[1.0]),
            "features NaN": GetTerrainFeatures.Request(x_m=[NAN], y_m=[1.0]),
            "features inf": GetTerrainFeatures.Request(x_m=[10.0], y_m=[INF]),
            "features huge batch": GetTerrainFeatures.Request(x_m=[10.0] * n, y_m=[10.0] * n)}


def bad_render_requests():
    """RenderTopDown probes: NaN and inf bounds, zero or NaN resolution, a huge region."""
    from nerf_nav_msgs.srv import RenderTopDown

    def req(**kw):
        base = dict(x_min_m=10.0, y_min_m=10.0, x_max_m=30.0, y_max_m=30.0, resolution_m=1.0)
        return RenderTopDown.Request(**{**base, **kw})
    return {"render NaN bound": req(x_min_m=NAN), "render inf bound": req(x_max_m=INF),
            "render zero resolution": req(resolution_m=0.0), "render NaN resolution": req(resolution_m=NAN),
            "render huge region": req(x_min_m=-1e300, x_max_m=1e300, resolution_m=1e-300)}
