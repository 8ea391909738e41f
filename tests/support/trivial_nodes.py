"""Tiny stand-alone nodes used by the foundation tests (run as child processes).

  python trivial_nodes.py feature_server   # serves /nerf/get_features: Phi = [x, y, x+y, 1] (n_rays=1)
  python trivial_nodes.py status_publisher # publishes /rover/status at 20 Hz, frames counting up
"""
import sys

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from nerf_nav_msgs.msg import RoverStatus
from nerf_nav_msgs.srv import GetTerrainFeatures


class TrivialFeatureServer(Node):
    def __init__(self):
        super().__init__("trivial_feature_server")
        self.create_service(GetTerrainFeatures, "/nerf/get_features", self.on_request)

    def on_request(self, request, response):
        x = np.asarray(request.x_m, dtype=np.float64)
        y = np.asarray(request.y_m, dtype=np.float64)
        if x.shape != y.shape:
            response.success = False
            response.message = f"x_m has {x.size} points, y_m has {y.size}"
            return response
        phi = np.stack([x, y, x + y, np.ones_like(x)], axis=1).astype(np.float32)
        response.success = True
        response.n_points = int(x.size)
        response.n_rays = 1
        response.feature_dim = 4
        response.patch_size_m = 0.0
        response.features = phi.ravel()
        return response


class TrivialStatusPublisher(Node):
    def __init__(self):
        super().__init__("trivial_status_publisher")
        self.pub = self.create_publisher(RoverStatus, "/rover/status", 10)
        self.count = 0
        self.create_timer(0.05, self.tick)

    def tick(self):
        self.count += 1
        msg = RoverStatus()
        msg.header.frame_id = "map"
        msg.frames = self.count
        msg.distance_m = 0.5 * self.count
        msg.state = RoverStatus.STATE_DRIVING
        self.pub.publish(msg)


def main():
    kinds = {"feature_server": TrivialFeatureServer, "status_publisher": TrivialStatusPublisher}
    rclpy.init()
    node = kinds[sys.argv[1]]()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
