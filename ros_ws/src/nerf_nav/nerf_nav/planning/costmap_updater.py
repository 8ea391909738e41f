"""The costmap updater's start-up and loop (the core behind nodes/costmap_updater_node.py).

Start-up, one step at a time (`next_step`), each answer checked before it is used:

1. 'render': a top-down render (rgb, depth) of the global region at cell_size_m ->
   the paper's intensity prior (`global_costmap.initial_costmap_from_top_down`) and
   the height (camera_z_m - depth) for the clusters;
2. 'features': Phi of every cell centre, asked for in chunks of chunk_points;
3. 'truth' (method 'oracle' only): the true costmap of the same grid (the simulator's);
4. 'finish': clusters (`clusters.segment_terrain` on rgb + height + the sub-cell
   texture of the feature rays) and the `global_costmap.GlobalCostmapUpdater`.

A failed or malformed answer is retried with exponential backoff (`Backoff`: 1 s,
doubling, at most 30 s). The region and the cell size are the caller's (parameters: a
real rover has no scenario file). Afterwards every local costmap (a map-frame Grid2D)
becomes samples (known cell centres, costs) for the updater.

Plain numpy, no ROS: the node turns messages into arrays and arrays into messages.
"""
from __future__ import annotations

import math

import numpy as np

from nerf_nav.errors import InputError, NerfNavError
from nerf_nav.planning.clusters import ClusterConfig, cell_texture_from_features, segment_terrain
from nerf_nav.planning.global_costmap import (
    GlobalCostmapConfig, GlobalCostmapUpdater, UpdateResult, initial_costmap_from_top_down,
)
from nerf_nav.planning.grid import Grid2D


def checked_region(region_m) -> tuple[float, float, float, float]:
    """(x_min, y_min, x_max, y_max) [m]; NerfNavError unless finite with x_min < x_max, y_min < y_max."""
    values = [float(v) for v in region_m] if region_m is not None else []
    if len(values) != 4 or not all(math.isfinite(v) for v in values) or not (
            values[0] < values[2] and values[1] < values[3]):
        raise NerfNavError(f"parameter region_m={list(region_m or [])!r}: need [x_min, y_min, x_max, y_max] [m], "
                           "finite, x_min < x_max and y_min < y_max (the global region)")
    return values[0], values[1], values[2], values[3]


class Backoff:
    """Retry timing of a service that is down or answers badly: 1 s, doubling, at most 30 s."""

    def __init__(self, first_s: float = 1.0, max_s: float = 30.0) -> None:
        self.first_s, self.max_s = first_s, max_s
        self.delay_s = first_s
        self.retry_at_s = 0.0
        self.warned = False

    def fail(self, now_s: float) -> bool:
        """Schedule the retry; True for the first failure since the last success (warn once)."""
        first = not self.warned
        self.warned = True
        self.retry_at_s = now_s + self.delay_s
        self.delay_s = min(2 * self.delay_s, self.max_s)
        return first

    def succeed(self) -> None:
        self.delay_s, self.warned = self.first_s, False

    def waiting(self, now_s: float) -> bool:
        return now_s < self.retry_at_s


