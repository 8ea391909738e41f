"""Pure message <-> array conversions used by the node shells (no node state).

Keeping them here keeps each node file short, and lets the unit tests check the
frame/unit handling of every conversion without a running graph.
"""
from __future__ import annotations

import array
import math

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Pose, PoseStamped, Quaternion
from nav_msgs.msg import OccupancyGrid, Path
from sensor_msgs.msg import CameraInfo, Image

from nerf_nav.errors import InputError

MAP_FRAME = "map"
BASE_FRAME = "base_link"


# --- time -----------------------------------------------------------------
def stamp_from_seconds(t_s: float) -> Time:
    # Round once in integer nanoseconds so 2.9999999996 s becomes (3, 0), not (2, 0).
    ns = int(round(t_s * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def seconds_from_stamp(stamp: Time) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def stamp_key(stamp: Time) -> tuple[int, int]:
    """Exact, hashable identity of a stamp (lockstep frame id)."""
    return (int(stamp.sec), int(stamp.nanosec))


# --- orientation ----------------------------------------------------------
def quaternion_from_yaw(yaw_rad: float) -> Quaternion:
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw_rad / 2.0), w=math.cos(yaw_rad / 2.0))


def quaternion_from_rpy(roll: float, pitch: float, yaw: float) -> Quaternion:
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return Quaternion(x=sr * cp * cy - cr * sp * sy, y=cr * sp * cy + sr * cp * sy,
                      z=cr * cp * sy - sr * sp * cy, w=cr * cp * cy + sr * sp * sy)


def yaw_from_quaternion(q: Quaternion) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def pose2d_from_pose(pose: Pose) -> tuple[float, float, float]:
    """(x [m], y [m], yaw [rad]) of a Pose in map."""
    return (pose.position.x, pose.position.y, yaw_from_quaternion(pose.orientation))


# --- images ---------------------------------------------------------------
_CHANNELS = {"rgb8": 3, "bgr8": 3, "mono8": 1}


def image_to_array(msg: Image) -> np.ndarray:
    """rgb8/bgr8 -> (H,W,3) uint8 RGB; mono8 -> (H,W) uint8. InputError otherwise."""
    if msg.encoding not in _CHANNELS:
        raise InputError(f"unsupported image encoding {msg.encoding!r} (want rgb8, bgr8 or mono8)")
    channels = _CHANNELS[msg.encoding]
    if msg.width == 0 or msg.height == 0 or msg.step < msg.width * channels:
        raise InputError(f"bad image geometry {msg.width}x{msg.height} step {msg.step}")
    data = np.frombuffer(msg.data, dtype=np.uint8)
    if data.size != msg.step * msg.height:
        raise InputError(f"image data has {data.size} bytes, expected {msg.step * msg.height}")
    rows = data.reshape(msg.height, msg.step)[:, : msg.width * channels]
    if channels == 1:
        return rows.copy()
    img = rows.reshape(msg.height, msg.width, 3)
    return img[..., ::-1].copy() if msg.encoding == "bgr8" else img.copy()


def array_to_image(img: np.ndarray, stamp: Time, frame_id: str) -> Image:
    """(H,W,3) uint8 -> rgb8 Image; (H,W) uint8 -> mono8; (H,W) float32 -> 32FC1."""
    img = np.ascontiguousarray(img)
    msg = Image(height=int(img.shape[0]), width=int(img.shape[1]))
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    if img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3:
        msg.encoding, msg.step = "rgb8", int(img.shape[1] * 3)
    elif img.dtype == np.uint8 and img.ndim == 2:
        msg.encoding, msg.step = "mono8", int(img.shape[1])
    elif img.dtype == np.float32 and img.ndim == 2:
        msg.encoding, msg.step = "32FC1", int(img.shape[1] * 4)
    else:
        raise InputError(f"cannot encode image of shape {img.shape} dtype {img.dtype}")
    msg.data = img.tobytes()
    return msg


