"""Rocks of the procedural terrain: field outlines, the RockSet arrays and their sampling.

Rocks are not rasterised: they are primitives (hemi-ellipsoids standing on the ground)
kept in ``RockSet``; ``rock_index.RockIndex`` answers height and contact look-ups and the
renderer draws them as instanced meshes.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from nerf_nav.config_utils import doc_field, require
from nerf_nav.sim.scenario import RockField, Scenario


@dataclasses.dataclass(frozen=True)
class RockShapeConfig:
    """Per-rock shape and brightness draws of ``sample_rocks`` (diameters come from the scenario)."""

    aspect_min: float = doc_field(0.7, "Smallest across / along semi-axis ratio (uniform draw) [-].")
    aspect_max: float = doc_field(1.0, "Largest across / along semi-axis ratio [-].")
    albedo_mean: float = doc_field(0.5, "Mean rock albedo (normal draw) [-].")
    albedo_std: float = doc_field(0.06, "Standard deviation of the rock albedo [-].")
    albedo_min: float = doc_field(0.3, "Rock albedo clipped to at least this [-].")
    albedo_max: float = doc_field(0.7, "Rock albedo clipped to at most this [-].")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(0 < self.aspect_min <= self.aspect_max <= 1, n, "aspect_min", self.aspect_min,
                "need 0 < aspect_min <= aspect_max <= 1")
        require(self.albedo_std >= 0, n, "albedo_std", self.albedo_std, "must be >= 0")
        require(0 <= self.albedo_min <= self.albedo_max <= 1, n, "albedo_min", self.albedo_min,
                "need 0 <= albedo_min <= albedo_max <= 1")


def points_in_polygon(x: np.ndarray, y: np.ndarray, poly: list[tuple[float, float]]) -> np.ndarray:
    """Even-odd rule point-in-polygon, vectorised over points."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    inside = np.zeros(np.broadcast(x, y).shape, dtype=bool)
    n = len(poly)
    for k in range(n):
        xa, ya = poly[k]
        xb, yb = poly[(k + 1) % n]
        cond = (ya > y) != (yb > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = xa + (y - ya) * (xb - xa) / (yb - ya)
        inside ^= cond & (x < xc)
    return inside


def in_rock_field(field: RockField, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Boolean mask of points inside the field's polygon/ellipse."""
    if field.polygon:
        return points_in_polygon(x, y, list(field.polygon))
    cx, cy, a, b, ang = field.ellipse  # type: ignore[misc]
    ca, sa = math.cos(ang), math.sin(ang)
    dx, dy = np.asarray(x) - cx, np.asarray(y) - cy
    u = ca * dx + sa * dy
    v = -sa * dx + ca * dy
    return (u / a) ** 2 + (v / b) ** 2 <= 1.0


@dataclasses.dataclass(frozen=True)
class RockSet:
    """Rocks as hemi-ellipsoids standing on the ground (arrays of length n).

    A rock's surface above ground: z = z_base + height * sqrt(1 - (u/r1)^2 - (v/r2)^2) with
    (u, v) the offset from its centre rotated by -yaw. ``field`` is the index of the rock
    field it belongs to, -1 for background rocks.
    """

    x: np.ndarray  # centre east [m]
    y: np.ndarray  # centre north [m]
    z_base: np.ndarray  # ground height at the centre [m]
    r1: np.ndarray  # semi-axis along yaw [m]
    r2: np.ndarray  # semi-axis across [m]
    yaw: np.ndarray  # [rad]
    height: np.ndarray  # protrusion above ground [m]
    diameter: np.ndarray  # nominal diameter = 2*r1 [m]
    albedo: np.ndarray  # (0..1)
    field: np.ndarray  # int, -1 = background

    def __len__(self) -> int:
        return int(self.x.shape[0])

    @property
    def radius_max(self) -> np.ndarray:
        return np.maximum(self.r1, self.r2)

    @staticmethod
    def empty() -> "RockSet":
        z = np.zeros(0)
        return RockSet(z, z, z, z, z, z, z, z, z, np.zeros(0, dtype=np.int32))

    @staticmethod
    def concat(sets: list["RockSet"]) -> "RockSet":
        if not sets:
            return RockSet.empty()
        return RockSet(*[np.concatenate([getattr(s, f.name) for s in sets]) for f in dataclasses.fields(RockSet)])


def _sample_rocks_in(mask_fn, bbox: tuple[float, float, float, float], density: float, dmin: float, dmax: float,
                     rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x_min, y_min, x_max, y_max = bbox
    area = (x_max - x_min) * (y_max - y_min)
    n = rng.poisson(density * area)
    x = rng.uniform(x_min, x_max, n)
    y = rng.uniform(y_min, y_max, n)
    d = np.exp(rng.uniform(math.log(dmin), math.log(dmax), n))  # log-uniform diameters
    keep = mask_fn(x, y)
    return x[keep], y[keep], d[keep]


def sample_rocks(scenario: Scenario, ground, rng: np.random.Generator,
                 extent: tuple[float, float, float, float], shape: RockShapeConfig | None = None) -> RockSet:
    """Rocks of all fields plus background rocks over ``extent``; ``ground(x, y)`` gives z_base."""
    shape = shape or RockShapeConfig()
    sx, sy = scenario.start.x, scenario.start.y
    keep_r = scenario.rock_keep_out_m
    parts = []
    specs = []
    for k, fld in enumerate(scenario.rock_fields):
        pts = np.asarray(fld.outline())
        bbox = (pts[:, 0].min(), pts[:, 1].min(), pts[:, 0].max(), pts[:, 1].max())
        specs.append((k, lambda x, y, f=fld: in_rock_field(f, x, y), bbox, fld.density_per_m2, *fld.diameter_m))
    bg = scenario.background_rocks
    specs.append((-1, lambda x, y: np.ones(x.shape, dtype=bool), extent, bg.density_per_m2, *bg.diameter_m))
    ratio = scenario.terrain.rock_height_ratio
    for k, mask_fn, bbox, dens, dmin, dmax in specs:
        x, y, d = _sample_rocks_in(mask_fn, bbox, dens, dmin, dmax, rng)
        n = x.shape[0]
        aspect = rng.uniform(shape.aspect_min, shape.aspect_max, n)
        yaw = rng.uniform(0.0, math.pi, n)
        albedo = np.clip(rng.normal(shape.albedo_mean, shape.albedo_std, n), shape.albedo_min, shape.albedo_max)
        keep = np.hypot(x - sx, y - sy) > keep_r
        r1 = 0.5 * d
        sel = lambda a: a[keep]  # noqa: E731
        x, y, d, r1, aspect, yaw, albedo = map(sel, (x, y, d, r1, aspect, yaw, albedo))
        parts.append(RockSet(x=x, y=y, z_base=ground(x, y), r1=r1, r2=r1 * aspect, yaw=yaw, height=ratio * d,
                             diameter=d, albedo=albedo, field=np.full(x.shape[0], k, dtype=np.int32)))
    return RockSet.concat(parts)