class CostmapUpdaterCore:
    """Start-up (prior, features, truth, clusters) and per-frame updates of the global costmap."""

    def __init__(self, config: GlobalCostmapConfig, cluster_config: ClusterConfig, region_m, cell_size_m: float,
                 prior_scale: float, chunk_points: int) -> None:
        self.config = config
        self.cluster_config = cluster_config
        self.region = checked_region(region_m)
        self.cell_size_m = float(cell_size_m)
        self.prior_scale = float(prior_scale)
        self.chunk_points = int(chunk_points)
        self.backoff = Backoff()
        self.prior: Grid2D | None = None
        self.features: np.ndarray | None = None
        self.labels: np.ndarray | None = None
        self.true_cost: np.ndarray | None = None  # (H, W) float32, 'oracle' only
        self.updater: GlobalCostmapUpdater | None = None
        self.updates = 0
        self._rgb: np.ndarray | None = None
        self._height: np.ndarray | None = None
        self._centres: np.ndarray | None = None
        self._chunk = 0
        self._chunks: list[np.ndarray] = []

    # --- start-up ------------------------------------------------------------------
    @property
    def ready(self) -> bool:
        return self.updater is not None

    def next_step(self) -> str:
        """'render', 'features', 'truth' (waiting for the true costmap) or 'finish'."""
        if self.prior is None:
            return "render"
        if self.features is None:
            return "features"
        if self.config.method == "oracle" and self.true_cost is None:
            return "truth"
        return "finish"

    def _all_centres(self) -> np.ndarray:
        if self._centres is None:
            self._centres = self.prior.cell_centers_map().reshape(-1, 2)
        return self._centres

    def feature_points(self) -> np.ndarray:
        """(N, 2) map points [m] of the current feature chunk."""
        return self._all_centres()[self._chunk * self.chunk_points:(self._chunk + 1) * self.chunk_points]

    def _chunk_size(self) -> int:
        start = self._chunk * self.chunk_points
        return max(0, min(len(self._all_centres()), start + self.chunk_points) - start)

    def set_render(self, rgb: np.ndarray, depth: np.ndarray, info_hw: tuple[int, int], origin_xy,
                   camera_z_m: float) -> None:
        """The top-down render: rgb (H, W, 3) uint8, depth (H, W) below camera_z_m [m], the
        answer's info size and origin (the grid corner) [m]. InputError if they disagree."""
        if rgb.ndim != 3:
            raise InputError("render rgb encoding: expected rgb8 or bgr8")
        if depth.shape != rgb.shape[:2] or tuple(info_hw) != depth.shape:
            raise InputError(f"render sizes differ: rgb {rgb.shape[:2]}, depth {depth.shape}, "
                             f"info {info_hw[0]}x{info_hw[1]}")
        ox, oy = float(origin_xy[0]), float(origin_xy[1])
        if not (math.isfinite(ox) and math.isfinite(oy) and math.isfinite(camera_z_m)):
            raise InputError(f"render info.origin ({ox}, {oy}) or camera_z_m={camera_z_m} not finite")
        rgb = rgb.astype(np.float32) / 255.0
        height = camera_z_m - depth
        prior = initial_costmap_from_top_down(rgb, self.cell_size_m, ox, oy, scale=self.prior_scale)
        self._rgb, self._height, self.prior = rgb, height, prior

    def add_features(self, n_points: int, feature_dim: int, values) -> bool:
        """One chunk's answer (n_points, feature_dim, the flat values); InputError if it does not
        hold what it says. True once the raster is complete (self.features (H, W, D))."""
        part = self._chunk_size()
        n, dim = int(n_points), int(feature_dim)
        if n != part:
            raise InputError(f"n_points={n} but {part} points were asked for")
        if dim <= 0 or (self._chunks and dim != self._chunks[0].shape[1]):
            raise InputError(f"feature_dim={dim} (earlier chunks: "
                             f"{self._chunks[0].shape[1] if self._chunks else 'none'})")
        if len(values) != n * dim:
            raise InputError(f"features has {len(values)} values, n_points * feature_dim = {n * dim}")
        phi = np.asarray(values, dtype=np.float32).reshape(n, dim).copy()
        if not np.all(np.isfinite(phi)):
            raise InputError("features hold NaN or inf")
        self._chunks.append(phi)
        self._chunk += 1
        if self._chunk * self.chunk_points < len(self._all_centres()):
            return False
        h, w = self.prior.shape
        self.features = np.concatenate(self._chunks).reshape(h, w, -1)
        self._chunks = []
        return True

    def set_true_cost(self, grid: Grid2D) -> None:
        """The true costmap ('oracle'): costs clipped at lethal_cost; checked against the grid at finish."""
        self.true_cost = np.minimum(grid.data, self.config.lethal_cost).astype(np.float32)

    def finish(self) -> Grid2D:
        """Clusters and the updater; returns the first costmap (the prior, or the truth for 'oracle')."""
        # Clusters (the paper: Segment Anything; here unsupervised, docs/planning.md) from
        # the top-down rgb + height and the sub-cell texture of the feature rays: rock
        # fields are invisible at 1 m per pixel but raise the spread within a cell.
        oracle = None
        if self.config.method == "oracle":
            if self.true_cost.shape != self.prior.shape:
                raise NerfNavError(f"oracle grid {self.true_cost.shape} != global grid {self.prior.shape}")
            oracle = self.true_cost
        labels = segment_terrain(self._rgb, self._height, self.cell_size_m, self.cluster_config,
                                 cell_texture=cell_texture_from_features(self.features))
        self.labels = labels
        self.updater = GlobalCostmapUpdater(self.config, self.prior, labels, self.features, oracle)
        return self.updater.costmap

    # --- the loop ------------------------------------------------------------------
    @property
    def costmap(self) -> Grid2D:
        return self.updater.costmap

    def update(self, local: Grid2D) -> UpdateResult:
        """One local costmap (map frame): its known cells become the updater's samples."""
        result = self.updater.update(*local.known_cells_map())
        self.updates += 1
        return result
