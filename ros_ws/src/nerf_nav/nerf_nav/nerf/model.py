"""A 2.5-D terrain radiance field for 2 CPU cores (docs/method.md section 2).

The paper fits nerfstudio's nerfacto (hash grid + proposal sampler) on a GPU. On two
CPU cores a pure-PyTorch hash grid runs ~0.02 M points/s, i.e. hours. The
scene, however, is a 2.5-D height field seen from above, so the radiance field is
parameterised around it:

- elevation `h(x, y)` [m]: a multi-resolution stack of dense 2-D grids (summed,
  bilinear `grid_sample`), plus a base height;
- colour `c(x, y)` in [0, 1]: sigmoid of another multi-resolution 2-D stack
  (view-independent: regolith is close to Lambertian, shading is baked in);
- density tied to the elevation: the signed vertical distance `f = z - h(x, y)` is
  turned into opacity with the NeuS discrete formula
  `alpha_i = max(0, (Phi(s f_i) - Phi(s f_{i+1})) / Phi(s f_i))`, `Phi` the logistic
  CDF and `s` [1/m] a sharpness annealed during training, so the opacity sits in a
  shell of thickness ~1/s around the surface and everything below it is solid;
- terrain-aware sampling: a no-grad search along each ray (inside the AABB slab)
  finds the first crossing of the current surface; `n_samples` samples are then placed
  in a window of +-`window_k / s` metres around it. Few samples per ray, no empty-air
  work.

Volume rendering returns RGB, expected depth, accumulation and the depth where the
accumulated weight passes a threshold. Ray parameter `t` is in units of the
(un-normalised) ray direction, so for camera rays with z_cam = -1 it is z-depth.

Every tensor is float32 on the module's device; `select_device()` picks CUDA when
present. Threads: the caller's `torch.set_num_threads` is respected (never set here).
"""
from __future__ import annotations

import dataclasses
import logging
import math

import torch
import torch.nn.functional as F
from torch import nn

from nerf_nav.config_utils import doc_field, require

LOG = logging.getLogger(__name__)


def select_device(prefer: str = "auto") -> torch.device:
    """CUDA when available (and `prefer` is "auto" or "cuda"), otherwise CPU."""
    if prefer not in ("auto", "cpu", "cuda"):
        raise ValueError(f"device must be auto|cpu|cuda, got {prefer!r}")
    if prefer != "cpu" and torch.cuda.is_available():
        return torch.device("cuda")
    return torch.device("cpu")


