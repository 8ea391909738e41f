"""Procedural lunar terrain: fractal relief, craters, albedo, rocks (issue 3, no rclpy).

Two height grids, both in map metres (x east, y north, z up):
  * coarse (``coarse_resolution_m``, region + ``coarse_margin_m``): fractal relief of
    wavelengths >= 8 m plus craters with D >= 8 m; the far horizon of aerial views.
  * fine (``resolution_m``, region + ``fine_margin_m``): the coarse surface
    (bilinear) plus fine detail (wavelengths < 8 m, craters with D < 8 m) that
    tapers to zero over the last 20 m of the fine extent, so the two agree there.
Rocks are not rasterised: they are primitives (hemi-ellipsoids standing on the
ground) kept in ``RockSet`` with a k-d tree for look-ups; the renderer draws them
as instanced meshes. Memory for a 600 m x 300 m region: ~20 MB of grids.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.spatial import cKDTree

from nerf_nav.sim.scenario import CraterParams, RockField, Scenario

TAPER_M = 20.0  # fine detail fades to 0 over this distance at the fine-grid border [m]
DETAIL_CUTOFF_M = 8.0  # wavelengths / crater diameters below this live in the fine grid [m]


@dataclasses.dataclass(frozen=True)
class HeightGrid:
    """A regular grid of heights: ``z[i, j]`` at x = x0 + j*res, y = y0 + i*res (nodes)."""

    z: np.ndarray  # (ny, nx) float32 [m]
    x0: float  # x of column 0 [m]
    y0: float  # y of row 0 [m]
    res: float  # node spacing [m]

    @property
    def x1(self) -> float:
        return self.x0 + (self.z.shape[1] - 1) * self.res

    @property
    def y1(self) -> float:
        return self.y0 + (self.z.shape[0] - 1) * self.res

    def sample(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinear height at (x, y) [m]; clamped to the border outside the grid."""
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        ny, nx = self.z.shape
        u = np.clip((x - self.x0) / self.res, 0.0, nx - 1.000001)
        v = np.clip((y - self.y0) / self.res, 0.0, ny - 1.000001)
        j = np.floor(u).astype(np.intp)
        i = np.floor(v).astype(np.intp)
        fu = u - j
        fv = v - i
        z = self.z
        top = z[i, j] * (1 - fu) + z[i, j + 1] * fu
        bot = z[i + 1, j] * (1 - fu) + z[i + 1, j + 1] * fu
        return top * (1 - fv) + bot * fv

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return (x >= self.x0) & (x <= self.x1) & (y >= self.y0) & (y <= self.y1)


def _spectral_noise(shape: tuple[int, int], res: float, rng: np.random.Generator, beta: float,
                    k_min: float, k_max: float, rms: float) -> np.ndarray:
    """Gaussian random field with amplitude ~ k^-beta on k in [k_min, k_max] [1/m], given RMS."""
    ny, nx = shape
    if rms <= 0:
        return np.zeros(shape, dtype=np.float32)
    kx = np.fft.rfftfreq(nx, d=res)
    ky = np.fft.fftfreq(ny, d=res)
    k = np.sqrt(kx[None, :] ** 2 + ky[:, None] ** 2)
    band = (k >= k_min) & (k <= k_max)
    amp = np.zeros_like(k)
    amp[band] = k[band] ** (-beta)
    spec = amp * (rng.standard_normal(k.shape) + 1j * rng.standard_normal(k.shape))
    field = np.fft.irfft2(spec, s=shape)
    std = field.std()
    if std > 0:
        field *= rms / std
    return field.astype(np.float32)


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
                 extent: tuple[float, float, float, float]) -> RockSet:
    """Rocks of all fields plus background rocks over ``extent``; ``ground(x, y)`` gives z_base."""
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
        aspect = rng.uniform(0.7, 1.0, n)
        yaw = rng.uniform(0.0, math.pi, n)
        albedo = np.clip(rng.normal(0.5, 0.06, n), 0.3, 0.7)
        keep = np.hypot(x - sx, y - sy) > keep_r
        r1 = 0.5 * d
        sel = lambda a: a[keep]  # noqa: E731
        x, y, d, r1, aspect, yaw, albedo = map(sel, (x, y, d, r1, aspect, yaw, albedo))
        parts.append(RockSet(x=x, y=y, z_base=ground(x, y), r1=r1, r2=r1 * aspect, yaw=yaw, height=ratio * d,
                             diameter=d, albedo=albedo, field=np.full(x.shape[0], k, dtype=np.int32)))
    return RockSet.concat(parts)


class RockIndex:
    """k-d tree over rock centres for height and contact queries."""

    def __init__(self, rocks: RockSet) -> None:
        self.rocks = rocks
        self.r_max = float(rocks.radius_max.max()) if len(rocks) else 0.0
        self._tree = cKDTree(np.column_stack([rocks.x, rocks.y])) if len(rocks) else None

    def rock_height(self, x: np.ndarray, y: np.ndarray, k: int = 6) -> np.ndarray:
        """Height of rock surfaces above the ground at (x, y) [m] (0 off rocks), vectorised."""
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


