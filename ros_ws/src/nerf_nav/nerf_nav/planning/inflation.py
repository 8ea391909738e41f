"""Footprint inflation of lethal cells (Nav2's inflation layer, simplified).

A* and the arc check treat the rover as a point on a 1 m grid; the rover is a
disk of radius ~0.6 m (sim RoverConfig.footprint_radius_m). A path through the
free cell next to a rock cell would clip the rock, and a rock field whose rocks
touch only some cells would look passable between them. So every cell whose
centre lies within `radius_m` of a lethal cell's centre is made lethal too, and
(optionally) cells within `decay_radius_m` get a cost that falls off linearly
from `decay_cost` to 0, which keeps paths off the edge of hazards.

High but passable cost (a KRR-predicted rock field is 5-9, not lethal) gets a halo
too, when `halo_slope_per_m` > 0: every cell takes at least max over its
neighbours of (neighbour cost - halo_slope_per_m * distance), a grey dilation with
a cone (scipy.ndimage.grey_dilation). A* otherwise routes along the field's very
edge, and the rover, which follows the path with look-ahead arcs, clips the corner.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy import ndimage

from nerf_nav.config_utils import doc_field, require
from nerf_nav.planning.grid import Grid2D


@dataclasses.dataclass(frozen=True)
class InflationConfig:
    """How lethal cells grow by the rover footprint."""

    radius_m: float = doc_field(1.2, "cells whose centre is within this of a lethal cell become lethal "
                                     "(footprint radius 0.6 m + half a 1 m cell) [m]; 0 disables")
    decay_radius_m: float = doc_field(5.0, "beyond radius_m, cells up to this distance get a decaying extra cost [m] "
                                           "(the rover's look-ahead arcs cut path corners by a few metres)")
    decay_cost: float = doc_field(3.0, "extra cost at radius_m, falling linearly to 0 at decay_radius_m [cost units]")
    halo_slope_per_m: float = doc_field(1.5, "cone halo of every cost: a cell costs at least a neighbour's cost minus "
                                             "this per metre of distance [cost units per m]; 0 disables")
    halo_radius_m: float = doc_field(5.0, "the cone halo reaches at most this far [m]")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(math.isfinite(self.radius_m) and self.radius_m >= 0, n, "radius_m", self.radius_m, "must be >= 0")
        require(math.isfinite(self.decay_radius_m) and self.decay_radius_m >= 0, n, "decay_radius_m",
                self.decay_radius_m, "must be >= 0")
        require(math.isfinite(self.decay_cost) and self.decay_cost >= 0, n, "decay_cost", self.decay_cost, ">= 0")
        for f in ("halo_slope_per_m", "halo_radius_m"):
            v = getattr(self, f)
            require(math.isfinite(v) and v >= 0, n, f, v, "must be finite and >= 0")


def inflate(grid: Grid2D, lethal_cost: float, config: InflationConfig) -> Grid2D:
    """A copy of `grid` whose lethal cells (cost >= lethal_cost) are grown by the footprint.

    Unknown (NaN) cells stay unknown unless they fall inside an inflated disk.
    """
    data = grid.data
    with np.errstate(invalid="ignore"):
        lethal = data >= lethal_cost
    if config.halo_slope_per_m > 0 and config.halo_radius_m >= grid.resolution_m:
        data = _cone_halo(data, grid.resolution_m, lethal_cost, config)
    if not lethal.any() or (config.radius_m <= 0 and config.decay_radius_m <= 0):
        return grid if data is grid.data else grid.with_data(data)
    # distance [m] from every cell centre to the nearest lethal cell centre
    dist = ndimage.distance_transform_edt(~lethal, sampling=grid.resolution_m)
    out = data.copy()
    out[dist <= config.radius_m + 1e-9] = lethal_cost
    if config.decay_radius_m > config.radius_m and config.decay_cost > 0:
        band = (dist > config.radius_m) & (dist <= config.decay_radius_m)
        extra = config.decay_cost * (config.decay_radius_m - dist[band]) / (config.decay_radius_m - config.radius_m)
        base = np.nan_to_num(out[band], nan=0.0)
        out[band] = np.minimum(base + extra, np.nextafter(np.float32(lethal_cost), np.float32(0)))
    return grid.with_data(out)


def _cone_halo(data: np.ndarray, resolution_m: float, lethal_cost: float, config: InflationConfig) -> np.ndarray:
    """max(cost, max over the disk of (neighbour cost - slope * distance)), below lethal; NaN kept."""
    r = int(math.floor(config.halo_radius_m / resolution_m))
    di, dj = np.mgrid[-r:r + 1, -r:r + 1]
    dist = np.hypot(di, dj) * resolution_m
    # outside the disk: a drop no cost survives
    structure = np.where(dist <= config.halo_radius_m + 1e-9, -config.halo_slope_per_m * dist, -2.0 * lethal_cost - 1.0)
    known = np.isfinite(data)
    filled = np.where(known, np.minimum(data, lethal_cost), 0.0).astype(np.float64)
    halo = ndimage.grey_dilation(filled, structure=structure, mode="nearest")
    below_lethal = np.nextafter(np.float32(lethal_cost), np.float32(0))
    out = np.where(known, np.maximum(data, np.minimum(halo, below_lethal)), data)
    return out.astype(data.dtype)


def inflate_near(grid: Grid2D, lethal_cost: float, config: InflationConfig, center_xy, reach_m: float) -> Grid2D:
    """`inflate(grid)` where a query within `reach_m` of `center_xy` can look; the raw grid elsewhere.

    Equal to `inflate` cell for cell on every cell within `reach_m` (per axis) of the
    centre: each of inflate's operations reaches at most its largest radius, so inflating a
    window padded by that radius gives the same values inside it. The arc selector needs
    the global layer only along its arcs (at most v * horizon from the rover): a window of
    ~50 x 50 cells instead of the whole 600 x 300 map (~40 ms) every frame. The result keeps
    the full grid's shape and pose, so sampling it indexes cells exactly as before.
    """
    res = grid.resolution_m
    if grid.origin_yaw_rad != 0.0:
        return inflate(grid, lethal_cost, config)  # rotated grids: not worth a special case
    reach_cells = int(math.ceil(reach_m / res)) + 1
    margin_cells = int(math.ceil(max(config.radius_m, config.decay_radius_m, config.halo_radius_m) / res)) + 1
    # the centre's cell, unclipped (a centre just off the grid still has cells within reach)
    ci, cj = (int(v) for v in grid.cell_index(np.array([float(center_xy[0]), float(center_xy[1])])))
    h, w = grid.shape
    inner = [max(0, ci - reach_cells), min(h, ci + reach_cells + 1), max(0, cj - reach_cells), min(w, cj + reach_cells + 1)]
    if inner[0] >= inner[1] or inner[2] >= inner[3]:
        return grid  # no cell of the grid is within reach
    pad = reach_cells + margin_cells
    i0, i1 = max(0, ci - pad), min(h, ci + pad + 1)
    j0, j1 = max(0, cj - pad), min(w, cj + pad + 1)
    window = inflate(Grid2D(grid.data[i0:i1, j0:j1], res, grid.origin_x_m + j0 * res, grid.origin_y_m + i0 * res),
                     lethal_cost, config)
    out = grid.data.copy()
    out[inner[0]:inner[1], inner[2]:inner[3]] = window.data[inner[0] - i0:inner[1] - i0, inner[2] - j0:inner[3] - j0]
    return grid.with_data(out)