@dataclasses.dataclass(frozen=True)
class ModelConfig:
    """Terrain radiance field: grid resolutions and ray sampling."""

    color_cell_m: float = doc_field(0.3, "Finest colour grid cell (enlarged to fit max_color_params) [m].")
    color_levels: int = doc_field(7, "Colour grid levels, each 2x coarser than the previous [-].")
    max_color_params: int = doc_field(8_000_000, "Parameter budget of all colour levels together [-].")
    height_cell_m: float = doc_field(0.5, "Finest elevation grid cell (enlarged to fit max_height_params) [m].")
    height_levels: int = doc_field(8, "Elevation grid levels, each 2x coarser than the previous [-].")
    max_height_params: int = doc_field(1_500_000, "Parameter budget of all elevation levels together [-].")
    outer_margin_m: float = doc_field(0.0, "Coarse far-field grids extend this far beyond the AABB (horizon of aerial views) [m].")
    outer_cell_m: float = doc_field(2.0, "Finest far-field grid cell [m].")
    outer_levels: int = doc_field(4, "Far-field grid levels, each 2x coarser [-].")
    detail_fraction: float = doc_field(0.0, "Detail patch: extra finer grid levels over the AABB's central part, "
                                       "whose half extents are this fraction of the AABB's (where the low capture "
                                       "rings look, and the rover drives); 0 = no patch [-].")
    detail_color_cell_m: float = doc_field(0.2, "Colour cell of the detail patch's one extra level [m].")
    detail_height_cell_m: float = doc_field(0.25, "Elevation cell of the detail patch's one extra level [m].")
    footprint_scale: float = doc_field(1.0, "Anti-aliasing: ray footprint multiplier (larger = blurrier far views) [-].")
    n_search_samples: int = doc_field(32, "No-grad samples per ray to find the surface crossing [-].")
    n_samples: int = doc_field(12, "Rendered samples per ray around the surface [-].")
    window_k: float = doc_field(4.0, "Half sample window = window_k / s (vertical) [-].")
    min_window_m: float = doc_field(0.15, "Smallest vertical half window [m].")
    z_margin_m: float = doc_field(1.0, "Slab margin above/below the AABB's z range [m].")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(self.color_cell_m > 0, n, "color_cell_m", self.color_cell_m, "must be > 0")
        require(self.height_cell_m > 0, n, "height_cell_m", self.height_cell_m, "must be > 0")
        require(1 <= self.color_levels <= 16, n, "color_levels", self.color_levels, "must be in [1, 16]")
        require(1 <= self.height_levels <= 16, n, "height_levels", self.height_levels, "must be in [1, 16]")
        require(self.max_color_params >= 1000, n, "max_color_params", self.max_color_params, "must be >= 1000")
        require(self.max_height_params >= 100, n, "max_height_params", self.max_height_params, "must be >= 100")
        require(self.n_search_samples >= 2, n, "n_search_samples", self.n_search_samples, "must be >= 2")
        require(self.n_samples >= 2, n, "n_samples", self.n_samples, "must be >= 2")
        require(self.footprint_scale > 0, n, "footprint_scale", self.footprint_scale, "must be > 0")
        require(self.window_k > 0, n, "window_k", self.window_k, "must be > 0")
        require(self.min_window_m > 0, n, "min_window_m", self.min_window_m, "must be > 0")
        require(self.z_margin_m >= 0, n, "z_margin_m", self.z_margin_m, "must be >= 0")
        require(self.outer_margin_m >= 0, n, "outer_margin_m", self.outer_margin_m, "must be >= 0")
        require(self.outer_cell_m > 0, n, "outer_cell_m", self.outer_cell_m, "must be > 0")
        require(1 <= self.outer_levels <= 16, n, "outer_levels", self.outer_levels, "must be in [1, 16]")
        require(0.0 <= self.detail_fraction <= 1.0, n, "detail_fraction", self.detail_fraction, "must be in [0, 1]")
        require(self.detail_color_cell_m > 0, n, "detail_color_cell_m", self.detail_color_cell_m, "must be > 0")
        require(self.detail_height_cell_m > 0, n, "detail_height_cell_m", self.detail_height_cell_m, "must be > 0")


@dataclasses.dataclass
class RenderOutput:
    """Volume-rendering result for R rays.

    rgb (R, 3) in [0, 1]; depth (R,) expected t (z-depth for camera rays) [m];
    depth_threshold (R,) t where the accumulated weight passes the threshold [m];
    acc (R,) accumulated terrain opacity in [0, 1]; hit (R,) bool, the ray met the
    surface inside the AABB.
    """

    rgb: torch.Tensor
    depth: torch.Tensor
    depth_threshold: torch.Tensor
    acc: torch.Tensor
    hit: torch.Tensor


def level_shapes(size_x_m: float, size_y_m: float, cell_m: float, n_levels: int, max_params: int, channels: int):
    """Grid node counts (ny, nx) per level, finest first, within a parameter budget.

    Level l has cell `cell * 2**l`; the finest cell grows by factors of sqrt(2) until
    the sum over levels fits `max_params`. Levels coarser than 2x2 nodes are dropped.
    """
    cell = cell_m
    while True:
        shapes = []
        for lvl in range(n_levels):
            c = cell * 2**lvl
            nx = int(math.ceil(size_x_m / c)) + 1
            ny = int(math.ceil(size_y_m / c)) + 1
            if shapes and (nx < 3 or ny < 3):
                break
            shapes.append((max(ny, 2), max(nx, 2)))
        if sum(a * b for a, b in shapes) * channels <= max_params:
            return shapes
        cell *= math.sqrt(2.0)


