"""A hand-built NerfMap with known colour/elevation (shared by the NeRF-core tests)."""
from __future__ import annotations

import numpy as np
import torch

from nerf_nav.nerf.map import FeatureConfig, NerfMap
from nerf_nav.nerf.model import ModelConfig, TerrainField

# Known analytic map: elevation h = A_X * x + A_Y * y + H0 [m], colour logits linear in
# x, y. Both are exact under bilinear interpolation on a single-level grid.
A_X, A_Y, H0 = 0.05, -0.02, 1.0
AABB = np.array([[-10.0, -5.0, -2.0], [10.0, 5.0, 4.0]])


def linear_height(xy: np.ndarray) -> np.ndarray:
    return A_X * xy[:, 0] + A_Y * xy[:, 1] + H0


def linear_color(xy: np.ndarray) -> np.ndarray:
    logits = np.stack([0.1 * xy[:, 0], 0.2 * xy[:, 1], 0.05 * (xy[:, 0] + xy[:, 1])], -1)
    return 1.0 / (1.0 + np.exp(-logits))


def make_known_map(feature_config: FeatureConfig | None = None) -> NerfMap:
    """A NerfMap whose colour/elevation are the linear functions above."""
    cfg = ModelConfig(color_cell_m=0.5, color_levels=1, height_cell_m=0.5, height_levels=1)
    field = TerrainField(AABB, cfg)
    with torch.no_grad():
        for grid in (field.color_grids[0], field.height_grids[0]):
            _, c, ny, nx = grid.shape
            xs = np.linspace(AABB[0, 0], AABB[1, 0], nx)
            ys = np.linspace(AABB[0, 1], AABB[1, 1], ny)
            gx, gy = np.meshgrid(xs, ys)
            xy = np.stack([gx.ravel(), gy.ravel()], -1)
            if c == 3:
                vals = np.stack([0.1 * xy[:, 0], 0.2 * xy[:, 1], 0.05 * (xy[:, 0] + xy[:, 1])], -1)
                grid.copy_(torch.from_numpy(vals.T.reshape(1, 3, ny, nx)).float())
            else:
                vals = linear_height(xy) - float(field.base_height)
                grid.copy_(torch.from_numpy(vals.reshape(1, 1, ny, nx)).float())
    return NerfMap(field, sharpness=200.0, metadata={"scenario": "known"}, feature_config=feature_config, device="cpu")
