"""Craters of the procedural terrain: Poisson sampling with a power-law size distribution,
the bowl / rim / ejecta profile, and stamping profiles into a height grid (map metres)."""
from __future__ import annotations

import dataclasses

import numpy as np

from nerf_nav.sim.scenario import CraterParams


@dataclasses.dataclass(frozen=True)
class Craters:
    """Crater list: centre (x, y) [m], diameter [m]."""

    x: np.ndarray
    y: np.ndarray
    d: np.ndarray


def sample_craters(params: CraterParams, extent: tuple[float, float, float, float], rng: np.random.Generator,
                   keep_out: list[tuple[float, float]]) -> Craters:
    """Poisson craters over ``extent`` with a truncated power-law size distribution."""
    x_min, y_min, x_max, y_max = extent
    area_km2 = (x_max - x_min) * (y_max - y_min) / 1e6
    n = rng.poisson(params.density_per_km2 * area_km2)
    a = params.sfd_exponent
    dmin, dmax = params.min_diameter_m, params.max_diameter_m
    # inverse CDF of N(>D) ~ D^-a truncated to [dmin, dmax]
    u = rng.random(n)
    cmax = 1.0 - (dmax / dmin) ** (-a)
    d = dmin * (1.0 - u * cmax) ** (-1.0 / a)
    x = rng.uniform(x_min, x_max, n)
    y = rng.uniform(y_min, y_max, n)
    ok = np.ones(n, dtype=bool)
    for kx, ky in keep_out:
        ok &= np.hypot(x - kx, y - ky) > 0.75 * d + params.keep_out_m
    return Craters(x=x[ok], y=y[ok], d=d[ok])


def crater_profile(r_norm: np.ndarray, depth: float, rim: float) -> np.ndarray:
    """Height offset [m] of a bowl crater at radius r/R: bowl, raised rim at r=R, ejecta decay."""
    inside = r_norm < 1.0
    out = np.empty_like(r_norm)
    # bowl: parabola from -depth at the centre to +rim at the rim crest
    out[inside] = -depth + (depth + rim) * r_norm[inside] ** 2
    ro = r_norm[~inside]
    out[~inside] = rim * np.clip((1.6 - ro) / 0.6, 0.0, 1.0) ** 2  # ejecta blanket falls to 0 by 1.6 R
    return out


def add_craters(grid_z: np.ndarray, x0: float, y0: float, res: float, craters: Craters, params: CraterParams,
                weight: np.ndarray | None = None) -> None:
    """Add crater profiles to ``grid_z`` in place (each touches a 3.2 R square)."""
    ny, nx = grid_z.shape
    for cx, cy, d in zip(craters.x, craters.y, craters.d):
        radius = 0.5 * d
        reach = 1.6 * radius
        j0 = max(int((cx - reach - x0) / res), 0)
        j1 = min(int((cx + reach - x0) / res) + 2, nx)
        i0 = max(int((cy - reach - y0) / res), 0)
        i1 = min(int((cy + reach - y0) / res) + 2, ny)
        if j0 >= j1 or i0 >= i1:
            continue
        xs = x0 + np.arange(j0, j1) * res
        ys = y0 + np.arange(i0, i1) * res
        r = np.hypot(xs[None, :] - cx, ys[:, None] - cy) / radius
        dz = crater_profile(r, params.depth_ratio * d, params.rim_height_ratio * d).astype(np.float32)
        if weight is not None:
            dz *= weight[i0:i1, j0:j1]
        grid_z[i0:i1, j0:j1] += dz
