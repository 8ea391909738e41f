"""costmap_updater: /local_costmap -> /global_costmap (docs/method.md sections 6-7, the contribution).

Start-up (asynchronous, never blocking the executor): ask the NeRF server for a
top-down render of the global region (-> the paper's intensity prior) and for the
features Phi of every cell centre (in chunks; the KRR regressors of 'krr_nerf' and,
for every method, the sub-cell texture of the clusters); segment the clusters;
then publish the prior on /global_costmap (latched; the launcher
waits for it) and the labels on /global_costmap/clusters. A service that is down
or slow is logged once and retried with exponential backoff.

The start-up sequence, the checks of every answer, the backoff and the clusters are
the core's (`planning.costmap_updater.CostmapUpdaterCore`); this node wires it to the
services and topics. Every /local_costmap (one per sensor frame) becomes samples (cell
centres in map, observed cost), the core (`planning.global_costmap.GlobalCostmapUpdater`) fits
the per-cluster linear KRR and spreads the cost, and the result is published
with the frame's stamp. The feature raster is held in memory, so a NeRF server
that dies mid-run does not stop the updates ("continue on the last map").

Global region: parameter region_m = [x_min, y_min, x_max, y_max] [m] (the launcher's,
the site's region), at cell_size_m. Method 'oracle' takes the true costmap of that grid
from /sim/true_costmap (latched, the simulator's) and starts once it is there.

Bad input (runtime.InputGuard, counted on /diagnostics): a NeRF answer that does
not hold what it says (feature count != n_points * feature_dim, NaN features, an
rgb/depth render of the wrong size) is rejected and the request retried with
backoff, like a server that is down; a malformed /local_costmap is rejected and
its frame answered with the current global costmap.
"""
from __future__ import annotations

import math
import time

import numpy as np
from nav_msgs.msg import OccupancyGrid
from rclpy.node import Node

from nerf_nav.errors import InputError, NerfNavError
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import float_image_to_array, grid_to_occupancy, image_to_array, occupancy_to_grid
from nerf_nav.nodes.params import declare_config, describe_config
from nerf_nav.nodes.runtime import InputGuard, require_positive, run_node
from nerf_nav.planning.clusters import ClusterConfig
from nerf_nav.planning.costmap_updater import CostmapUpdaterCore
from nerf_nav.planning.global_costmap import GlobalCostmapConfig
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.occupancy import cost_to_occupancy


class CostmapUpdaterNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("costmap_updater", **node_kwargs)
        from nerf_nav_msgs.srv import GetTerrainFeatures, RenderTopDown

        self.config = declare_config(self, GlobalCostmapConfig)
        self.cluster_config = declare_config(self, ClusterConfig, prefix="clusters.")
        self.cell_size_m = float(self.declare_parameter("cell_size_m", 1.0).value)
        self.prior_scale = float(self.declare_parameter("prior_intensity_scale", 0.1).value)
        region = self.declare_parameter("region_m", [0.0, 0.0, 0.0, 0.0]).value
        self.chunk_points = int(self.declare_parameter("feature_chunk_points", 65536).value)
        self.call_timeout_s = float(self.declare_parameter("service_timeout_s", 60.0).value)
        require_positive(cell_size_m=self.cell_size_m, feature_chunk_points=self.chunk_points,
                         service_timeout_s=self.call_timeout_s)
        if not (math.isfinite(self.prior_scale) and self.prior_scale >= 0):
            raise NerfNavError(f"parameter prior_intensity_scale={self.prior_scale!r}: must be a finite number >= 0")
        self.core = CostmapUpdaterCore(self.config, self.cluster_config, region, self.cell_size_m, self.prior_scale,
                                       self.chunk_points)
        self.region = self.core.region
        self.render_client = self.create_client(RenderTopDown, "/nerf/render_top_down")
        self.features_client = self.create_client(GetTerrainFeatures, "/nerf/get_features")
        self.pub = self.create_publisher(OccupancyGrid, "/global_costmap", qos.LATCHED)
        self.clusters_pub = self.create_publisher(OccupancyGrid, "/global_costmap/clusters", qos.LATCHED)
        self.guard = InputGuard(self)
        self.guard.subscription(OccupancyGrid, "/local_costmap", self.on_local_costmap, qos.LOCAL_COSTMAP_IN,
                                on_reject=self.answer_with_current)
        if self.config.method == "oracle":
            self.guard.subscription(OccupancyGrid, "/sim/true_costmap", self.on_true_costmap, qos.LATCHED_IN)
        self._future = None
        self._future_deadline = 0.0
        self.init_timer = self.guard.timer(0.2, self.step_init, "start-up")
        self.get_logger().info(f"costmap updater: region {self.region}, cell {self.cell_size_m} m; "
                               f"{describe_config(self.config)}")

    # --- start-up state machine ------------------------------------------
    def step_init(self) -> None:
        if self.core.ready:  # a late done-callback after start-up finished
            return
        now = time.monotonic()
        if self._future is not None:
            if not self._future.done():
                if now > self._future_deadline:
                    self._future = None
                    self._fail(f"no answer within {self.call_timeout_s:.0f} s")
                return
            future, self._future = self._future, None
            self._on_response(future.result())
        if self.core.backoff.waiting(now):
            return
        from nerf_nav_msgs.srv import GetTerrainFeatures, RenderTopDown

        step = self.core.next_step()
        if step == "render":
            x0, y0, x1, y1 = self.region
            self._call(self.render_client, RenderTopDown.Request(x_min_m=x0, y_min_m=y0, x_max_m=x1, y_max_m=y1,
                                                                 resolution_m=self.cell_size_m))
        elif step == "features":
            xy = self.core.feature_points()
            self._call(self.features_client, GetTerrainFeatures.Request(x_m=xy[:, 0].tolist(), y_m=xy[:, 1].tolist()))
        elif step == "truth":
            self.get_logger().info("method oracle: waiting for /sim/true_costmap", throttle_duration_sec=10.0)
        else:
            self._finish_init()

    def _call(self, client, request) -> None:
        if not client.service_is_ready():
            self._fail(f"service {client.srv_name} not available")
            return
        self._future = client.call_async(request)
        self._future_deadline = time.monotonic() + self.call_timeout_s
        # the next request goes out as soon as this answer is in, not on the next timer tick
        # (11 feature chunks at two 0.2 s ticks each were most of a run's start-up)
        self._future.add_done_callback(lambda _: self.guard.call("start-up", self.step_init))

    def _fail(self, why: str) -> None:
        if self.core.backoff.fail(time.monotonic()):
            self.get_logger().warning(f"NeRF server: {why}; retrying with backoff")

    def _on_response(self, response) -> None:
        if response is None or not response.success:
            self._fail(f"request failed: {getattr(response, 'message', 'no response')}")
            return
        rendering = self.core.prior is None
        what = "/nerf/render_top_down response" if rendering else "/nerf/get_features response"
        try:
            if rendering:
                self._set_prior(response)
            else:
                complete = self.core.add_features(response.n_points, response.feature_dim, response.features)
        except (NerfNavError, ValueError) as exc:  # a malformed answer: counted, asked again with backoff
            self.guard.reject(what, exc)
            self._fail(f"malformed answer: {exc}")
            return
        self.core.backoff.succeed()
        if not rendering and complete:
            self.get_logger().info(f"feature raster {self.core.features.shape} received")

    def _set_prior(self, response) -> None:
        rgb = image_to_array(response.rgb)
        if rgb.ndim != 3:
            raise InputError(f"render rgb encoding {response.rgb.encoding!r}: expected rgb8 or bgr8")
        depth = float_image_to_array(response.depth)
        o = response.info.origin.position
        self.core.set_render(rgb, depth, (int(response.info.height), int(response.info.width)), (o.x, o.y),
                             response.camera_z_m)
        self.get_logger().info(f"prior {self.core.prior.shape} from the NeRF top-down render")

    def on_true_costmap(self, msg: OccupancyGrid) -> None:
        """Method 'oracle': the simulator's true costmap of the global grid (used once, at start-up)."""
        if not self.core.ready:
            self.core.set_true_cost(occupancy_to_grid(msg, self.config.lethal_cost))

    def _finish_init(self) -> None:
        costmap = self.core.finish()
        self.init_timer.cancel()
        stamp = self.get_clock().now().to_msg()
        self.publish(costmap, stamp)
        labels = self.core.labels
        n_labels = max(1, int(labels.max()) + 1)
        clusters = self.core.prior.with_data(labels.astype(np.float32))
        # OccupancyGrid holds -1..100: labels are shown modulo 100 (a viewer aid only).
        self.clusters_pub.publish(grid_to_occupancy(clusters, (labels % 100).astype(np.int8), stamp))
        self.get_logger().info(f"ready ({self.config.method}); {n_labels} clusters; prior published")

    # --- the loop --------------------------------------------------------
    def answer_with_current(self, msg: OccupancyGrid) -> None:
        """A local costmap that could not be used still gets its frame's answer: the current map."""
        if self.core.ready:
            self.publish(self.core.costmap, msg.header.stamp)

    def on_local_costmap(self, msg: OccupancyGrid) -> None:
        if not self.core.ready:
            self.get_logger().warning("local costmap before start-up finished: ignored", throttle_duration_sec=5.0)
            return
        result = self.core.update(occupancy_to_grid(msg, self.config.lethal_cost))
        if result is not None and result.touched_clusters:
            self.get_logger().debug(f"update {self.core.updates}: clusters {result.touched_clusters}")
        self.publish(self.core.costmap, msg.header.stamp)

    def publish(self, grid: Grid2D, stamp) -> None:
        self.pub.publish(grid_to_occupancy(grid, cost_to_occupancy(grid.data, self.config.lethal_cost), stamp))


def main(args=None):
    return run_node(CostmapUpdaterNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
