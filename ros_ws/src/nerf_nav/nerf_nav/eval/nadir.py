"""Nadir (straight down) renders of a simulated site with the simulator's renderer.

`top_down_render` tiles a region with square nadir views from a fixed altitude above
each tile's centre and stitches them into a grid-layout image (row 0 = south, like the
maps) plus the surface height seen in each pixel; evaluations compare segmentations of
such renders with the simulator's rock-field truth. Needs the renderer's EGL context.
"""
from __future__ import annotations

import math

import numpy as np


def top_down_render(world, region, px_m: float = 0.1, tile_m: float = 30.0,
                    alt_m: float = 60.0) -> tuple[np.ndarray, np.ndarray]:
    """Nadir top-down render of `region` (x_min..x_max, y_min..y_max) of `world`, in tiles
    of tile_m seen from alt_m above each tile's ground, at px_m per pixel.

    Returns (rgb (H, W, 3) uint8, height (H, W) float32 [m]), grid layout (row 0 at y_min).
    """
    from nerf_nav.sim.camera import PinholeCamera
    from nerf_nav.sim.renderer import TerrainRenderer

    rend = TerrainRenderer(world, rock_max_distance_m=None, shadow_max_distance_m=300.0, min_rock_px=0.3)
    n = int(round(tile_m / px_m))
    cam = PinholeCamera(n, n, math.degrees(2 * math.atan(tile_m / 2 / alt_m)))
    w = int(round((region.x_max - region.x_min) / px_m))
    h = int(round((region.y_max - region.y_min) / px_m))
    rgb = np.zeros((h, w, 3), np.uint8)
    hgt = np.zeros((h, w), np.float32)
    for ty in range(int(math.ceil(h / n))):
        for tx in range(int(math.ceil(w / n))):
            cx = region.x_min + (tx + 0.5) * tile_m
            cy = region.y_min + (ty + 0.5) * tile_m
            zg = float(world.ground_height_at(np.array([cx]), np.array([cy]))[0])
            c2w = np.eye(4)
            c2w[:3, 0], c2w[:3, 1], c2w[:3, 2] = [1, 0, 0], [0, -1, 0], [0, 0, -1]  # looking straight down
            c2w[:3, 3] = [cx, cy, zg + alt_m]
            res = rend.render(c2w, cam, with_depth=True, lod_center_xy=np.array([cx, cy]))
            i0, j0 = ty * n, tx * n
            hh, ww = min(n, h - i0), min(n, w - j0)
            rgb[i0:i0 + hh, j0:j0 + ww] = res.rgb[::-1][:hh, :ww]  # image row 0 = north -> grid row 0 = south
            hgt[i0:i0 + hh, j0:j0 + ww] = (zg + alt_m - res.depth[::-1])[:hh, :ww]
    rend.release()
    return rgb, hgt
