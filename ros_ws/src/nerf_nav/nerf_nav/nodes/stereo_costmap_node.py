"""stereo_costmap: rectified stereo pair + odometry -> /local_costmap (docs/method.md section 4).

Inputs of one sensor frame (left/right image_rect, both camera_info, /odom) carry
the same stamp and are matched exactly (bounded queue); a frame is answered once, a
frame sent again after its answer is ignored (`stamp_sync`). The core
(`planning.stereo_costmap.StereoCostmap`) runs SGBM, projects points into
base_link and grids slope + roughness; this node re-poses the grid in `map` with
the rover pose of that frame (origin = grid corner, with the rover's yaw) and
publishes it with the frame's stamp. A bad frame (size mismatch, unknown encoding,
missing calibration, NaN pose) is rejected with a throttled warning naming the
input, counted on /diagnostics (runtime.InputGuard), and still answered: an
all-unknown /local_costmap with the frame's stamp (posed at the last good
odometry), so the lockstep loop never waits out its timeout on bad input.

Stereo rig: the calibration (K, the baseline from the right camera's P[0, 3] = -fx * B,
the frame size) comes with every frame on camera_info; the mount (where the pair sits
on the rover: parameters stereo.mount_x_m, stereo.mount_height_m, stereo.pitch_down_rad,
`planning.camera_mount.CameraMount`, shared with sim_node through config/rover.yaml)
gives the left optical frame -> base_link transform, standing in for the /tf_static a
full ROS install would give (tf2 is not on PyPI).
"""
from __future__ import annotations

import numpy as np
from nav_msgs.msg import OccupancyGrid, Odometry
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image

from nerf_nav.contract import expected_subscribers
from nerf_nav.errors import NerfNavError
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import (
    grid_to_occupancy, image_to_array, odometry_pose2d, stamp_key, stereo_calibration,
)
from nerf_nav.nodes.params import declare_config, describe_config
from nerf_nav.nodes.runtime import InputGuard, MatchedPublisher, declare_graph_nodes, require_positive, run_node
from nerf_nav.nodes.stamp_sync import ExactStampSync
from nerf_nav.planning.camera_mount import CameraMount
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.occupancy import cost_to_occupancy
from nerf_nav.planning.stereo_costmap import (
    StereoCostmap, StereoCostmapConfig, grid_to_map,
)

STREAMS = ("left", "right", "left_info", "right_info", "odom")


class StereoCostmapNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("stereo_costmap", **node_kwargs)
        self.config = declare_config(self, StereoCostmapConfig)
        self.mount = declare_config(self, CameraMount, prefix="stereo.")
        self._transforms: dict[float, np.ndarray] = {}  # T_base_cam of the left camera by baseline
        queue = self.declare_parameter("queue_frames", 5).value
        require_positive(queue_frames=queue)
        self.core = StereoCostmap(self.config)
        # the answer to a frame that cannot be processed: the core's grid with no point in it,
        # made once here (else from the first good frame), so it needs nothing at run time
        # that could fail with the frame
        self.unknown_base: Grid2D | None = None
        try:
            self.unknown_base = self.core.grid_from_points(np.zeros((0, 3)))
        except Exception as exc:  # noqa: BLE001 - the node still works; the error is shown
            self.get_logger().error(f"the stereo core cannot grid an empty frame ({type(exc).__name__}: {exc}); "
                                    "bad frames are answered once a good frame has been gridded")
        self.sync = ExactStampSync(STREAMS, max_frames=queue)
        self.guard = InputGuard(self)
        # frame 0's costmap waits until the updater, arc selector, simulator and recorder are matched
        self.pub = MatchedPublisher(self, self.guard, OccupancyGrid, "/local_costmap", qos.LOCAL_COSTMAP,
                                    expected=expected_subscribers("/local_costmap", declare_graph_nodes(self)))
        self.last_pose = (0.0, 0.0, 0.0)  # where an unknown costmap is posed before any good odometry
        self.unknown_frames = 0
        for stream, msg_type, topic, profile in (
            ("left", Image, "/stereo/left/image_rect", qos.SENSOR),
            ("right", Image, "/stereo/right/image_rect", qos.SENSOR),
            ("left_info", CameraInfo, "/stereo/left/camera_info", qos.SENSOR),
            ("right_info", CameraInfo, "/stereo/right/camera_info", qos.SENSOR),
            ("odom", Odometry, "/odom", qos.RELIABLE),
        ):
            self.guard.subscription(msg_type, topic, self._make_callback(stream), profile)
        self.frames = 0
        self.get_logger().info(f"stereo costmap: {describe_config(self.mount)}; {describe_config(self.config)}")

    def _make_callback(self, stream: str):
        def on_message(msg) -> None:
            duplicates = self.sync.duplicates
            frame = self.sync.add(stream, stamp_key(msg.header.stamp), msg)
            if self.sync.duplicates != duplicates:
                self.get_logger().info(f"{stream}: a message of a frame already answered (sent again): ignored",
                                       throttle_duration_sec=10.0)
            if frame is not None:
                self.on_frame(frame)
        return on_message

    def on_frame(self, frame: dict) -> None:
        left_msg = frame["left"]
        what = "stereo frame"
        try:
            what = "/odom"
            x, y, yaw = odometry_pose2d(frame["odom"])
            what = "/stereo/left/image_rect"
            left = image_to_array(left_msg)
            what = "/stereo/right/image_rect"
            right = image_to_array(frame["right"])
            if left.shape != right.shape:
                raise NerfNavError(f"left {left.shape} and right {right.shape} images differ in size")
            what = "/stereo/camera_info"
            K, baseline_m = stereo_calibration(frame["left_info"], frame["right_info"])
            if (frame["left_info"].width, frame["left_info"].height) != (left.shape[1], left.shape[0]):
                raise NerfNavError(f"camera_info size {frame['left_info'].width}x{frame['left_info'].height} "
                                   f"does not match the image size {left.shape[1]}x{left.shape[0]}")
            what = "stereo frame"
            grid_base = self.core.compute(left, right, K, baseline_m, self.T_base_cam(baseline_m))
        except NerfNavError as exc:
            self.guard.reject(what, f"frame rejected: {exc}")
            self.publish_unknown(left_msg.header.stamp)
            return
        except Exception as exc:  # noqa: BLE001 - the frame still gets its answer
            self.guard.error(what, exc)
            self.publish_unknown(left_msg.header.stamp)
            return
        self.last_pose = (x, y, yaw)
        if self.unknown_base is None:
            self.unknown_base = grid_base.with_data(np.full(grid_base.data.shape, np.nan, np.float32))
        grid_map = grid_to_map(grid_base, x, y, yaw)
        occupancy = cost_to_occupancy(grid_map.data, self.config.lethal_cost)
        self.pub.publish(grid_to_occupancy(grid_map, occupancy, left_msg.header.stamp))
        self.frames += 1
        self.get_logger().debug(f"frame {self.frames}: local costmap at ({x:.1f}, {y:.1f})")

    def T_base_cam(self, baseline_m: float) -> np.ndarray:  # noqa: N802 - the transform's name
        """4x4 left optical -> base_link of the pair with this (calibrated) baseline [m]."""
        if baseline_m not in self._transforms:
            self._transforms = {baseline_m: self.mount.optical_to_base(baseline_m, "left")}
        return self._transforms[baseline_m]

    def publish_unknown(self, stamp) -> None:
        """The answer to a frame that could not be processed: every cell unknown (-1)."""
        if self.unknown_base is None:
            raise NerfNavError("no unknown-costmap template yet: this bad frame stays unanswered")
        grid_map = grid_to_map(self.unknown_base, *self.last_pose)
        self.pub.publish(grid_to_occupancy(grid_map, np.full(grid_map.data.shape, -1, np.int8), stamp))
        self.unknown_frames += 1


def main(args=None):
    return run_node(StereoCostmapNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
