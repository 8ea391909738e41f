"""nerf_server: the NeRF map as services (method.md sections 2-3).

  /nerf/get_features     (nerf_nav_msgs/srv/GetTerrainFeatures): Phi(x) for a batch of points
  /nerf/render_top_down  (nerf_nav_msgs/srv/RenderTopDown): rgb + depth seen from straight above

Loads the map file given by `map_path` at start-up; a missing or corrupt file is a
clear one-line error and exit status 1 (no crash loop). Requests for points or
regions outside the map, mismatched arrays, NaNs or more than max_points /
max_pixels are answered with success=false and a message. Answers to identical
feature requests are cached in memory (the updater asks for the same raster
chunks on every run start), bounded by cache_entries.
"""
from __future__ import annotations

import hashlib
from collections import OrderedDict

import numpy as np
from rclpy.node import Node

from nerf_nav.errors import NerfNavError
from nerf_nav.nodes.conversions import array_to_image
from nerf_nav.nodes.runtime import cap_threads, run_node


class NerfServerNode(Node):
    def __init__(self):
        super().__init__("nerf_server")
        from nerf_nav_msgs.srv import GetTerrainFeatures, RenderTopDown

        from nerf_nav.nerf.map import NerfMap

        map_path = self.declare_parameter("map_path", "").value
        self.max_points = int(self.declare_parameter("max_points", 65536).value)
        self.max_pixels = int(self.declare_parameter("max_pixels", 4_000_000).value)
        self.cache_entries = int(self.declare_parameter("cache_entries", 64).value)
        threads = int(self.declare_parameter("torch_threads", 1).value)
        cap_threads(threads)
        import torch

        torch.set_num_threads(threads)
        if not map_path:
            raise NerfNavError("parameter map_path is empty: give the NeRF map file (scripts/build_map.py makes one)")
        self.map = NerfMap.load(map_path)  # MapLoadError -> clear exit 1
        self._cache: OrderedDict[str, np.ndarray] = OrderedDict()
        fc = self.map.feature_config
        self.create_service(GetTerrainFeatures, "/nerf/get_features", self.on_features)
        self.create_service(RenderTopDown, "/nerf/render_top_down", self.on_render)
        self.get_logger().info(f"NeRF map {map_path} (hash {self.map.map_hash}) loaded: aabb {self.map.aabb}, "
                               f"n_rays {fc.n_rays}, patch {fc.patch_size_m} m")

    def on_features(self, request, response):
        fc = self.map.feature_config
        response.n_rays, response.feature_dim = int(fc.n_rays), int(4 * fc.n_rays)
        response.patch_size_m, response.camera_z_m = float(fc.patch_size_m), float(fc.camera_z_m)
        x = np.asarray(request.x_m, dtype=np.float64)
        y = np.asarray(request.y_m, dtype=np.float64)
        try:
            if x.shape != y.shape:
                raise NerfNavError(f"x_m has {x.size} points but y_m has {y.size}")
            if x.size > self.max_points:
                raise NerfNavError(f"{x.size} points requested; at most max_points={self.max_points} per call")
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
                raise NerfNavError("points contain NaN or inf")
            key = hashlib.sha1(x.tobytes() + y.tobytes()).hexdigest()
            phi = self._cache.get(key)
            if phi is None:
                phi = self.map.features(np.stack([x, y], axis=1)).astype(np.float32)
                self._cache[key] = phi
                while len(self._cache) > self.cache_entries:
                    self._cache.popitem(last=False)
        except NerfNavError as exc:
            response.success, response.message = False, str(exc)
            self.get_logger().warning(f"get_features refused: {exc}", throttle_duration_sec=5.0)
            return response
        response.success, response.n_points = True, int(x.size)
        response.features = phi.ravel()
        return response

    def on_render(self, request, response):
        try:
            res = float(request.resolution_m)
            if not res > 0:
                raise NerfNavError(f"resolution_m={res}: must be > 0")
            w = int(round((request.x_max_m - request.x_min_m) / res))
            h = int(round((request.y_max_m - request.y_min_m) / res))
            if w <= 0 or h <= 0:
                raise NerfNavError("empty region: need x_max_m > x_min_m and y_max_m > y_min_m")
            if w * h > self.max_pixels:
                raise NerfNavError(f"{w}x{h} pixels requested; at most max_pixels={self.max_pixels}")
            rgb, depth = self.map.render_top_down(request.x_min_m, request.y_min_m, request.x_max_m,
                                                  request.y_max_m, res)
        except NerfNavError as exc:
            response.success, response.message = False, str(exc)
            self.get_logger().warning(f"render_top_down refused: {exc}", throttle_duration_sec=5.0)
            return response
        stamp = self.get_clock().now().to_msg()
        rgb8 = np.clip(np.rint(np.asarray(rgb) * 255.0), 0, 255).astype(np.uint8)
        response.rgb = array_to_image(rgb8, stamp, "map")
        response.depth = array_to_image(np.asarray(depth, dtype=np.float32), stamp, "map")
        response.info.resolution = res
        response.info.width, response.info.height = int(rgb8.shape[1]), int(rgb8.shape[0])
        response.info.origin.position.x, response.info.origin.position.y = request.x_min_m, request.y_min_m
        response.info.origin.orientation.w = 1.0
        response.camera_z_m = float(self.map.feature_config.camera_z_m)
        response.success = True
        return response


def main(args=None):
    return run_node(NerfServerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
