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
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from sensor_msgs.msg import CameraInfo, Image

from nerf_nav.errors import InputError
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.occupancy import occupancy_to_cost

MAP_FRAME = "map"
BASE_FRAME = "base_link"


# --- time -----------------------------------------------------------------
def stamp_from_seconds(t_s: float, offset_ns: int = 0) -> Time:
    """The stamp of t_s [s] plus offset_ns [ns] (added after rounding, so it is exact)."""
    # Round once in integer nanoseconds so 2.9999999996 s becomes (3, 0), not (2, 0).
    ns = int(round(t_s * 1e9)) + int(offset_ns)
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


def _require_finite(what: str, **values: float) -> None:
    for name, value in values.items():
        if not math.isfinite(value):
            raise InputError(f"{what}.{name}={value!r} is not finite")


def checked_pose2d(pose: Pose, what: str = "pose") -> tuple[float, float, float]:
    """pose2d_from_pose, InputError naming the field when a coordinate or the orientation is
    not finite or the quaternion is (near) zero."""
    p, q = pose.position, pose.orientation
    _require_finite(f"{what}.position", x=p.x, y=p.y, z=p.z)
    _require_finite(f"{what}.orientation", x=q.x, y=q.y, z=q.z, w=q.w)
    if q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w < 1e-12:
        raise InputError(f"{what}.orientation is the zero quaternion")
    return pose2d_from_pose(pose)


def odometry_pose2d(msg) -> tuple[float, float, float]:
    """(x, y, yaw) of a nav_msgs/Odometry, validated (checked_pose2d)."""
    return checked_pose2d(msg.pose.pose, "pose.pose")


def goal_xy(msg: PoseStamped, region: tuple[float, float, float, float] | None = None) -> tuple[float, float]:
    """(x, y) [m] of a /goal_pose; InputError if not finite or, given region (x0, y0, x1, y1) [m],
    outside it."""
    x, y = msg.pose.position.x, msg.pose.position.y
    _require_finite("goal pose.position", x=x, y=y)
    if region is not None:
        x0, y0, x1, y1 = region
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            raise InputError(f"goal pose.position=({x:.2f}, {y:.2f}) is outside the map "
                             f"[{x0:g}, {x1:g}] x [{y0:g}, {y1:g}] m")
    return (float(x), float(y))


# --- images ---------------------------------------------------------------
_CHANNELS = {"rgb8": 3, "bgr8": 3, "mono8": 1}


def image_to_array(msg: Image) -> np.ndarray:
    """rgb8/bgr8 -> (H,W,3) uint8 RGB; mono8 -> (H,W) uint8. InputError otherwise."""
    if msg.encoding not in _CHANNELS:
        raise InputError(f"unsupported image encoding {msg.encoding!r} (want rgb8, bgr8 or mono8)")
    channels = _CHANNELS[msg.encoding]
    if msg.width == 0 or msg.height == 0 or msg.step < msg.width * channels:
        raise InputError(f"bad image geometry: width={msg.width}, height={msg.height}, step={msg.step} "
                         f"(need step >= {channels} * width for {msg.encoding})")
    data = np.frombuffer(msg.data, dtype=np.uint8)
    if data.size != msg.step * msg.height:
        raise InputError(f"image data has {data.size} bytes, step * height = {msg.step * msg.height}")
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
    """32FC1 -> (H,W) float32. InputError for another encoding or a geometry the data does not hold."""
    if msg.encoding != "32FC1":
        raise InputError(f"expected encoding 32FC1, got {msg.encoding!r}")
    if msg.width == 0 or msg.height == 0 or msg.step < msg.width * 4 or msg.step % 4:
        raise InputError(f"bad 32FC1 geometry {msg.width}x{msg.height} step {msg.step} "
                         f"(need step >= 4 * width, a multiple of 4)")
    if len(msg.data) != msg.step * msg.height:
        raise InputError(f"32FC1 image data has {len(msg.data)} bytes, expected {msg.step * msg.height}")
    data = np.frombuffer(bytes(msg.data), dtype=np.float32)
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
    p_left = np.asarray(left.p, dtype=float).ravel()
    p_right = np.asarray(right.p, dtype=float).ravel()
    if p_left.size != 12 or p_right.size != 12:
        raise InputError(f"CameraInfo p has {p_left.size} (left) and {p_right.size} (right) values, expected 12")
    p_left, p_right = p_left.reshape(3, 4), p_right.reshape(3, 4)
    for side, p in (("left", p_left), ("right", p_right)):
        if not np.all(np.isfinite(p)):
            raise InputError(f"{side} CameraInfo p={p.ravel().tolist()} has non-finite values")
        if not (p[0, 0] > 0 and p[1, 1] > 0):
            raise InputError(f"missing calibration: {side} CameraInfo p fx={p[0, 0]}, fy={p[1, 1]} (need > 0)")
    fx = p_left[0, 0]
    baseline_m = -(p_right[0, 3] - p_left[0, 3]) / p_right[0, 0]
    if not baseline_m > 0:
        raise InputError(f"CameraInfo pair gives baseline {baseline_m:.3f} m (right p[3]={p_right[0, 3]}; expected > 0)")
    if (left.width, left.height) != (right.width, right.height):
        raise InputError("left/right CameraInfo sizes differ")
    return p_left[:, :3].copy(), float(baseline_m)


