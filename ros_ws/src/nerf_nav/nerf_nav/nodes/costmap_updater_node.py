"""costmap_updater: /local_costmap -> /global_costmap (method.md sections 6-7, the contribution).

Start-up (asynchronous, never blocking the executor): ask the NeRF server for a
top-down render of the global region (-> the paper's intensity prior) and for the
features Phi of every cell centre (in chunks; the KRR regressors of 'krr_nerf' and,
for every method, the sub-cell texture of the clusters); segment the clusters;
then publish the prior on /global_costmap (latched; the launcher
waits for it) and the labels on /global_costmap/clusters. A service that is down
or slow is logged once and retried with exponential backoff.

Every /local_costmap (one per sensor frame) becomes samples (cell centres in map,
observed cost), the core (`planning.global_costmap.GlobalCostmapUpdater`) fits
the per-cluster linear KRR and spreads the cost, and the result is published
with the frame's stamp. The feature raster is held in memory, so a NeRF server
that dies mid-run does not stop the updates ("continue on the last map").

Global region: the scenario's region (parameter scenario_path) at cell_size_m.
"""
from __future__ import annotations

import time

import numpy as np
from nav_msgs.msg import OccupancyGrid
from rclpy.node import Node

from nerf_nav.errors import NerfNavError
from nerf_nav.nodes import qos
from nerf_nav.nodes.conversions import float_image_to_array, grid_to_occupancy, image_to_array, occupancy_to_arrays
from nerf_nav.nodes.params import declare_config, describe_config
from nerf_nav.nodes.runtime import run_node, wall_timer
from nerf_nav.planning.clusters import ClusterConfig, cell_texture_from_features, segment_terrain
from nerf_nav.planning.global_costmap import GlobalCostmapConfig, GlobalCostmapUpdater, initial_costmap_from_top_down
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.occupancy import cost_to_occupancy, occupancy_to_cost


