"""stereo_costmap: rectified stereo pair + odometry -> /local_costmap (method.md section 4).

Inputs of one sensor frame (left/right image_rect, both camera_info, /odom) carry
the same stamp and are matched exactly (bounded queue). The core
(`planning.stereo_costmap.StereoCostmap`) runs SGBM, projects points into
base_link and grids slope + roughness; this node re-poses the grid in `map` with
the rover pose of that frame (origin = grid corner, with the rover's yaw) and
publishes it with the frame's stamp. A bad frame (size mismatch, unknown encoding,
missing calibration, NaN) is rejected with a throttled warning; the node goes on.

Camera mount (left optical frame -> base_link): the rover's rig description
(`sim.camera.StereoRig`, parameters stereo.*), shared with sim_node through
config/rover.yaml, standing in for the /tf_static a full ROS install would give
(tf2 is not on PyPI).
"""
from __future__ import annotations

from nav_msgs.msg import OccupancyGrid, Odometry
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image

from nerf_nav.errors import NerfNavError
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import (
    grid_to_occupancy, image_to_array, pose2d_from_pose, stamp_key, stereo_calibration,
)
from nerf_nav.nodes.params import declare_config, describe_config
from nerf_nav.nodes.runtime import run_node
from nerf_nav.nodes.stamp_sync import ExactStampSync
from nerf_nav.planning.occupancy import cost_to_occupancy
from nerf_nav.planning.stereo_costmap import (
    StereoCostmap, StereoCostmapConfig, grid_to_map,
)
from nerf_nav.sim.camera import StereoRig

STREAMS = ("left", "right", "left_info", "right_info", "odom")


class StereoCostmapNode(Node):
    def __init__(self):
        super().__init__("stereo_costmap")
        self.config = declare_config(self, StereoCostmapConfig)
        rig = declare_config(self, StereoRig, prefix="stereo.")
        self.T_base_cam = rig.base_to_camera("left")
        queue = self.declare_parameter("queue_frames", 5).value
        self.core = StereoCostmap(self.config)
        self.sync = ExactStampSync(STREAMS, max_frames=queue)
        self.pub = self.create_publisher(OccupancyGrid, "/local_costmap", qos.LOCAL_COSTMAP)
        for stream, msg_type, topic, profile in (
            ("left", Image, "/stereo/left/image_rect", qos.SENSOR),
            ("right", Image, "/stereo/right/image_rect", qos.SENSOR),
            ("left_info", CameraInfo, "/stereo/left/camera_info", qos.SENSOR),
            ("right_info", CameraInfo, "/stereo/right/camera_info", qos.SENSOR),
            ("odom", Odometry, "/odom", qos.RELIABLE),
        ):
            self.create_subscription(msg_type, topic, self._make_callback(stream), profile)
        self.frames = 0
        self.get_logger().info(f"stereo costmap: {describe_config(rig)}; {describe_config(self.config)}")

    def _make_callback(self, stream: str):
        def on_message(msg) -> None:
            frame = self.sync.add(stream, stamp_key(msg.header.stamp), msg)
            if frame is not None:
                self.on_frame(frame)
        return on_message

    def on_frame(self, frame: dict) -> None:
        left_msg = frame["left"]
        try:
            left = image_to_array(left_msg)
            right = image_to_array(frame["right"])
            if left.shape != right.shape:
                raise NerfNavError(f"left {left.shape} and right {right.shape} images differ in size")
            K, baseline_m = stereo_calibration(frame["left_info"], frame["right_info"])
            if (frame["left_info"].width, frame["left_info"].height) != (left.shape[1], left.shape[0]):
                raise NerfNavError("camera_info size does not match the image size")
            grid_base = self.core.compute(left, right, K, baseline_m, self.T_base_cam)
        except NerfNavError as exc:
            self.get_logger().warning(f"frame rejected: {exc}", throttle_duration_sec=5.0)
            return
        x, y, yaw = pose2d_from_pose(frame["odom"].pose.pose)
        grid_map = grid_to_map(grid_base, x, y, yaw)
        occupancy = cost_to_occupancy(grid_map.data, self.config.lethal_cost)
        self.pub.publish(grid_to_occupancy(grid_map, occupancy, left_msg.header.stamp))
        self.frames += 1
        self.get_logger().debug(f"frame {self.frames}: local costmap at ({x:.1f}, {y:.1f})")


def main(args=None):
    return run_node(StereoCostmapNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
