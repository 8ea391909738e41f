"""Height fields of the procedural terrain: the grid type, fractal relief and the two-level build.

Two height grids, both in map metres (x east, y north, z up):
  * coarse (``coarse_resolution_m``, region + ``coarse_margin_m``): fractal relief of
    wavelengths >= ``detail_cutoff_m`` plus craters of at least that diameter; the far
    horizon of aerial views.
  * fine (``resolution_m``, region + ``fine_margin_m``): the coarse surface
    (bilinear) plus fine detail (shorter wavelengths, smaller craters) that tapers to
    zero over the last ``taper_m`` of the fine extent, so the two agree there.
Memory for a 600 m x 300 m region: ~20 MB of grids.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from nerf_nav.config_utils import doc_field, require
from nerf_nav.sim.craters import Craters, add_craters, sample_craters
from nerf_nav.sim.scenario import Scenario


@dataclasses.dataclass(frozen=True)
class TerrainLayersConfig:
    """How relief and craters are shared between the coarse and the fine height grid."""

    detail_cutoff_m: float = doc_field(8.0, "Wavelengths / crater diameters below this live in the fine grid [m].")
    taper_m: float = doc_field(20.0, "Fine detail fades to 0 over this distance at the fine-grid border [m].")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(self.detail_cutoff_m > 0, n, "detail_cutoff_m", self.detail_cutoff_m, "must be > 0")
        require(self.taper_m > 0, n, "taper_m", self.taper_m, "must be > 0")


TAPER_M = TerrainLayersConfig().taper_m  # default fine-detail taper [m]
DETAIL_CUTOFF_M = TerrainLayersConfig().detail_cutoff_m  # default coarse/fine split [m]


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


def spectral_noise(shape: tuple[int, int], res: float, rng: np.random.Generator, beta: float,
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


_spectral_noise = spectral_noise  # the former private name


def build_grids(scenario: Scenario, layers: TerrainLayersConfig | None = None
                ) -> tuple[HeightGrid, HeightGrid, HeightGrid, Craters]:
    """(coarse heights, fine heights, coarse albedo, all craters) of a scenario.

    Site features (coarse relief, craters of D >= 8 m, albedo) use ``terrain_seed``;
    details (fine relief, small craters) use ``seed`` as well.
    """
    layers = layers or TerrainLayersConfig()
    cutoff_m, taper_m = layers.detail_cutoff_m, layers.taper_m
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
    coarse = spectral_noise((cny, cnx), cr, site_rng, beta=tp.hurst + 1.0, k_min=1.0 / tp.relief_max_wavelength_m,
                             k_max=1.0 / cutoff_m, rms=tp.relief_rms_m)
    albedo = tp.albedo_mean + spectral_noise((cny, cnx), cr, site_rng, beta=1.0, k_min=1.0 / 300.0,
                                              k_max=1.0 / (4 * cr), rms=tp.albedo_variation)
    keep_out = [(scenario.start.x, scenario.start.y), tuple(scenario.goal)]
    cextent = (cx0, cy0, cx0 + (cnx - 1) * cr, cy0 + (cny - 1) * cr)
    cp_big = dataclasses.replace(scenario.craters, min_diameter_m=max(scenario.craters.min_diameter_m, cutoff_m),
                                 max_diameter_m=max(scenario.craters.max_diameter_m, cutoff_m))
    # density of the big ones follows the SFD: N(>D8) = N(>Dmin) (D8/Dmin)^-a
    frac_big = (cp_big.min_diameter_m / scenario.craters.min_diameter_m) ** (-scenario.craters.sfd_exponent)
    big = sample_craters(dataclasses.replace(cp_big, density_per_km2=scenario.craters.density_per_km2 * frac_big),
                         cextent, site_rng, keep_out) if scenario.craters.max_diameter_m >= cutoff_m \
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
    # taper: 1 inside, 0 at the fine border, smoothstep over taper_m
    fx1, fy1 = xs[-1], ys[-1]
    tx = np.clip(np.minimum(xs - fx0, fx1 - xs) / taper_m, 0, 1)
    ty = np.clip(np.minimum(ys - fy0, fy1 - ys) / taper_m, 0, 1)
    sm = lambda t: t * t * (3 - 2 * t)  # noqa: E731
    weight = (sm(ty)[:, None] * sm(tx)[None, :]).astype(np.float32)
    detail = spectral_noise((fny, fnx), fr, detail_rng, beta=tp.hurst + 1.0, k_min=1.0 / cutoff_m,
                             k_max=0.5 / fr, rms=tp.detail_rms_m)
    fextent = (fx0, fy0, fx1, fy1)
    if scenario.craters.min_diameter_m < cutoff_m:
        cp_small = dataclasses.replace(scenario.craters,
                                       max_diameter_m=min(scenario.craters.max_diameter_m, cutoff_m))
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