class CostmapUpdaterNode(Node):
    def __init__(self):
        super().__init__("costmap_updater")
        from nerf_nav_msgs.srv import GetTerrainFeatures, RenderTopDown

        self.config = declare_config(self, GlobalCostmapConfig)
        self.cluster_config = declare_config(self, ClusterConfig, prefix="clusters.")
        self.cell_size_m = float(self.declare_parameter("cell_size_m", 1.0).value)
        self.prior_scale = float(self.declare_parameter("prior_intensity_scale", 0.1).value)
        self.scenario_path = self.declare_parameter("scenario_path", "").value
        self.seed = int(self.declare_parameter("seed", -1).value)
        self.chunk_points = int(self.declare_parameter("feature_chunk_points", 65536).value)
        self.call_timeout_s = float(self.declare_parameter("service_timeout_s", 60.0).value)
        if not self.scenario_path:
            raise NerfNavError("parameter scenario_path is empty: the updater needs the global region")
        from nerf_nav.sim.scenario import load_scenario

        self.scenario = load_scenario(self.scenario_path, seed=None if self.seed < 0 else self.seed)
        r = self.scenario.region
        self.region = (r.x_min, r.y_min, r.x_max, r.y_max)
        self.render_client = self.create_client(RenderTopDown, "/nerf/render_top_down")
        self.features_client = self.create_client(GetTerrainFeatures, "/nerf/get_features")
        self.pub = self.create_publisher(OccupancyGrid, "/global_costmap", qos.LATCHED)
        self.clusters_pub = self.create_publisher(OccupancyGrid, "/global_costmap/clusters", qos.LATCHED)
        self.create_subscription(OccupancyGrid, "/local_costmap", self.on_local_costmap, qos.LOCAL_COSTMAP)
        self.core: GlobalCostmapUpdater | None = None
        self.prior: Grid2D | None = None
        self.labels: np.ndarray | None = None
        self.features: np.ndarray | None = None
        self._centres: np.ndarray | None = None
        self._chunk = 0
        self._chunks: list[np.ndarray] = []
        self._future = None
        self._future_deadline = 0.0
        self._retry_at = 0.0
        self._backoff_s = 1.0
        self._warned = False
        self.updates = 0
        self.init_timer = wall_timer(self, 0.2, self.step_init)
        self.get_logger().info(f"costmap updater: region {self.region}, cell {self.cell_size_m} m; "
                               f"{describe_config(self.config)}")

    # --- start-up state machine ------------------------------------------
    def step_init(self) -> None:
        if self.core is not None:  # a late done-callback after start-up finished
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
        if now < self._retry_at:
            return
        if self.prior is None:
            self._call(self.render_client, self._render_request())
        elif self.features is None:
            self._call(self.features_client, self._features_request())
        else:
            self._finish_init()

    def _render_request(self):
        from nerf_nav_msgs.srv import RenderTopDown

        x0, y0, x1, y1 = self.region
        return RenderTopDown.Request(x_min_m=x0, y_min_m=y0, x_max_m=x1, y_max_m=y1, resolution_m=self.cell_size_m)

    def _features_request(self):
        from nerf_nav_msgs.srv import GetTerrainFeatures

        if self._centres is None:
            self._centres = self.prior.cell_centers_map().reshape(-1, 2)
        part = self._centres[self._chunk * self.chunk_points:(self._chunk + 1) * self.chunk_points]
        return GetTerrainFeatures.Request(x_m=part[:, 0].tolist(), y_m=part[:, 1].tolist())

    def _call(self, client, request) -> None:
        if not client.service_is_ready():
            self._fail(f"service {client.srv_name} not available")
            return
        self._future = client.call_async(request)
        self._future_deadline = time.monotonic() + self.call_timeout_s
        # the next request goes out as soon as this answer is in, not on the next timer tick
        # (11 feature chunks at two 0.2 s ticks each were most of a run's start-up)
        self._future.add_done_callback(lambda _: self.step_init())

    def _fail(self, why: str) -> None:
        if not self._warned:
            self.get_logger().warning(f"NeRF server: {why}; retrying with backoff")
            self._warned = True
        self._retry_at = time.monotonic() + self._backoff_s
        self._backoff_s = min(2 * self._backoff_s, 30.0)

    def _on_response(self, response) -> None:
        if response is None or not response.success:
            self._fail(f"request failed: {getattr(response, 'message', 'no response')}")
            return
        self._backoff_s, self._warned = 1.0, False
        if self.prior is None:
            self._set_prior(response)
            return
        phi = np.frombuffer(response.features, dtype=np.float32).reshape(response.n_points, response.feature_dim)
        self._chunks.append(phi.copy())
        self._chunk += 1
        if self._chunk * self.chunk_points >= len(self._centres):
            h, w = self.prior.shape
            self.features = np.concatenate(self._chunks).reshape(h, w, -1)
            self._chunks = []
            self.get_logger().info(f"feature raster {self.features.shape} received")

    def _set_prior(self, response) -> None:
        self._rgb = image_to_array(response.rgb).astype(np.float32) / 255.0
        self._height = response.camera_z_m - float_image_to_array(response.depth)
        o = response.info.origin.position
        self.prior = initial_costmap_from_top_down(self._rgb, self.cell_size_m, o.x, o.y, scale=self.prior_scale)
        self.get_logger().info(f"prior {self.prior.shape} from the NeRF top-down render")

    def _finish_init(self) -> None:
        # Clusters (the paper: Segment Anything; here unsupervised, docs/planning.md) from
        # the top-down rgb + height and the sub-cell texture of the feature rays: rock
        # fields are invisible at 1 m per pixel but raise the spread within a cell.
        self.labels = segment_terrain(self._rgb, self._height, self.cell_size_m, self.cluster_config,
                                      cell_texture=cell_texture_from_features(self.features))
        oracle = None
        if self.config.method == "oracle":
            oracle = self._oracle_cost()
        self.core = GlobalCostmapUpdater(self.config, self.prior, self.labels, self.features, oracle)
        self.init_timer.cancel()
        stamp = self.get_clock().now().to_msg()
        self.publish(self.core.costmap, stamp)
        n_labels = max(1, int(self.labels.max()) + 1)
        clusters = self.prior.with_data(self.labels.astype(np.float32))
        # OccupancyGrid holds -1..100: labels are shown modulo 100 (a viewer aid only).
        self.clusters_pub.publish(grid_to_occupancy(clusters, (self.labels % 100).astype(np.int8), stamp))
        self.get_logger().info(f"ready ({self.config.method}); {n_labels} clusters; prior published")

    def _oracle_cost(self) -> np.ndarray:
        from nerf_nav.sim.world import World

        truth = World.from_scenario(self.scenario).ground_truth(self.cell_size_m)
        if truth.cost.shape != self.prior.shape:
            raise NerfNavError(f"oracle grid {truth.cost.shape} != global grid {self.prior.shape}")
        return np.minimum(truth.cost, self.config.lethal_cost).astype(np.float32)

    # --- the loop --------------------------------------------------------
    def on_local_costmap(self, msg: OccupancyGrid) -> None:
        if self.core is None:
            self.get_logger().warning("local costmap before start-up finished: ignored", throttle_duration_sec=5.0)
            return
        try:
            values, res, ox, oy, oyaw = occupancy_to_arrays(msg)
            local = Grid2D(occupancy_to_cost(values, self.config.lethal_cost), res, ox, oy, oyaw)
            result = self.core.update(*local.known_cells_map())
        except NerfNavError as exc:
            self.get_logger().warning(f"local costmap ignored: {exc}", throttle_duration_sec=5.0)
            result = None
        self.updates += 1
        if result is not None and result.touched_clusters:
            self.get_logger().debug(f"update {self.updates}: clusters {result.touched_clusters}")
        self.publish(self.core.costmap, msg.header.stamp)

    def publish(self, grid: Grid2D, stamp) -> None:
        self.pub.publish(grid_to_occupancy(grid, cost_to_occupancy(grid.data, self.config.lethal_cost), stamp))


def main(args=None):
    return run_node(CostmapUpdaterNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