# --- grids ----------------------------------------------------------------
def grid_to_occupancy(grid: Grid2D, occupancy: np.ndarray, stamp: Time, frame_id: str = MAP_FRAME) -> OccupancyGrid:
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
    res = float(msg.info.resolution)
    if w == 0 or h == 0:
        raise InputError(f"empty OccupancyGrid: info.width={w}, info.height={h}")
    if not (math.isfinite(res) and res > 0):
        raise InputError(f"OccupancyGrid info.resolution={res!r}: must be a finite number > 0")
    if len(msg.data) != w * h:
        raise InputError(f"OccupancyGrid data has {len(msg.data)} cells, info says {w}x{h}")
    values = np.frombuffer(msg.data, dtype=np.int8) if isinstance(msg.data, array.array) else np.asarray(msg.data, dtype=np.int8)
    o = msg.info.origin
    _require_finite("OccupancyGrid info.origin.position", x=o.position.x, y=o.position.y)
    q = o.orientation
    _require_finite("OccupancyGrid info.origin.orientation", x=q.x, y=q.y, z=q.z, w=q.w)
    return (values.reshape(h, w), float(msg.info.resolution), float(o.position.x), float(o.position.y),
            yaw_from_quaternion(o.orientation))



def occupancy_to_grid(msg: OccupancyGrid, lethal_cost: float) -> Grid2D:
    """The planning.grid.Grid2D [cost units] of an OccupancyGrid (planning.occupancy's mapping:
    -1 -> NaN, 100 -> lethal_cost); InputError for a malformed grid or a value outside -1..100."""
    values, res, ox, oy, oyaw = occupancy_to_arrays(msg)
    return Grid2D(occupancy_to_cost(values, lethal_cost), res, ox, oy, oyaw)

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
    """(N,2) waypoints [m]; InputError on NaN or inf (naming the first such waypoint)."""
    xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses], dtype=float).reshape(-1, 2)
    if not np.all(np.isfinite(xy)):
        k = int(np.flatnonzero(~np.all(np.isfinite(xy), axis=1))[0])
        raise InputError(f"path poses[{k}].pose.position=({xy[k, 0]}, {xy[k, 1]}) is not finite")
    return xy


def pose_stamped(x: float, y: float, yaw: float, stamp: Time, frame_id: str = MAP_FRAME) -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.pose.position.x, msg.pose.position.y = float(x), float(y)
    msg.pose.orientation = quaternion_from_yaw(yaw)
    return msg


# --- the simulator's outputs ----------------------------------------------
_STATE_CODES = {"waiting": 0, "driving": 1, "goal_reached": 2, "stuck": 3, "timeout": 4}


def rover_state_code(state: str) -> int:
    """RoverStatus.state of a run state ('rejected_goal': the message's STATE_REJECTED_GOAL, 5)."""
    from nerf_nav_msgs.msg import RoverStatus

    if state == "rejected_goal":
        return int(getattr(RoverStatus, "STATE_REJECTED_GOAL", 5))
    return _STATE_CODES[state]


def odometry_msg(pose, speed_m_s: float, yaw_rate_rad_s: float, stamp: Time) -> Odometry:
    """/odom of a pose (x, y, z [m], yaw, pitch, roll [rad]) in map, base_link the child frame."""
    x, y, z, yaw, pitch, roll = pose
    odom = Odometry()
    odom.header.stamp, odom.header.frame_id, odom.child_frame_id = stamp, MAP_FRAME, BASE_FRAME
    odom.pose.pose.position.x, odom.pose.pose.position.y, odom.pose.pose.position.z = x, y, z
    odom.pose.pose.orientation = quaternion_from_rpy(roll, pitch, yaw)
    odom.twist.twist.linear.x, odom.twist.twist.angular.z = speed_m_s, yaw_rate_rad_s
    return odom


def rover_status_msg(st, stamp: Time, command_timeouts: int, state: str, message: str):
    """nerf_nav_msgs/RoverStatus of a sim.simulation.SimStatus, with the run's state and message."""
    from nerf_nav_msgs.msg import RoverStatus

    msg = RoverStatus()
    msg.header.stamp = stamp
    msg.header.frame_id = MAP_FRAME
    x, y, z, yaw, pitch, roll = st.pose
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, z
    msg.pose.orientation = quaternion_from_rpy(roll, pitch, yaw)
    msg.speed_m_s, msg.yaw_rate_rad_s = float(st.speed_m_s), float(st.yaw_rate_rad_s)
    msg.distance_m, msg.true_cost, msg.perceived_cost = float(st.distance_m), float(st.true_cost), \
        float(st.perceived_cost)
    msg.collisions, msg.frames, msg.commands = int(st.collisions), int(st.frames), int(st.commands)
    msg.field_collisions = int(st.field_collisions)
    msg.command_timeouts = int(command_timeouts)
    msg.distance_to_goal_m = float(st.distance_to_goal_m)
    msg.stuck, msg.goal_reached = bool(st.stuck), bool(st.goal_reached)
    msg.state, msg.message = rover_state_code(state), message
    return msg
