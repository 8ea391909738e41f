"""Terrain cast shadows: the sun horizon height S(x, y) of a height field (map metres)."""
from __future__ import annotations

import math

import numpy as np

from nerf_nav.sim.heightfield import HeightGrid


def sun_horizon_grid(height_fn, extent: tuple[float, float, float, float], res: float,
                     sun_dir: np.ndarray, reach_m: float) -> HeightGrid:
    """Lowest height from which the sun is visible, S(x, y), on an axis-aligned grid over ``extent``.

    A point (x, y, z) is in the terrain's cast shadow iff z < S(x, y). S is the running
    maximum of h(p + t u) - t tan(elevation) over t in (0, reach_m] along the horizontal
    direction u towards the sun, computed by one sweep on a grid rotated to u (spacing
    ``res``) and resampled bilinearly. Rocks are not included (the renderer's sun depth map
    handles them). Returns -1e6 where no occluder exists (sun at zenith: everywhere).
    """
    from scipy.ndimage import map_coordinates

    x_min, y_min, x_max, y_max = extent
    nx = int(math.ceil((x_max - x_min) / res)) + 1
    ny = int(math.ceil((y_max - y_min) / res)) + 1
    s = np.asarray(sun_dir, dtype=np.float64)
    horiz = math.hypot(s[0], s[1])
    if horiz < 1e-6:
        return HeightGrid(np.full((ny, nx), -1e6, np.float32), x_min, y_min, res)
    u = s[:2] / horiz  # towards the sun
    v = np.array([-u[1], u[0]])
    tan_el = s[2] / horiz
    corners = np.array([[x_min, y_min], [x_max, y_min], [x_min, y_max], [x_max, y_max]])
    a, b = corners @ u, corners @ v
    a0, a1 = a.min(), a.max() + reach_m
    b0, b1 = b.min(), b.max()
    na = int(math.ceil((a1 - a0) / res)) + 2
    nb = int(math.ceil((b1 - b0) / res)) + 2
    aa = a0 + np.arange(na) * res
    bb = b0 + np.arange(nb) * res
    px = aa[None, :] * u[0] + bb[:, None] * v[0]
    py = aa[None, :] * u[1] + bb[:, None] * v[1]
    h = np.asarray(height_fn(px, py), dtype=np.float64)  # (nb, na)
    srot = np.empty_like(h)
    srot[:, -1] = -1e6
    drop = res * tan_el
    for j in range(na - 2, -1, -1):  # sweep away from the sun
        np.maximum(h[:, j + 1], srot[:, j + 1], out=srot[:, j])
        srot[:, j] -= drop
    xs = x_min + np.arange(nx) * res
    ys = y_min + np.arange(ny) * res
    gx, gy = np.meshgrid(xs, ys)
    ca = ((gx * u[0] + gy * u[1]) - a0) / res
    cb = ((gx * v[0] + gy * v[1]) - b0) / res
    out = map_coordinates(srot, [cb.ravel(), ca.ravel()], order=1, mode="nearest").reshape(ny, nx)
    return HeightGrid(out.astype(np.float32), x_min, y_min, res)
