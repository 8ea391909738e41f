"""k-d tree over rock centres: rock surface heights and footprint contacts (map metres)."""
from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial import cKDTree

from nerf_nav.config_utils import doc_field, require
from nerf_nav.sim.rocks import RockSet


@dataclasses.dataclass(frozen=True)
class RockIndexConfig:
    """Look-up settings of ``RockIndex``."""

    k_nearest_count: int = doc_field(6, "Rocks (nearest centres) whose surfaces a height query checks [count].")

    def __post_init__(self) -> None:
        require(self.k_nearest_count >= 1, type(self).__name__, "k_nearest_count", self.k_nearest_count, "must be >= 1")


class RockIndex:
    """k-d tree over rock centres for height and contact queries."""

    def __init__(self, rocks: RockSet, config: RockIndexConfig | None = None) -> None:
        self.config = config or RockIndexConfig()
        self.rocks = rocks
        self.r_max = float(rocks.radius_max.max()) if len(rocks) else 0.0
        self._tree = cKDTree(np.column_stack([rocks.x, rocks.y])) if len(rocks) else None

    def rock_height(self, x: np.ndarray, y: np.ndarray, k: int | None = None) -> np.ndarray:
        """Height of rock surfaces above the ground at (x, y) [m] (0 off rocks), vectorised.

        ``k``: rocks checked per point (default ``config.k_nearest_count``).
        """
        if k is None:
            k = self.config.k_nearest_count
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        shape = np.broadcast(x, y).shape
        out = np.zeros(shape)
        if self._tree is None:
            return out
        pts = np.column_stack([np.broadcast_to(x, shape).ravel(), np.broadcast_to(y, shape).ravel()])
        k = min(k, len(self.rocks))
        dist, idx = self._tree.query(pts, k=k, distance_upper_bound=self.r_max + 1e-9)
        dist = dist.reshape(len(pts), -1)
        idx = idx.reshape(len(pts), -1)
        valid = np.isfinite(dist)
        idx_c = np.where(valid, idx, 0)
        r = self.rocks
        dx = pts[:, 0:1] - r.x[idx_c]
        dy = pts[:, 1:2] - r.y[idx_c]
        c, s = np.cos(r.yaw[idx_c]), np.sin(r.yaw[idx_c])
        u = (c * dx + s * dy) / r.r1[idx_c]
        v = (-s * dx + c * dy) / r.r2[idx_c]
        q = 1.0 - u * u - v * v
        h = np.where(valid & (q > 0), r.height[idx_c] * np.sqrt(np.clip(q, 0, None)), 0.0)
        return h.max(axis=1).reshape(shape)

    def in_disk(self, x: float, y: float, radius: float) -> np.ndarray:
        """Indices of rocks whose (bounding-circle) footprint overlaps a disk [m]."""
        if self._tree is None:
            return np.zeros(0, dtype=np.intp)
        cand = np.asarray(self._tree.query_ball_point((x, y), radius + self.r_max), dtype=np.intp)
        if cand.size == 0:
            return cand
        r = self.rocks
        d = np.hypot(r.x[cand] - x, r.y[cand] - y)
        return np.sort(cand[d < radius + r.radius_max[cand]])