def build_grids(scenario: Scenario) -> tuple[HeightGrid, HeightGrid, HeightGrid, Craters]:
    """(coarse heights, fine heights, coarse albedo, all craters) of a scenario.

    Site features (coarse relief, craters of D >= 8 m, albedo) use ``terrain_seed``;
    details (fine relief, small craters) use ``seed`` as well.
    """
    tp = scenario.terrain
    reg = scenario.region
    site_rng = np.random.default_rng([scenario.terrain_seed, 1])
    detail_rng = np.random.default_rng([scenario.terrain_seed, scenario.seed, 2])

    # --- coarse grid
    cr = tp.coarse_resolution_m
    cm = tp.coarse_margin_m
    cx0, cy0 = reg.x_min - cm, reg.y_min - cm
    cnx = int(math.ceil((reg.width_m + 2 * cm) / cr)) + 1
    cny = int(math.ceil((reg.height_m + 2 * cm) / cr)) + 1
    coarse = _spectral_noise((cny, cnx), cr, site_rng, beta=tp.hurst + 1.0, k_min=1.0 / tp.relief_max_wavelength_m,
                             k_max=1.0 / DETAIL_CUTOFF_M, rms=tp.relief_rms_m)
    albedo = tp.albedo_mean + _spectral_noise((cny, cnx), cr, site_rng, beta=1.0, k_min=1.0 / 300.0,
                                              k_max=1.0 / (4 * cr), rms=tp.albedo_variation)
    keep_out = [(scenario.start.x, scenario.start.y), tuple(scenario.goal)]
    cextent = (cx0, cy0, cx0 + (cnx - 1) * cr, cy0 + (cny - 1) * cr)
    cp_big = dataclasses.replace(scenario.craters, min_diameter_m=max(scenario.craters.min_diameter_m, DETAIL_CUTOFF_M),
                                 max_diameter_m=max(scenario.craters.max_diameter_m, DETAIL_CUTOFF_M))
    # density of the big ones follows the SFD: N(>D8) = N(>Dmin) (D8/Dmin)^-a
    frac_big = (cp_big.min_diameter_m / scenario.craters.min_diameter_m) ** (-scenario.craters.sfd_exponent)
    big = sample_craters(dataclasses.replace(cp_big, density_per_km2=scenario.craters.density_per_km2 * frac_big),
                         cextent, site_rng, keep_out) if scenario.craters.max_diameter_m >= DETAIL_CUTOFF_M \
        else Craters(np.zeros(0), np.zeros(0), np.zeros(0))
    add_craters(coarse, cx0, cy0, cr, big, scenario.craters)
    # crater rims and ejecta are brighter (fresh material): up to +0.025 albedo
    rims = np.zeros_like(coarse)
    add_craters(rims, cx0, cy0, cr, big, dataclasses.replace(scenario.craters, depth_ratio=0.0, rim_height_ratio=0.04))
    albedo = np.clip(albedo + 0.025 * rims / max(float(np.abs(rims).max()), 1e-6), 0.05, 0.95)
    coarse_grid = HeightGrid(z=coarse.astype(np.float32), x0=cx0, y0=cy0, res=cr)
    albedo_grid = HeightGrid(z=albedo.astype(np.float32), x0=cx0, y0=cy0, res=cr)

    # --- fine grid
    fr = tp.resolution_m
    fm = tp.fine_margin_m
    fx0, fy0 = reg.x_min - fm, reg.y_min - fm
    fnx = int(math.ceil((reg.width_m + 2 * fm) / fr)) + 1
    fny = int(math.ceil((reg.height_m + 2 * fm) / fr)) + 1
    xs = fx0 + np.arange(fnx) * fr
    ys = fy0 + np.arange(fny) * fr
    base = coarse_grid.sample(xs[None, :], ys[:, None]).astype(np.float32)
    # taper: 1 inside, 0 at the fine border, smoothstep over TAPER_M
    fx1, fy1 = xs[-1], ys[-1]
    tx = np.clip(np.minimum(xs - fx0, fx1 - xs) / TAPER_M, 0, 1)
    ty = np.clip(np.minimum(ys - fy0, fy1 - ys) / TAPER_M, 0, 1)
    sm = lambda t: t * t * (3 - 2 * t)  # noqa: E731
    weight = (sm(ty)[:, None] * sm(tx)[None, :]).astype(np.float32)
    detail = _spectral_noise((fny, fnx), fr, detail_rng, beta=tp.hurst + 1.0, k_min=1.0 / DETAIL_CUTOFF_M,
                             k_max=0.5 / fr, rms=tp.detail_rms_m)
    fextent = (fx0, fy0, fx1, fy1)
    if scenario.craters.min_diameter_m < DETAIL_CUTOFF_M:
        cp_small = dataclasses.replace(scenario.craters,
                                       max_diameter_m=min(scenario.craters.max_diameter_m, DETAIL_CUTOFF_M))
        cp = scenario.craters
        frac_small = 1.0 - (cp_small.max_diameter_m / cp.min_diameter_m) ** (-cp.sfd_exponent)
        small = sample_craters(dataclasses.replace(cp_small, density_per_km2=cp.density_per_km2 * frac_small),
                               fextent, detail_rng, keep_out)
        add_craters(detail, fx0, fy0, fr, small, scenario.craters)
    else:
        small = Craters(np.zeros(0), np.zeros(0), np.zeros(0))
    fine = base + weight * detail
    fine_grid = HeightGrid(z=fine.astype(np.float32), x0=fx0, y0=fy0, res=fr)
    craters = Craters(np.concatenate([big.x, small.x]), np.concatenate([big.y, small.y]),
                      np.concatenate([big.d, small.d]))
    return coarse_grid, fine_grid, albedo_grid, craters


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
