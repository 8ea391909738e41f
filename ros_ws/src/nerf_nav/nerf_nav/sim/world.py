"""The simulated world: terrain + rocks + sun, and its ground truth (docs/method.md sections 1, 6, 8).

``World`` answers geometric queries (heights, normals, rock contacts) and builds the
``GroundTruth`` grids: the true traversal cost C*, the rock-hazard mask, the rock
field mask and the top-down-intensity prior the mission would have had.

True cost C* [cost per metre driven, dimensionless]:
    C* = slope_weight * slope + roughness_weight * roughness + rock_contact_cost * contacts_per_m
  * slope: |grad z| of the ground in the cell [m/m];
  * roughness: standard deviation [m] of the surface heights (ground + rocks) in the
    cell after removing the best-fit plane (as the local costmap measures it);
  * contacts_per_m: expected passable-rock contacts per metre driven through the cell,
    = n_rocks/area * (footprint diameter + rock diameter) [1/m];
  * cells touched by a rock taller than the rover clearance are ``lethal_cost`` and
    marked in ``rock_mask``.
Defaults follow the authors' code (1.0 * slope + 20 * roughness).

Prior (paper's "basic strategy"): ``prior_cost = 0.1 * mean(RGB)/255`` of a top-down
image at the cell size. Orbital imagery does not resolve 0.1-0.4 m rocks, so the image
is the shaded regolith (albedo x Lambert, gamma-encoded like the renderer) without
rocks: inside and outside a rock field it has the same statistics.

Grids follow nav_msgs/OccupancyGrid: row i <-> y = origin_y + (i + 0.5) * res,
column j <-> x = origin_x + (j + 0.5) * res.
"""
from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import InputError
from nerf_nav.sim.scenario import Region, Scenario
from nerf_nav.sim.terrain import (HeightGrid, RockIndex, RockSet, build_grids, in_rock_field, sample_rocks)

_LOG = logging.getLogger(__name__)


@dataclasses.dataclass(frozen=True)
class GroundTruthConfig:
    """Weights of the true cost C* (see module docstring)."""

    slope_weight: float = doc_field(1.0, "cost per unit slope [cost per (m/m)]")
    roughness_weight: float = doc_field(20.0, "cost per metre of height standard deviation [cost/m]")
    rock_contact_cost: float = doc_field(1.0, "true cost of one contact with a passable rock [cost*m]")
    footprint_radius_m: float = doc_field(0.6, "rover footprint radius used for contacts_per_m [m]")
    clearance_m: float = doc_field(0.12, "rocks protruding more than this are hazards (lethal) [m]")
    lethal_cost: float = doc_field(1000.0, "C* of cells touched by a hazardous rock [cost per m]")
    samples_per_cell: int = doc_field(0, "height samples per cell side for roughness (0: cell / terrain res, >= 2)")

    def __post_init__(self) -> None:
        for name in ("slope_weight", "roughness_weight", "rock_contact_cost", "footprint_radius_m", "clearance_m",
                     "lethal_cost"):
            require(getattr(self, name) >= 0, "GroundTruthConfig", name, getattr(self, name), "must be >= 0")
        require(self.samples_per_cell >= 0, "GroundTruthConfig", "samples_per_cell", self.samples_per_cell,
                "must be >= 0")