def float_image_to_array(msg: Image) -> np.ndarray:
    if msg.encoding != "32FC1":
        raise InputError(f"expected 32FC1, got {msg.encoding!r}")
    data = np.frombuffer(msg.data, dtype=np.float32)
    if data.size * 4 != msg.step * msg.height:
        raise InputError("32FC1 image has the wrong number of bytes")
    return data.reshape(msg.height, msg.step // 4)[:, : msg.width].copy()


# --- camera info ----------------------------------------------------------
def camera_info_msg(info: dict, stamp: Time, frame_id: str) -> CameraInfo:
    """A CameraInfo from the simulator's camera_info dict (K 3x3, P 3x4, width, height)."""
    msg = CameraInfo(width=int(info["width"]), height=int(info["height"]), distortion_model="plumb_bob")
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.k = [float(v) for v in np.asarray(info["K"], dtype=float).ravel()]
    msg.p = [float(v) for v in np.asarray(info["P"], dtype=float).ravel()]
    msg.r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    msg.d = [0.0] * 5
    return msg


def stereo_calibration(left: CameraInfo, right: CameraInfo) -> tuple[np.ndarray, float]:
    """(K 3x3 of the rectified left camera, baseline [m]) from a CameraInfo pair.

    For rectified cameras P_right[0,3] = -fx * B (REP/camera_info convention).
    InputError for missing or inconsistent calibration.
    """
    p_left = np.asarray(left.p, dtype=float).reshape(3, 4)
    p_right = np.asarray(right.p, dtype=float).reshape(3, 4)
    fx = p_left[0, 0]
    if not np.all(np.isfinite(p_right)) or fx <= 0 or p_right[0, 0] <= 0:
        raise InputError("missing calibration: CameraInfo P has no focal length")
    baseline_m = -(p_right[0, 3] - p_left[0, 3]) / p_right[0, 0]
    if not baseline_m > 0:
        raise InputError(f"CameraInfo pair gives baseline {baseline_m:.3f} m (expected > 0)")
    if (left.width, left.height) != (right.width, right.height):
        raise InputError("left/right CameraInfo sizes differ")
    return p_left[:, :3].copy(), float(baseline_m)


# --- grids ----------------------------------------------------------------
def grid_to_occupancy(grid, occupancy: np.ndarray, stamp: Time, frame_id: str = MAP_FRAME) -> OccupancyGrid:
    """OccupancyGrid of a planning.grid.Grid2D whose int8 values are `occupancy` (H,W)."""
    h, w = grid.data.shape
    occ = np.asarray(occupancy, dtype=np.int8)
    if occ.shape != (h, w):
        raise InputError(f"occupancy shape {occ.shape} != grid shape {(h, w)}")
    msg = OccupancyGrid()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.info.map_load_time = stamp
    msg.info.resolution = float(grid.resolution_m)
    msg.info.width, msg.info.height = int(w), int(h)
    msg.info.origin.position.x = float(grid.origin_x_m)
    msg.info.origin.position.y = float(grid.origin_y_m)
    msg.info.origin.orientation = quaternion_from_yaw(float(grid.origin_yaw_rad))
    msg.data = array.array("b", occ.tobytes())
    return msg


def occupancy_to_arrays(msg: OccupancyGrid) -> tuple[np.ndarray, float, float, float, float]:
    """(values int8 (H,W), resolution_m, origin_x_m, origin_y_m, origin_yaw_rad)."""
    w, h = int(msg.info.width), int(msg.info.height)
    if w == 0 or h == 0 or not msg.info.resolution > 0:
        raise InputError(f"empty or malformed OccupancyGrid {w}x{h} res {msg.info.resolution}")
    values = np.frombuffer(msg.data, dtype=np.int8) if isinstance(msg.data, array.array) else np.asarray(msg.data, dtype=np.int8)
    if values.size != w * h:
        raise InputError(f"OccupancyGrid data has {values.size} cells, info says {w}x{h}")
    o = msg.info.origin
    return (values.reshape(h, w), float(msg.info.resolution), float(o.position.x), float(o.position.y),
            yaw_from_quaternion(o.orientation))


# --- paths ----------------------------------------------------------------
def path_msg(xy: np.ndarray, headings: np.ndarray | None, stamp: Time, frame_id: str = MAP_FRAME) -> Path:
    """nav_msgs/Path of (N,2) waypoints [m] with headings [rad] (from the segments if None)."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    if headings is None:
        d = np.diff(xy, axis=0, append=xy[-1:] + (xy[-1:] - xy[-2:-1] if len(xy) > 1 else 0))
        headings = np.arctan2(d[:, 1], d[:, 0])
    msg = Path()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    for (x, y), yaw in zip(xy, headings):
        ps = PoseStamped()
        ps.header = msg.header
        ps.pose.position.x, ps.pose.position.y = float(x), float(y)
        ps.pose.orientation = quaternion_from_yaw(float(yaw))
        msg.poses.append(ps)
    return msg


def path_to_xy(msg: Path) -> np.ndarray:
    """(N,2) waypoints [m]; InputError on NaN."""
    xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses], dtype=float).reshape(-1, 2)
    if not np.all(np.isfinite(xy)):
        raise InputError("path has non-finite waypoints")
    return xy


def pose_stamped(x: float, y: float, yaw: float, stamp: Time, frame_id: str = MAP_FRAME) -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.pose.position.x, msg.pose.position.y = float(x), float(y)
    msg.pose.orientation = quaternion_from_yaw(yaw)
    return msg
