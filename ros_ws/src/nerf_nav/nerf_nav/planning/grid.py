"""A 2-D cost grid with a pose in its frame (the typed container every planner stage passes).

Layout follows nav_msgs/OccupancyGrid: cell (i, j) is row i, column j; column j runs
along the grid's own x axis, row i along its own y axis; the grid's corner (the
outer corner of cell (0, 0), not its centre) sits at (origin_x_m, origin_y_m) in the
parent frame, rotated by origin_yaw_rad. The centre of cell (i, j) is at grid-frame
((j + 0.5) * res, (i + 0.5) * res). Costs are float32 in "cost units" (docs/method.md
section 4: w_slope * slope + w_rough * roughness ...), NaN = unknown.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from nerf_nav.errors import InputError


@dataclasses.dataclass(frozen=True)
class Grid2D:
    """A cost raster with its pose.

    Attributes:
        data: (H, W) float32 cost per cell [cost units], NaN = unknown.
        resolution_m: cell edge length [m].
        origin_x_m: x of the grid corner (outer corner of cell (0, 0)) in the parent frame [m].
        origin_y_m: y of that corner [m].
        origin_yaw_rad: rotation of the grid's x axis w.r.t. the parent x axis [rad].
    """

    data: np.ndarray
    resolution_m: float
    origin_x_m: float = 0.0
    origin_y_m: float = 0.0
    origin_yaw_rad: float = 0.0

    def __post_init__(self) -> None:
        data = np.asarray(self.data)
        if data.ndim != 2:
            raise InputError(f"Grid2D.data must be 2-D (H, W), got shape {data.shape}")
        if data.dtype != np.float32:
            data = data.astype(np.float32)
        object.__setattr__(self, "data", data)
        if not (math.isfinite(self.resolution_m) and self.resolution_m > 0):
            raise InputError(f"Grid2D.resolution_m={self.resolution_m!r}: must be finite and > 0")
        for name in ("origin_x_m", "origin_y_m", "origin_yaw_rad"):
            if not math.isfinite(getattr(self, name)):
                raise InputError(f"Grid2D.{name}={getattr(self, name)!r}: must be finite")

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W) in cells."""
        return self.data.shape  # type: ignore[return-value]

    def with_data(self, data: np.ndarray) -> "Grid2D":
        """The same pose and resolution with other (H, W) data."""
        if np.shape(data) != self.data.shape:
            raise InputError(f"with_data: shape {np.shape(data)} != {self.data.shape}")
        return dataclasses.replace(self, data=np.asarray(data, dtype=np.float32))

    def _rot(self) -> tuple[float, float]:
        return math.cos(self.origin_yaw_rad), math.sin(self.origin_yaw_rad)

    def grid_to_parent(self, gxy: np.ndarray) -> np.ndarray:
        """Grid-frame metres (..., 2) -> parent-frame metres (..., 2)."""
        c, s = self._rot()
        gxy = np.asarray(gxy, dtype=np.float64)
        x = self.origin_x_m + c * gxy[..., 0] - s * gxy[..., 1]
        y = self.origin_y_m + s * gxy[..., 0] + c * gxy[..., 1]
        return np.stack([x, y], axis=-1)

    def parent_to_grid(self, xy: np.ndarray) -> np.ndarray:
        """Parent-frame metres (..., 2) -> grid-frame metres (..., 2)."""
        c, s = self._rot()
        xy = np.asarray(xy, dtype=np.float64)
        dx = xy[..., 0] - self.origin_x_m
        dy = xy[..., 1] - self.origin_y_m
        return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)

    def cell_centers_map(self) -> np.ndarray:
        """(H, W, 2) parent-frame (map) coordinates of every cell centre [m]."""
        h, w = self.shape
        jj, ii = np.meshgrid(np.arange(w), np.arange(h))
        g = np.stack([(jj + 0.5) * self.resolution_m, (ii + 0.5) * self.resolution_m], axis=-1)
        return self.grid_to_parent(g)

    def cell_center(self, i: int, j: int) -> np.ndarray:
        """(2,) parent-frame centre of cell (i, j) [m]."""
        return self.grid_to_parent(np.array([(j + 0.5) * self.resolution_m, (i + 0.5) * self.resolution_m]))

    def cell_index(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Parent-frame points (..., 2) [m] -> float (row, col) floor indices, not clipped to
        the grid (a point off the grid has indices outside it; NaN for non-finite points)."""
        xy = np.asarray(xy, dtype=np.float64)
        if xy.shape[-1:] != (2,):
            raise InputError(f"world_to_cell: points must have shape (..., 2), got {xy.shape}")
        g = self.parent_to_grid(xy)
        with np.errstate(invalid="ignore"):
            return np.floor(g[..., 1] / self.resolution_m), np.floor(g[..., 0] / self.resolution_m)

    def world_to_cell(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Parent-frame points (..., 2) [m] -> (i, j, inside): int64 row/col and a bool mask.

        i, j are floor indices (valid only where inside is True).
        """
        i, j = self.cell_index(xy)
        h, w = self.shape
        inside = np.isfinite(i) & np.isfinite(j) & (i >= 0) & (i < h) & (j >= 0) & (j < w)
        i = np.where(inside, i, 0).astype(np.int64)
        j = np.where(inside, j, 0).astype(np.int64)
        return i, j, inside

    def sample(self, xy: np.ndarray) -> np.ndarray:
        """Cost at parent-frame points (..., 2) [m] (nearest cell); NaN outside or unknown."""
        i, j, inside = self.world_to_cell(xy)
        out = self.data[i, j].astype(np.float32)
        out[~inside] = np.nan
        return out

    def known_cells_map(self) -> tuple[np.ndarray, np.ndarray]:
        """Samples of the known cells: ((N, 2) parent-frame centres [m], (N,) float64 costs).

        This is the local-costmap -> global-samples conversion of docs/method.md section 7 step 1
        (call it on the map-frame local grid).
        """
        known = np.isfinite(self.data)
        return self.cell_centers_map()[known], self.data[known].astype(np.float64)
