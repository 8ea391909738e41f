"""nerf_server: the NeRF map as services (docs/method.md sections 2-3).

  /nerf/get_features     (nerf_nav_msgs/srv/GetTerrainFeatures): Phi(x) for a batch of points
  /nerf/render_top_down  (nerf_nav_msgs/srv/RenderTopDown): rgb + depth seen from straight above

Loads the map file given by `map_path` at start-up; a missing or corrupt file is a
clear one-line error and exit status 1 (no crash loop). Requests for points or
regions outside the map, mismatched arrays, NaN or inf coordinates, bounds or
resolution, or more than max_points / max_pixels are answered with success=false
and a message naming the field and value, and counted on /diagnostics
(runtime.InputGuard; any other failure of a request is answered the same way). Answers to identical
feature requests are cached in memory (the updater asks for the same raster
chunks on every run start), bounded by cache_entries.
"""
from __future__ import annotations

import hashlib
import math
from collections import OrderedDict

import numpy as np
from rclpy.node import Node

from nerf_nav.errors import NerfNavError
from nerf_nav.nodes.conversions import array_to_image
from nerf_nav.nodes.params import declare_config
from nerf_nav.nodes.runtime import InputGuard, cap_threads, run_node


class NerfServerNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("nerf_server", **node_kwargs)
        from nerf_nav_msgs.srv import GetTerrainFeatures, RenderTopDown

        from nerf_nav.nerf.map import NerfMap, NerfServerConfig

        self.config = declare_config(self, NerfServerConfig)  # ConfigError names a bad field
        map_path = self.config.map_path
        self.max_points = int(self.config.max_points)
        self.max_pixels = int(self.config.max_pixels)
        self.cache_entries = int(self.config.cache_entries)
        threads = int(self.config.torch_threads)
        cap_threads(threads)
        import torch

        torch.set_num_threads(threads)
        if not map_path:
            raise NerfNavError("parameter map_path is empty: give the NeRF map file (scripts/build_map.py makes one)")
        self.map = NerfMap.load(map_path)  # MapLoadError -> clear exit 1
        self._cache: OrderedDict[str, np.ndarray] = OrderedDict()
        fc = self.map.feature_config
        self.guard = InputGuard(self)
        self.guard.service(GetTerrainFeatures, "/nerf/get_features", self.on_features)
        self.guard.service(RenderTopDown, "/nerf/render_top_down", self.on_render)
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
            for name, v in (("x_m", x), ("y_m", y)):
                if not np.all(np.isfinite(v)):
                    k = int(np.flatnonzero(~np.isfinite(v))[0])
                    raise NerfNavError(f"{name}[{k}]={v[k]} is not finite")
            key = hashlib.sha1(x.tobytes() + y.tobytes()).hexdigest()
            phi = self._cache.get(key)
            if phi is None:
                phi = self.map.features(np.stack([x, y], axis=1)).astype(np.float32)
                self._cache[key] = phi
                while len(self._cache) > self.cache_entries:
                    self._cache.popitem(last=False)
        except NerfNavError as exc:
            response.success, response.message = False, str(exc)
            self.guard.reject("/nerf/get_features", f"refused: {exc}")
            return response
        response.success, response.n_points = True, int(x.size)
        response.features = phi.ravel()
        return response

    def on_render(self, request, response):
        from nerf_nav.nerf.map import raster_shape  # loaded with the map in __init__

        try:
            res = float(request.resolution_m)
            if not (math.isfinite(res) and res > 0):
                raise NerfNavError(f"resolution_m={res}: must be a finite number > 0")
            for name in ("x_min_m", "y_min_m", "x_max_m", "y_max_m"):
                if not math.isfinite(getattr(request, name)):
                    raise NerfNavError(f"{name}={getattr(request, name)}: must be finite")
            if request.x_max_m <= request.x_min_m or request.y_max_m <= request.y_min_m:
                raise NerfNavError("empty region: need x_max_m > x_min_m and y_max_m > y_min_m")
            # the shape render_top_down renders, so max_pixels bounds what is rendered
            h, w = raster_shape(request.x_min_m, request.y_min_m, request.x_max_m, request.y_max_m, res)
            if w * h > self.max_pixels:
                raise NerfNavError(f"{w}x{h} pixels requested; at most max_pixels={self.max_pixels}")
            rgb, depth = self.map.render_top_down(request.x_min_m, request.y_min_m, request.x_max_m,
                                                  request.y_max_m, res)
        except NerfNavError as exc:
            response.success, response.message = False, str(exc)
            self.guard.reject("/nerf/render_top_down", f"refused: {exc}")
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