@dataclasses.dataclass(frozen=True)
class GroundTruth:
    """Ground-truth grids over the region (OccupancyGrid layout, see module docstring)."""

    cost: np.ndarray  # (H, W) float32 C* [cost per m]; lethal_cost where rock_mask
    passable_cost: np.ndarray  # (H, W) float32 C* without the lethal term [cost per m]
    slope: np.ndarray  # (H, W) float32 [m/m]
    roughness_m: np.ndarray  # (H, W) float32 [m]
    rock_mask: np.ndarray  # (H, W) bool: touched by a rock taller than clearance
    rock_field_mask: np.ndarray  # (H, W) bool: cell centre inside a scenario rock field
    prior_cost: np.ndarray  # (H, W) float32 0.1*mean(RGB)/255 of a rock-free top-down image
    top_down_rgb: np.ndarray  # (H, W, 3) uint8 that image (row 0 = south, like the grids)
    origin_xy: tuple[float, float]  # lower-left corner [m]
    resolution_m: float  # cell size [m]

    @property
    def shape(self) -> tuple[int, int]:
        return self.cost.shape  # type: ignore[return-value]

    def cell_of(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(row, col) integer indices of points (may be out of range)."""
        j = np.floor((np.asarray(x) - self.origin_xy[0]) / self.resolution_m).astype(np.intp)
        i = np.floor((np.asarray(y) - self.origin_xy[1]) / self.resolution_m).astype(np.intp)
        return i, j

    def lookup(self, grid: np.ndarray, x: np.ndarray, y: np.ndarray, outside: float = np.nan) -> np.ndarray:
        """Nearest-cell value of ``grid`` at points; ``outside`` off the grid."""
        i, j = self.cell_of(x, y)
        h, w = grid.shape[:2]
        ok = (i >= 0) & (i < h) & (j >= 0) & (j < w)
        out = np.full(np.shape(i), outside, dtype=np.float64)
        out[ok] = grid[i[ok], j[ok]]
        return out


class World:
    """Terrain heights, albedo, rocks and sun of one scenario. No rclpy, no GL."""

    def __init__(self, region: Region, coarse: HeightGrid, fine: HeightGrid, albedo: HeightGrid, rocks: RockSet,
                 sun_dir: tuple[float, float, float], sun_irradiance: float = 3.2, sun_ambient: float = 0.04,
                 scenario: Scenario | None = None) -> None:
        self.region = region
        self.coarse = coarse
        self.fine = fine
        self.albedo = albedo
        self.rocks = rocks
        self.rock_index = RockIndex(rocks)
        s = np.asarray(sun_dir, dtype=np.float64)
        self.sun_dir = s / np.linalg.norm(s)
        self.sun_irradiance = float(sun_irradiance)
        self.sun_ambient = float(sun_ambient)
        self.scenario = scenario

    # ------------------------------------------------------------ construction
    @classmethod
    def from_scenario(cls, scenario: Scenario) -> "World":
        """Generate the terrain and rocks of a scenario (deterministic in its seeds)."""
        coarse, fine, albedo, craters = build_grids(scenario)
        rng = np.random.default_rng([scenario.terrain_seed, scenario.seed, 3])
        m = scenario.terrain.fine_margin_m - 25.0  # rocks stay inside the un-tapered fine grid
        reg = scenario.region
        extent = (reg.x_min - m, reg.y_min - m, reg.x_max + m, reg.y_max + m)
        world_tmp = cls(reg, coarse, fine, albedo, RockSet.empty(), scenario.sun.direction())
        rocks = sample_rocks(scenario, world_tmp.ground_height_at, rng, extent)
        _LOG.info("world %s: fine grid %s @ %.2f m, coarse %s @ %.1f m, %d craters, %d rocks",
                  scenario.name, fine.z.shape, fine.res, coarse.z.shape, coarse.res, len(craters.d), len(rocks))
        return cls(reg, coarse, fine, albedo, rocks, scenario.sun.direction(), scenario.sun.irradiance,
                   scenario.sun.ambient, scenario)

    @classmethod
    def from_height_function(cls, region: Region, fn, resolution_m: float = 0.25, margin_m: float = 50.0,
                             rocks: RockSet | None = None, albedo: float = 0.3,
                             sun_dir: tuple[float, float, float] = (0.0, -0.5, 0.866)) -> "World":
        """A world with heights ``fn(x, y)`` (vectorised) and optional rocks (tests, examples)."""
        def grid(res: float, margin: float) -> HeightGrid:
            x0, y0 = region.x_min - margin, region.y_min - margin
            nx = int(math.ceil((region.width_m + 2 * margin) / res)) + 1
            ny = int(math.ceil((region.height_m + 2 * margin) / res)) + 1
            xs = x0 + np.arange(nx) * res
            ys = y0 + np.arange(ny) * res
            z = np.broadcast_to(np.asarray(fn(xs[None, :], ys[:, None]), dtype=np.float32), (ny, nx))
            return HeightGrid(np.ascontiguousarray(z), x0, y0, res)
        fine = grid(resolution_m, margin_m)
        coarse = grid(max(2.0, resolution_m), margin_m + 400.0)
        alb = HeightGrid(np.full(coarse.z.shape, albedo, np.float32), coarse.x0, coarse.y0, coarse.res)
        rocks = rocks if rocks is not None else RockSet.empty()
        return cls(region, coarse, fine, alb, rocks, sun_dir)

    # ------------------------------------------------------------ queries
    def ground_height_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height without rocks [m] at map points (vectorised, any shape)."""
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        x, y = np.broadcast_arrays(x, y)
        inside = self.fine.contains(x, y)
        out = self.coarse.sample(x, y)
        if np.any(inside):
            out = np.where(inside, self.fine.sample(x, y), out)
        return out

    def height_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Surface height including rocks [m] at map points (vectorised)."""
        return self.ground_height_at(x, y) + self.rock_index.rock_height(x, y)

    def albedo_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Regolith albedo (0..1) at map points (low-frequency part; the renderer adds fine texture)."""
        return self.albedo.sample(x, y)

    def ground_gradient_at(self, x: np.ndarray, y: np.ndarray,
                           step_m: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(dz/dx, dz/dy) of the ground [m/m] by central differences of ``step_m`` (default: fine resolution)."""
        h = step_m if step_m is not None else self.fine.res
        gx = (self.ground_height_at(x + h, y) - self.ground_height_at(x - h, y)) / (2 * h)
        gy = (self.ground_height_at(x, y + h) - self.ground_height_at(x, y - h)) / (2 * h)
        return gx, gy

    def terrain_aabb(self, margin_z_m: float = 1.0) -> list[list[float]]:
        """[[xmin, ymin, zmin], [xmax, ymax, zmax]] of the region's terrain incl. rocks [m]."""
        r = self.region
        z = self.fine.z
        j0 = max(int((r.x_min - self.fine.x0) / self.fine.res), 0)
        j1 = int((r.x_max - self.fine.x0) / self.fine.res) + 2
        i0 = max(int((r.y_min - self.fine.y0) / self.fine.res), 0)
        i1 = int((r.y_max - self.fine.y0) / self.fine.res) + 2
        sub = z[i0:i1, j0:j1]
        rock_top = float((self.rocks.z_base + self.rocks.height).max()) if len(self.rocks) else -np.inf
        zmax = max(float(sub.max()), rock_top)
        return [[r.x_min, r.y_min, float(sub.min()) - margin_z_m], [r.x_max, r.y_max, zmax + margin_z_m]]

    # ------------------------------------------------------------ ground truth
    def ground_truth(self, cell_size_m: float = 1.0, config: GroundTruthConfig | None = None) -> GroundTruth:
        """Ground-truth grids over the region at ``cell_size_m`` (see module docstring)."""
        if not cell_size_m > 0:
            raise InputError(f"cell_size_m={cell_size_m!r}: must be > 0")
        cfg = config or GroundTruthConfig()
        reg = self.region
        w = int(math.ceil(reg.width_m / cell_size_m - 1e-9))
        h = int(math.ceil(reg.height_m / cell_size_m - 1e-9))
        ox, oy = reg.x_min, reg.y_min
        xc = ox + (np.arange(w) + 0.5) * cell_size_m
        yc = oy + (np.arange(h) + 0.5) * cell_size_m
        # --- slope of the ground at cell scale
        gx, gy = self.ground_gradient_at(xc[None, :], yc[:, None], step_m=0.5 * cell_size_m)
        slope = np.hypot(gx, gy)
        # --- roughness of the ground: detrended std of m x m samples per cell
        m = cfg.samples_per_cell or max(2, int(round(cell_size_m / self.fine.res)))
        off = (np.arange(m) + 0.5) / m - 0.5  # sub-sample offsets in cell units
        su, sv = np.meshgrid(off, off)  # (m, m)
        su, sv = su.ravel(), sv.ravel()
        design = np.column_stack([np.ones_like(su), su, sv])
        proj = np.eye(m * m) - design @ np.linalg.pinv(design)  # residual projector
        var_g = np.empty((h, w))
        rows_per_chunk = max(1, 200_000 // max(w * m * m, 1) + 1)
        for i0 in range(0, h, rows_per_chunk):
            i1 = min(h, i0 + rows_per_chunk)
            X = xc[None, :, None] + su[None, None, :] * cell_size_m
            Y = yc[i0:i1, None, None] + sv[None, None, :] * cell_size_m
            z = self.ground_height_at(np.broadcast_to(X, (i1 - i0, w, m * m)), np.broadcast_to(Y, (i1 - i0, w, m * m)))
            res = z @ proj.T
            var_g[i0:i1] = (res ** 2).mean(axis=2)
        # --- rocks: closed-form moments of hemi-ellipsoids, binned by centre
        r = self.rocks
        area = cell_size_m ** 2
        s1 = np.zeros((h, w))
        s2 = np.zeros((h, w))
        n_pass = np.zeros((h, w))
        rock_mask = np.zeros((h, w), dtype=bool)
        if len(r):
            ii = np.floor((r.y - oy) / cell_size_m).astype(np.intp)
            jj = np.floor((r.x - ox) / cell_size_m).astype(np.intp)
            ok = (ii >= 0) & (ii < h) & (jj >= 0) & (jj < w)
            a_r = math.pi * r.r1 * r.r2
            np.add.at(s1, (ii[ok], jj[ok]), ((2.0 / 3.0) * a_r * r.height)[ok])
            np.add.at(s2, (ii[ok], jj[ok]), (0.5 * a_r * r.height ** 2)[ok])
            hazard = r.height > cfg.clearance_m
            pas = ok & ~hazard
            np.add.at(n_pass, (ii[pas], jj[pas]), 1.0)
            # hazards mark every cell their footprint bounding box touches
            rm = r.radius_max
            for dx in (-1, 1):
                for dy in (-1, 1):
                    hi = np.floor((r.y + dy * rm - oy) / cell_size_m).astype(np.intp)
                    hj = np.floor((r.x + dx * rm - ox) / cell_size_m).astype(np.intp)
                    sel = hazard & (hi >= 0) & (hi < h) & (hj >= 0) & (hj < w)
                    rock_mask[hi[sel], hj[sel]] = True
        var_rock = np.clip(s2 / area - (s1 / area) ** 2, 0.0, None)
        roughness = np.sqrt(var_g + var_rock)
        low = r.height <= cfg.clearance_m
        mean_d = float(np.mean(r.diameter[low])) if np.any(low) else 0.0  # passable rocks' mean diameter
        contacts_per_m = n_pass / area * (2 * cfg.footprint_radius_m + mean_d)
        passable = cfg.slope_weight * slope + cfg.roughness_weight * roughness + cfg.rock_contact_cost * contacts_per_m
        cost = np.where(rock_mask, cfg.lethal_cost, passable)
        # --- rock field mask
        field_mask = np.zeros((h, w), dtype=bool)
        if self.scenario is not None:
            XX, YY = np.meshgrid(xc, yc)
            for fld in self.scenario.rock_fields:
                field_mask |= in_rock_field(fld, XX, YY)
        # --- prior from a rock-free top-down image
        rgb = self.top_down_ground_rgb(xc, yc, cell_size_m)
        prior = 0.1 * rgb.astype(np.float64).mean(axis=2) / 255.0
        return GroundTruth(cost=cost.astype(np.float32), passable_cost=passable.astype(np.float32),
                           slope=slope.astype(np.float32), roughness_m=roughness.astype(np.float32),
                           rock_mask=rock_mask, rock_field_mask=field_mask, prior_cost=prior.astype(np.float32),
                           top_down_rgb=rgb, origin_xy=(ox, oy), resolution_m=float(cell_size_m))

    def top_down_ground_rgb(self, xc: np.ndarray, yc: np.ndarray, cell_size_m: float) -> np.ndarray:
        """Rock-free top-down image at cell centres: albedo x Lambert (sun), gamma 2.2, grey RGB uint8."""
        gx, gy = self.ground_gradient_at(xc[None, :], yc[:, None], step_m=0.5 * cell_size_m)
        n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        lam = np.clip(n @ self.sun_dir, 0.0, None)
        alb = self.albedo_at(xc[None, :], yc[:, None])
        lin = alb * self.sun_irradiance * (self.sun_ambient + lam)
        v = np.clip(lin, 0, 1) ** (1 / 2.2)
        g = np.round(v * 255).astype(np.uint8)
        return np.repeat(g[..., None], 3, axis=2)