#: rows of TerrainField.bounds: the AABB, the AABB grown by the far-field margin, the detail patch (if any)
AABB_BOUNDS, OUTER_BOUNDS, DETAIL_BOUNDS = 0, 1, 2


class TerrainField(nn.Module):
    """Elevation + colour grids over the AABB, and the volume renderer.

    Args:
        aabb: (2, 3) terrain bounds [[xmin, ymin, zmin], [xmax, ymax, zmax]] [m].
        config: ModelConfig.
    """

    def __init__(self, aabb, config: ModelConfig | None = None) -> None:
        super().__init__()
        self.config = config or ModelConfig()
        aabb_t = torch.as_tensor(aabb, dtype=torch.float64).reshape(2, 3)
        if not bool((aabb_t[1] > aabb_t[0])[:2].all()) or not bool(aabb_t[1, 2] >= aabb_t[0, 2]):
            raise ValueError(f"degenerate aabb {aabb_t.tolist()}")
        self.register_buffer("aabb", aabb_t.float())
        size_x, size_y = float(aabb_t[1, 0] - aabb_t[0, 0]), float(aabb_t[1, 1] - aabb_t[0, 1])
        cfg = self.config
        c_shapes = level_shapes(size_x, size_y, cfg.color_cell_m, cfg.color_levels, cfg.max_color_params, 3)
        h_shapes = level_shapes(size_x, size_y, cfg.height_cell_m, cfg.height_levels, cfg.max_height_params, 1)
        lo, hi = aabb_t[0, :2].float(), aabb_t[1, :2].float()
        # level = (cell size, row of bounds, shape)
        c_levels = [(size_x / (nx - 1), AABB_BOUNDS, (ny, nx)) for ny, nx in c_shapes]
        h_levels = [(size_x / (nx - 1), AABB_BOUNDS, (ny, nx)) for ny, nx in h_shapes]
        m = cfg.outer_margin_m
        if m > 0:
            ox, oy = size_x + 2 * m, size_y + 2 * m
            for lvl in range(cfg.outer_levels):
                c = cfg.outer_cell_m * 2**lvl
                nx, ny = int(math.ceil(ox / c)) + 1, int(math.ceil(oy / c)) + 1
                if nx < 3 or ny < 3:
                    break
                c_levels.append((ox / (nx - 1), OUTER_BOUNDS, (ny, nx)))
                h_levels.append((ox / (nx - 1), OUTER_BOUNDS, (ny, nx)))
        bounds = [torch.stack([lo, hi]), torch.stack([lo - m, hi + m])]
        if cfg.detail_fraction > 0:
            # the detail patch: one finer level each, zero outside the patch
            mid, half = (lo + hi) / 2, (hi - lo) / 2 * cfg.detail_fraction
            px, py = float(2 * half[0]), float(2 * half[1])
            for levels, cell in ((c_levels, cfg.detail_color_cell_m), (h_levels, cfg.detail_height_cell_m)):
                nx, ny = int(math.ceil(px / cell)) + 1, int(math.ceil(py / cell)) + 1
                levels.append((px / (nx - 1), DETAIL_BOUNDS, (ny, nx)))
            bounds.append(torch.stack([mid - half, mid + half]))
        self.register_buffer("bounds", torch.stack(bounds))  # (B, 2, 2): AABB, AABB + margin[, detail patch]
        # Stored coarsest first so "the first k levels" are the coarse-to-fine schedule.
        c_levels.sort(key=lambda t: -t[0])
        h_levels.sort(key=lambda t: -t[0])
        self.color_bounds = [b for _, b, _ in c_levels]
        self.height_bounds = [b for _, b, _ in h_levels]
        self.color_cells = [c for c, _, _ in c_levels]
        self.height_cells = [c for c, _, _ in h_levels]
        self.color_grids = nn.ParameterList([nn.Parameter(torch.zeros(1, 3, *shape)) for _, _, shape in c_levels])
        self.height_grids = nn.ParameterList([nn.Parameter(torch.zeros(1, 1, *shape)) for _, _, shape in h_levels])
        self.register_buffer("base_height", aabb_t[:, 2].mean().float().reshape(1))
        self.background_logit = nn.Parameter(torch.full((3,), -4.0))
        self.n_active_color = len(self.color_grids)
        self.n_active_height = len(self.height_grids)

    # ---------------------------------------------------------------- fields
    @property
    def finest_color_cell_m(self) -> float:
        """Cell of the finest colour level [m]."""
        g = self.color_grids[-1]
        b = self.bounds[self.color_bounds[-1]]
        return float(b[1, 0] - b[0, 0]) / (g.shape[-1] - 1)

    @property
    def finest_height_cell_m(self) -> float:
        """Cell of the finest elevation level [m]."""
        g = self.height_grids[-1]
        b = self.bounds[self.height_bounds[-1]]
        return float(b[1, 0] - b[0, 0]) / (g.shape[-1] - 1)

    def _grid_coords(self, xy: torch.Tensor) -> list[torch.Tensor]:
        out = []
        for b in self.bounds:
            g = (xy - b[0]) / (b[1] - b[0]) * 2 - 1
            out.append(g.reshape(1, -1, 1, 2))
        return out

    def _lookup(self, grids, bounds_idx, cells, n_active: int, coords: list[torch.Tensor],
                footprint: torch.Tensor | None) -> torch.Tensor:
        has_outer = self.config.outer_margin_m > 0
        out = None
        for grid, b, cell in list(zip(grids, bounds_idx, cells))[:n_active]:
            # With a far field, AABB levels fade to zero outside the AABB; otherwise clamp. The detail
            # patch's levels are zero outside the patch.
            pad = "zeros" if (b == AABB_BOUNDS and has_outer) or b == DETAIL_BOUNDS else "border"
            v = F.grid_sample(grid, coords[b], mode="bilinear", padding_mode=pad, align_corners=True)
            if footprint is not None:
                # anti-aliasing (mip-map like): levels finer than the ray footprint fade out,
                # full weight for cell >= footprint, zero for cell <= footprint / 2
                w = (torch.log2(cell / footprint.clamp_min(1e-6)) + 1.0).clamp(0.0, 1.0)
                v = v * w.reshape(1, 1, -1, 1)
            out = v if out is None else out + v
        return out[0, :, :, 0].T  # (N, C)

    def height(self, xy: torch.Tensor, footprint: torch.Tensor | None = None) -> torch.Tensor:
        """Elevation h (N,) [m] at map points xy (N, 2) [m].

        footprint: optional (N,) ray footprint [m]; grid levels finer than it fade out.
        """
        coords = self._grid_coords(xy)
        h = self._lookup(self.height_grids, self.height_bounds, self.height_cells, self.n_active_height, coords, footprint)
        return h[:, 0] + self.base_height

    def color(self, xy: torch.Tensor, footprint: torch.Tensor | None = None) -> torch.Tensor:
        """Colour (N, 3) in [0, 1] at map points xy (N, 2) [m] (footprint: see `height`)."""
        coords = self._grid_coords(xy)
        return torch.sigmoid(self._lookup(self.color_grids, self.color_bounds, self.color_cells, self.n_active_color, coords, footprint))

    def background(self) -> torch.Tensor:
        """(3,) colour of rays that leave the AABB without meeting the terrain."""
        return torch.sigmoid(self.background_logit)

    def inside_xy(self, xy: torch.Tensor, tol_m: float = 0.0) -> torch.Tensor:
        """(N,) bool: xy within the modelled footprint (AABB + outer margin, + tolerance)."""
        lo, hi = self.bounds[OUTER_BOUNDS, 0] - tol_m, self.bounds[OUTER_BOUNDS, 1] + tol_m
        return ((xy >= lo) & (xy <= hi)).all(-1)

    # ------------------------------------------------------------- rendering
    def _slab(self, o: torch.Tensor, d: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        m = self.config.z_margin_m
        lo = self.aabb[0].clone()
        hi = self.aabb[1].clone()
        lo[:2], hi[:2] = self.bounds[OUTER_BOUNDS, 0], self.bounds[OUTER_BOUNDS, 1]
        lo[2] -= m
        hi[2] += m
        safe = torch.where(d.abs() < 1e-9, torch.full_like(d, 1e-9), d)
        t0, t1 = (lo - o) / safe, (hi - o) / safe
        t_near = torch.minimum(t0, t1).amax(-1).clamp_min(0.0)
        t_far = torch.maximum(t0, t1).amin(-1)
        return t_near, t_far, t_far > t_near

    @torch.no_grad()
    def find_surface(self, o: torch.Tensor, d: torch.Tensor, pixel_scale: float | torch.Tensor | None = None
                     ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """First crossing of the current surface along each ray (no gradient).

        Returns t_hit (R,), hit (R,) bool, t_near (R,), t_far (R,).
        """
        t_near, t_far, valid = self._slab(o, d)
        m = self.config.n_search_samples
        frac = (torch.arange(m, device=o.device, dtype=o.dtype) + 0.5) / m
        t = t_near[:, None] + frac[None] * (t_far - t_near)[:, None]  # (R, M)
        p = o[:, None] + t[..., None] * d[:, None]
        fp = self._footprint(t, d, pixel_scale)
        f = p[..., 2] - self.height(p[..., :2].reshape(-1, 2), fp).reshape(t.shape)
        below = f < 0
        hit = below.any(-1) & valid
        k = torch.argmax(below.to(torch.uint8), dim=-1)  # first below-surface sample
        k_prev = (k - 1).clamp_min(0)
        f_k = f.gather(1, k[:, None])[:, 0]
        f_p = f.gather(1, k_prev[:, None])[:, 0]
        t_k = t.gather(1, k[:, None])[:, 0]
        t_p = torch.where(k > 0, t.gather(1, k_prev[:, None])[:, 0], t_near)
        # Entry sample above the surface: interpolate linearly; first sample already
        # below (ray enters through a side wall): the crossing is at the entry.
        w = torch.where(k > 0, f_p / (f_p - f_k).clamp_min(1e-9), torch.zeros_like(f_k))
        t_hit = torch.where(hit, t_p + w.clamp(0, 1) * (t_k - t_p), t_far)
        return t_hit, hit, t_near, t_far

    def _footprint(self, t: torch.Tensor, d: torch.Tensor, pixel_scale) -> torch.Tensor | None:
        """(N,) ground footprint [m] of samples at t (R, K) on rays d (R, 3), flattened.

        Lateral pixel size at z-depth t is t * pixel_scale (pixel_scale = 1 / fx), stretched
        by 1 / cos(incidence) on level ground (capped at 4x), times `footprint_scale`.
        """
        if pixel_scale is None:
            return None
        cos_inc = (d[:, 2].abs() / d.norm(dim=-1)).clamp_min(0.25)  # (R,)
        scale = torch.as_tensor(pixel_scale, dtype=t.dtype, device=t.device).reshape(-1) * self.config.footprint_scale
        scale = scale.expand(d.shape[0]) if scale.numel() == 1 else scale
        return (t * (scale / cos_inc)[:, None]).reshape(-1)

    def render_rays(
        self,
        origins: torch.Tensor,
        dirs: torch.Tensor,
        sharpness: float,
        perturb: bool = False,
        threshold: float = 0.5,
        generator: torch.Generator | None = None,
        pixel_scale: float | torch.Tensor | None = None,
    ) -> RenderOutput:
        """Volume-render rays o + t d.

        Args:
            origins, dirs: (R, 3) float32 [m]; dirs need not be unit (t is in |d| units).
            sharpness: s [1/m], logistic scale of the surface shell.
            perturb: jitter the sample window (training).
            threshold: accumulated weight at which `depth_threshold` is read.
            generator: RNG for the jitter.
            pixel_scale: pixel size per unit z-depth (1 / fx) [1/px], scalar or (R,); turns
                on anti-aliasing (grid levels finer than the footprint fade out). None
                (e.g. feature rays): every level at full weight.
        Returns:
            RenderOutput.
        """
        cfg = self.config
        t_hit, hit, t_near, t_far = self.find_surface(origins, dirs, pixel_scale)
        k = cfg.n_samples
        dz = dirs[:, 2].abs().clamp_min(0.2 * dirs.norm(dim=-1))
        half_t = max(cfg.window_k / sharpness, cfg.min_window_m) / dz  # (R,)
        lin = torch.linspace(-1.0, 1.0, k, device=origins.device, dtype=origins.dtype)
        if perturb:
            jitter = (torch.rand(origins.shape[0], 1, device=origins.device, generator=generator) - 0.5) * (2.0 / (k - 1))
            lin = lin[None] + jitter
        t = t_hit[:, None] + half_t[:, None] * lin  # (R, K)
        t = torch.maximum(t, t_near[:, None])
        p = origins[:, None] + t[..., None] * dirs[:, None]  # (R, K, 3)
        xy = p[..., :2]
        inside = self.inside_xy(xy.reshape(-1, 2)).reshape(t.shape)
        f = p[..., 2] - self.height(xy.reshape(-1, 2), self._footprint(t, dirs, pixel_scale)).reshape(t.shape)
        phi = torch.sigmoid(sharpness * f)
        alpha = ((phi[:, :-1] - phi[:, 1:]) / (phi[:, :-1] + 1e-6)).clamp(0.0, 1.0)
        alpha = alpha * (inside[:, :-1] & inside[:, 1:])
        # Below the last sample the terrain is solid (a height field is opaque).
        alpha_last = (hit & inside[:, -1]).to(alpha.dtype)[:, None]
        alpha = torch.cat([alpha, alpha_last], 1)  # (R, K)
        trans = torch.cumprod(torch.cat([torch.ones_like(alpha[:, :1]), 1.0 - alpha[:, :-1] + 1e-10], 1), 1)
        weights = alpha * trans
        t_mid = torch.cat([0.5 * (t[:, :-1] + t[:, 1:]), t[:, -1:]], 1)
        p_mid = origins[:, None] + t_mid[..., None] * dirs[:, None]
        col = self.color(p_mid[..., :2].reshape(-1, 2), self._footprint(t_mid, dirs, pixel_scale)).reshape(*t.shape, 3)
        acc = weights.sum(-1)
        rgb = (weights[..., None] * col).sum(1) + (1.0 - acc)[:, None] * self.background()
        depth = (weights * t_mid).sum(-1) + (1.0 - acc) * t_far
        depth_thr = self._depth_at_threshold(weights, t, t_mid, threshold, t_far)
        return RenderOutput(rgb=rgb, depth=depth, depth_threshold=depth_thr, acc=acc, hit=hit)

    @staticmethod
    def _depth_at_threshold(weights, t, t_mid, threshold, t_far) -> torch.Tensor:
        """t where the cumulative weight first reaches `threshold` (linear within a segment)."""
        with torch.no_grad():
            cum = torch.cumsum(weights, -1)
            reached = cum >= threshold
            idx = torch.argmax(reached.to(torch.uint8), -1)
            any_r = reached.any(-1)
            c_hi = cum.gather(1, idx[:, None])[:, 0]
            w_i = weights.gather(1, idx[:, None])[:, 0]
            frac = ((threshold - (c_hi - w_i)) / w_i.clamp_min(1e-9)).clamp(0, 1)
            # segment i spans [t_i, t_{i+1}] (the last one is the solid at t_last)
            t_lo = t.gather(1, idx[:, None])[:, 0]
            t_up = torch.cat([t[:, 1:], t[:, -1:]], 1).gather(1, idx[:, None])[:, 0]
            return torch.where(any_r, t_lo + frac * (t_up - t_lo), t_far)

    def height_tv(self) -> torch.Tensor:
        """Mean squared finite difference of the active elevation grids [m^2] (smoothness)."""
        total = 0.0
        for grid in list(self.height_grids)[: self.n_active_height]:
            total = total + (grid[..., 1:, :] - grid[..., :-1, :]).square().mean()
            total = total + (grid[..., :, 1:] - grid[..., :, :-1]).square().mean()
        return total

    def n_params(self) -> int:
        return sum(p.numel() for p in self.parameters())
