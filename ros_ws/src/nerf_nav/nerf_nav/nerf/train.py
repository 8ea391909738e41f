"""Training of the terrain radiance field on an aerial capture (docs/method.md section 2).

Random rays from all training views, MSE on RGB (the true depth of the capture is used
for evaluation, never for training; optionally a prior on the elevation from sparse
points triangulated from the training views themselves, `point_prior_weight` and
`nerf/points.py`), fused Adam (a dense step over
millions of grid values costs ~6 ms on 2 cores), exponential learning-rate decay, a
coarse-to-fine schedule that switches the finer grid levels on progressively, an
annealed surface sharpness s, and a small elevation smoothness term. Seeded and
resumable: a checkpoint `<out_path>.ckpt` is written every `checkpoint_every` steps
and picked up by the next call with `resume=True`.

Reproducible by default: every schedule follows the step count, every RNG is seeded
and training runs on a fixed number of torch threads (`threads`; CPU reductions split
their work by thread, so another thread count is another sum order and another map).
The same config and capture on the same machine give the same map hash whatever the
machine's load. A wall-time budget (`time_budget_s`, `schedule_by_time`) exists only as
an explicit option and makes the map depend on the machine's speed.
"""
from __future__ import annotations

import dataclasses
import logging
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import ConfigError
from nerf_nav.nerf.capture import Capture, camera_rays, load_capture, pixel_directions_cam
from nerf_nav.nerf.model import ModelConfig, TerrainField, select_device
from nerf_nav.nerf.points import PointsConfig, SurfacePoints, surface_points

LOG = logging.getLogger(__name__)

CKPT_VERSION = 1


#: TrainConfig fields of the elevation prior (left out of `to_dict` while it is off).
PRIOR_FIELDS = ("point_prior_weight", "point_batch", "point_huber", "points")


@dataclasses.dataclass(frozen=True)
class TrainConfig:
    """Optimisation schedule of `train_nerf`."""

    model: ModelConfig = doc_field(ModelConfig(), "Radiance-field configuration.")
    n_steps: int = doc_field(3000, "Optimisation steps [-].")
    rays_per_step: int = doc_field(4096, "Rays per step [-].")
    lr_color: float = doc_field(0.1, "Initial Adam learning rate of the colour grids (logit units) [-].")
    lr_height: float = doc_field(0.05, "Initial Adam learning rate of the elevation grids [m].")
    lr_final_factor: float = doc_field(0.1, "Learning rate at the last step / initial [-].")
    sharpness_start: float = doc_field(1.0, "Surface sharpness s at step 0 [1/m].")
    sharpness_end: float = doc_field(30.0, "Surface sharpness s after the anneal [1/m].")
    sharpness_anneal_frac: float = doc_field(0.6, "Fraction of the steps over which s grows geometrically [-].")
    coarse_to_fine_frac: float = doc_field(0.4, "Fraction of the steps after which all grid levels are on [-].")
    height_tv_weight: float = doc_field(0.01, "Weight of the elevation smoothness term [1/m^2].")
    point_prior_weight: float = doc_field(
        0.0, "Weight of the elevation prior from points triangulated from the training views (0: off, colour only) [-].")
    point_batch: int = doc_field(4096, "Triangulated points per step of the elevation prior [-].")
    point_huber: float = doc_field(1.0, "Huber threshold of the prior's normalised residual (h - z) / sigma_z [-].")
    points: PointsConfig = doc_field(PointsConfig(), "Triangulation of the prior's points (used when the prior is on).")
    anti_alias: bool = doc_field(True, "Fade grid levels finer than each ray's ground footprint (mip-map like).")
    auto_outer_margin: bool = doc_field(True, "Size the far-field margin from the camera frusta (replaces model.outer_margin_m).")
    max_outer_margin_m: float = doc_field(600.0, "Upper bound of the automatic far-field margin [m].")
    checkpoint_every: int = doc_field(500, "Steps between checkpoints (0: never) [-].")
    time_budget_s: float = doc_field(0.0, "Stop after this much training wall time (0: no limit) [s].")
    schedule_by_time: bool = doc_field(
        False, "Schedules (lr, s, coarse-to-fine) follow max(step / n_steps, elapsed / time_budget_s): "
        "the run ends on time with a complete schedule, but depends on the machine's speed (not bit-reproducible).")
    device: str = doc_field("auto", "auto | cpu | cuda.")
    threads: int = doc_field(2, "torch CPU threads while training (fixed: the sum order, hence the map, depends on it; 0: leave torch's setting) [-].")
    seed: int = doc_field(0, "Seed of every RNG of the run [-].")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(self.n_steps >= 1, n, "n_steps", self.n_steps, "must be >= 1")
        require(self.rays_per_step >= 1, n, "rays_per_step", self.rays_per_step, "must be >= 1")
        require(self.lr_color > 0, n, "lr_color", self.lr_color, "must be > 0")
        require(self.lr_height > 0, n, "lr_height", self.lr_height, "must be > 0")
        require(0 < self.lr_final_factor <= 1, n, "lr_final_factor", self.lr_final_factor, "must be in (0, 1]")
        require(self.sharpness_start > 0, n, "sharpness_start", self.sharpness_start, "must be > 0")
        require(self.sharpness_end >= self.sharpness_start, n, "sharpness_end", self.sharpness_end, "must be >= sharpness_start")
        require(0 < self.sharpness_anneal_frac <= 1, n, "sharpness_anneal_frac", self.sharpness_anneal_frac, "must be in (0, 1]")
        require(0 <= self.coarse_to_fine_frac <= 1, n, "coarse_to_fine_frac", self.coarse_to_fine_frac, "must be in [0, 1]")
        require(self.height_tv_weight >= 0, n, "height_tv_weight", self.height_tv_weight, "must be >= 0")
        require(self.point_prior_weight >= 0, n, "point_prior_weight", self.point_prior_weight, "must be >= 0")
        require(self.point_batch >= 1, n, "point_batch", self.point_batch, "must be >= 1")
        require(self.point_huber > 0, n, "point_huber", self.point_huber, "must be > 0")
        require(self.max_outer_margin_m >= 0, n, "max_outer_margin_m", self.max_outer_margin_m, "must be >= 0")
        require(self.checkpoint_every >= 0, n, "checkpoint_every", self.checkpoint_every, "must be >= 0")
        require(self.time_budget_s >= 0, n, "time_budget_s", self.time_budget_s, "must be >= 0")
        require(not self.schedule_by_time or self.time_budget_s > 0, n, "schedule_by_time", self.schedule_by_time,
                "needs time_budget_s > 0")
        require(self.device in ("auto", "cpu", "cuda"), n, "device", self.device, "must be auto|cpu|cuda")
        require(isinstance(self.threads, int) and self.threads >= 0, n, "threads", self.threads, "must be an int >= 0")

    def to_dict(self) -> dict[str, Any]:
        """The fields as plain values; with the point prior off its fields are left out, so the
        build record (and the checkpoint key) of a colour-only build is what it was before the
        prior existed."""
        d = dataclasses.asdict(self)
        if self.point_prior_weight == 0:
            for k in PRIOR_FIELDS:
                d.pop(k)
        return d

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> "TrainConfig":
        values = dict(values)
        model = ModelConfig(**values.pop("model", {}))
        points = PointsConfig(**values.pop("points", {}))
        return cls(model=model, points=points, **values)


PRESETS: dict[str, TrainConfig] = {
    # Integration tests: a ~120 m x 80 m scenario in well under a minute on 2 cores.
    "tiny": TrainConfig(
        model=ModelConfig(color_cell_m=0.5, color_levels=6, height_cell_m=1.0, height_levels=6, n_search_samples=24,
                          n_samples=8, outer_cell_m=8.0, outer_levels=3),
        n_steps=300,
        rays_per_step=2048,
        sharpness_end=10.0,
        checkpoint_every=0,
    ),
    # The ~600 m x 300 m sites: 6000 steps, about 7-10 min on 2 cores (step-based, so a
    # slower machine takes longer and builds the same map).
    "default": TrainConfig(model=ModelConfig(footprint_scale=2.0), n_steps=6000, rays_per_step=4096),
}


def preset(name: str, **overrides: Any) -> TrainConfig:
    """A named TrainConfig ("tiny" | "default"), fields optionally replaced."""
    if name not in PRESETS:
        raise ConfigError(f"unknown preset {name!r}; known: {sorted(PRESETS)}")
    return dataclasses.replace(PRESETS[name], **overrides)


@dataclasses.dataclass
class RayBatchSource:
    """Training rays of a capture: pixels (P, 3) float32 in [0, 1] and their rays.

    `sample(n)` draws n random training pixels (with replacement) and returns
    origins (n, 3), dirs (n, 3), rgb (n, 3), all on `device`.
    """

    images: torch.Tensor  # (N, H*W, 3) uint8
    c2w: torch.Tensor  # (N, 4, 4) float32
    dirs_cam: torch.Tensor  # (H*W, 3) float32
    device: torch.device
    pixel_scale: float = 0.0  # 1 / fx [1/px] (anti-aliasing footprint)

    @classmethod
    def from_capture(cls, cap: Capture, indices: np.ndarray, device: torch.device) -> "RayBatchSource":
        imgs = torch.from_numpy(cap.images[indices]).reshape(len(indices), -1, 3).to(device)
        c2w = torch.from_numpy(cap.c2w[indices]).float().to(device)
        dirs = torch.from_numpy(pixel_directions_cam(cap.width, cap.height, cap.intrinsics, cap.distortion))
        return cls(imgs, c2w, dirs.reshape(-1, 3).float().to(device), device, 1.0 / float(cap.intrinsics[0]))

    def sample(self, n: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        n_img, n_pix = self.images.shape[:2]
        flat = torch.randint(0, n_img * n_pix, (n,), generator=generator, device=self.device)
        img, pix = flat // n_pix, flat % n_pix
        o, d = camera_rays(self.c2w[img], self.dirs_cam[pix])
        rgb = self.images[img, pix].float() / 255.0
        return o, d, rgb


def frustum_margin_m(cap: Capture, max_margin_m: float) -> float:
    """How far beyond the AABB footprint the views see the ground [m] (no depth used).

    Every pixel ray of every frame (subsampled) is cut with the plane at the AABB's
    mid height; the largest distance of those points outside the footprint, capped at
    `max_margin_m` (rays at or above the horizon count as the cap).
    """
    step = max(1, min(cap.width, cap.height) // 16)
    dirs = pixel_directions_cam(cap.width, cap.height, cap.intrinsics, cap.distortion)[::step, ::step].reshape(-1, 3)
    z_mid = 0.5 * (cap.aabb[0, 2] + cap.aabb[1, 2])
    lo, hi = cap.aabb[0, :2], cap.aabb[1, :2]
    worst = 0.0
    for c2w in cap.c2w:
        d = dirs @ c2w[:3, :3].T
        o = c2w[:3, 3]
        down = d[:, 2] < -1e-6
        if not down.all():
            return max_margin_m
        t = (z_mid - o[2]) / d[:, 2]
        p = o[:2] + t[:, None] * d[:, :2]
        out = np.maximum(np.maximum(lo - p, p - hi), 0.0).max()
        worst = max(worst, float(out))
    return min(max_margin_m, worst)


def progress_at(cfg: TrainConfig, step: int, elapsed_s: float) -> float:
    """Schedule position in [0, 1]: step / n_steps, or the time fraction when larger (schedule_by_time)."""
    p = step / cfg.n_steps
    if cfg.schedule_by_time:
        p = max(p, elapsed_s / cfg.time_budget_s)
    return min(1.0, p)


def sharpness_at(cfg: TrainConfig, progress: float) -> float:
    """Annealed surface sharpness s [1/m] at schedule position `progress` (geometric ramp, then constant)."""
    frac = min(1.0, progress / cfg.sharpness_anneal_frac)
    return cfg.sharpness_start * (cfg.sharpness_end / cfg.sharpness_start) ** frac


def active_levels(n_levels: int, cfg: TrainConfig, progress: float) -> int:
    """Number of (coarsest-first) grid levels switched on at schedule position `progress`."""
    if cfg.coarse_to_fine_frac <= 0:
        return n_levels
    frac = min(1.0, progress / cfg.coarse_to_fine_frac)
    return max(1, min(n_levels, 1 + int(frac * (n_levels - 1) + 1e-9)))


def _make_optimizer(model: TerrainField, cfg: TrainConfig) -> torch.optim.Optimizer:
    groups = [
        {"params": list(model.color_grids) + [model.background_logit], "lr": cfg.lr_color},
        {"params": list(model.height_grids), "lr": cfg.lr_height},
    ]
    try:
        return torch.optim.Adam(groups, betas=(0.9, 0.99), eps=1e-15, fused=True)
    except (RuntimeError, TypeError):  # fused unsupported on this build/device
        return torch.optim.Adam(groups, betas=(0.9, 0.99), eps=1e-15)


def _config_key(cfg: TrainConfig) -> dict[str, Any]:
    d = cfg.to_dict()
    d.pop("time_budget_s")
    d.pop("checkpoint_every")
    d.pop("device")
    return d


def build_config(cfg: TrainConfig) -> dict[str, Any]:
    """What determines the trained weights, for the map file and every run summary.

    `deterministic` is False when a wall-time budget can end or bend the schedule.
    """
    d = cfg.to_dict()
    d.pop("checkpoint_every")
    return {"train_config": d, "torch": torch.__version__, "deterministic": not (cfg.time_budget_s or cfg.schedule_by_time)}


def fit(
    capture: Capture,
    cfg: TrainConfig,
    ckpt_path: Path | None = None,
    resume: bool = True,
    progress: bool = True,
    points: SurfacePoints | None = None,
) -> tuple[TerrainField, dict[str, Any]]:
    """Fit a TerrainField to the capture's training split; returns (model, metrics).

    points: the elevation prior's points when it is on (`prior_points`; default: those of
    `capture` itself).
    """
    if cfg.auto_outer_margin:
        margin = math.ceil(frustum_margin_m(capture, cfg.max_outer_margin_m))
        cfg = dataclasses.replace(cfg, model=dataclasses.replace(cfg.model, outer_margin_m=float(margin)))
        LOG.info("far-field margin %.0f m (from the camera frusta)", margin)
    device = select_device(cfg.device)
    threads_before = torch.get_num_threads()
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    try:
        return _fit(capture, cfg, device, ckpt_path, resume, progress, points)
    finally:
        torch.set_num_threads(threads_before)


def _fit(capture: Capture, cfg: TrainConfig, device: torch.device, ckpt_path: Path | None, resume: bool,
         progress: bool, points: SurfacePoints | None = None) -> tuple[TerrainField, dict[str, Any]]:
    torch.manual_seed(cfg.seed)
    gen = torch.Generator(device=device)
    gen.manual_seed(cfg.seed)
    model = TerrainField(capture.aabb, cfg.model).to(device)
    opt = _make_optimizer(model, cfg)
    train_idx = capture.indices("train")
    if train_idx.size == 0:
        raise ConfigError("capture has no 'train' frames")
    source = RayBatchSource.from_capture(capture, train_idx, device)
    prior = None
    if cfg.point_prior_weight > 0:
        prior = _PointPrior.from_points(points if points is not None else prior_points(capture, cfg), device)
    points_hash = prior.points.stats["capture_hash"] if prior is not None else None
    start, elapsed = 0, 0.0
    if resume and ckpt_path is not None and ckpt_path.is_file():
        ck = torch.load(ckpt_path, map_location=device, weights_only=False)
        if (ck.get("version") == CKPT_VERSION and ck.get("config") == _config_key(cfg)
                and ck.get("capture_hash") == capture.meta.get("capture_hash")
                and ck.get("points_capture_hash") == points_hash):
            model.load_state_dict(ck["model"])
            opt.load_state_dict(ck["optim"])
            gen.set_state(ck["generator"])
            start, elapsed = int(ck["step"]), float(ck["elapsed_s"])
            LOG.info("resumed from %s at step %d", ckpt_path, start)
        else:
            LOG.warning("ignoring checkpoint %s (other config or capture)", ckpt_path)
    lr0 = [cfg.lr_color, cfg.lr_height]
    loss_ema = None
    t_start = time.perf_counter() - elapsed
    bar = tqdm(range(start, cfg.n_steps), initial=start, total=cfg.n_steps, disable=not progress, desc="nerf", unit="step")
    step = start
    for step in bar:
        prog = progress_at(cfg, step, time.perf_counter() - t_start)
        model.n_active_color = active_levels(len(model.color_grids), cfg, prog)
        model.n_active_height = active_levels(len(model.height_grids), cfg, prog)
        decay = cfg.lr_final_factor**prog
        for g, l0 in zip(opt.param_groups, lr0):
            g["lr"] = l0 * decay
        s = sharpness_at(cfg, prog)
        o, d, rgb = source.sample(cfg.rays_per_step, gen)
        out = model.render_rays(o, d, s, perturb=True, generator=gen,
                                pixel_scale=source.pixel_scale if cfg.anti_alias else None)
        mse = (out.rgb - rgb).square().mean()
        loss = mse
        if cfg.height_tv_weight > 0:
            loss = loss + cfg.height_tv_weight * model.height_tv()
        if prior is not None:
            loss = loss + cfg.point_prior_weight * prior.loss(model, cfg, gen)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        m = float(mse.detach())
        loss_ema = m if loss_ema is None else 0.95 * loss_ema + 0.05 * m
        if step % 20 == 0:
            bar.set_postfix(psnr=f"{-10 * math.log10(max(loss_ema, 1e-10)):.2f}", s=f"{s:.1f}")
        elapsed = time.perf_counter() - t_start
        done = step + 1
        if ckpt_path is not None and cfg.checkpoint_every and done % cfg.checkpoint_every == 0 and done < cfg.n_steps:
            _save_ckpt(ckpt_path, model, opt, gen, done, elapsed, cfg, capture, points_hash)
        if cfg.time_budget_s and elapsed >= cfg.time_budget_s:
            log = LOG.info if cfg.schedule_by_time else LOG.warning
            log("time budget %.0f s reached at step %d of %d", cfg.time_budget_s, done, cfg.n_steps)
            break
    bar.close()
    s_final = sharpness_at(cfg, progress_at(cfg, step + 1, elapsed))
    model.n_active_color = len(model.color_grids)
    model.n_active_height = len(model.height_grids)
    metrics = {
        "train_s": time.perf_counter() - t_start,
        "steps": step + 1 if cfg.n_steps > start else start,
        "train_psnr_db": -10 * math.log10(max(loss_ema or 1.0, 1e-10)),
        "final_sharpness_per_m": s_final,
        "n_train_views": int(train_idx.size),
        "n_params": model.n_params(),
        "device": str(device),
        "outer_margin_m": cfg.model.outer_margin_m,
        "threads": torch.get_num_threads(),
    }
    if prior is not None:
        metrics["points"] = dict(prior.points.stats, **prior.residuals(model))
    return model, metrics


def prior_points(capture: Capture, cfg: TrainConfig, points_capture: Capture | None = None) -> SurfacePoints:
    """The elevation prior's points, triangulated from the training views of `points_capture`
    (default: `capture`), which must have `capture`'s scenario, bounds, poses and split (e.g.
    the survey's full-resolution images while the colour is fitted at a lower resolution).

    Raises:
        ConfigError: another scenario, bounds, poses or split; no point triangulated.
    """
    source = capture if points_capture is None else points_capture
    if points_capture is not None and (
            points_capture.split != capture.split
            or not np.allclose(points_capture.c2w, capture.c2w, atol=1e-9)
            or not np.allclose(points_capture.aabb, capture.aabb)
            or points_capture.meta.get("scenario") != capture.meta.get("scenario")):
        raise ConfigError("the points capture must have the training capture's scenario, bounds, poses and split "
                          f"({points_capture.meta.get('capture_dir')} vs {capture.meta.get('capture_dir')})")
    pts = surface_points(source, cfg.points, indices=capture.indices("train"))
    if len(pts) == 0:
        raise ConfigError("point_prior_weight > 0 but no point could be triangulated from the training views")
    return pts


@dataclasses.dataclass
class _PointPrior:
    """The elevation prior: triangulated points (x, y, z, sigma_z) as tensors on the device."""

    points: SurfacePoints
    xy: torch.Tensor  # (N, 2)
    z: torch.Tensor  # (N,)
    sigma: torch.Tensor  # (N,)

    @classmethod
    def from_points(cls, pts: SurfacePoints, device: torch.device) -> "_PointPrior":
        t = lambda a: torch.as_tensor(a, dtype=torch.float32, device=device)  # noqa: E731
        return cls(pts, t(pts.xyz[:, :2]), t(pts.xyz[:, 2]), t(pts.sigma_z))

    def loss(self, model: TerrainField, cfg: TrainConfig, gen: torch.Generator) -> torch.Tensor:
        """Mean Huber loss of (h(x, y) - z) / sigma_z over a random batch of points."""
        idx = torch.randint(0, self.z.shape[0], (cfg.point_batch,), generator=gen, device=self.z.device)
        r = (model.height(self.xy[idx]) - self.z[idx]) / self.sigma[idx]
        return torch.nn.functional.huber_loss(r, torch.zeros_like(r), delta=cfg.point_huber)

    @torch.no_grad()
    def residuals(self, model: TerrainField) -> dict[str, float]:
        """How well the trained elevation meets the points [m] (all grid levels on)."""
        r = (model.height(self.xy) - self.z).abs()
        within = (r <= 2 * self.sigma).float().mean()
        return {"median_abs_residual_m": float(r.median()), "within_2_sigma": float(within)}


def _save_ckpt(path: Path, model, opt, gen, step, elapsed, cfg, capture, points_hash=None) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    torch.save(
        {
            "version": CKPT_VERSION,
            "model": model.state_dict(),
            "optim": opt.state_dict(),
            "generator": gen.get_state(),
            "step": step,
            "elapsed_s": elapsed,
            "config": _config_key(cfg),
            "capture_hash": capture.meta.get("capture_hash"),
            "points_capture_hash": points_hash,
        },
        tmp,
    )
    tmp.replace(path)


def train_nerf(
    capture_dir: str | Path,
    config: TrainConfig | None = None,
    out_path: str | Path = "nerf.nerfmap",
    resume: bool = True,
    progress: bool = True,
    points_capture_dir: str | Path | None = None,
) -> dict[str, Any]:
    """Train on a capture directory and save the map file at `out_path`.

    points_capture_dir: triangulate the elevation prior's points from this capture of the
    same poses (`prior_points`); only with `point_prior_weight > 0`. It is read, triangulated
    and let go before training starts.

    Returns the training metrics (train_s, steps, train_psnr_db, n_params, ...).
    The checkpoint `<out_path>.ckpt` is removed once the map is written.
    """
    from nerf_nav.nerf.map import NerfMap

    config = config or TrainConfig()
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    capture = load_capture(capture_dir, with_depth=False)
    if points_capture_dir is not None and config.point_prior_weight <= 0:
        raise ConfigError("points_capture_dir is given but point_prior_weight is 0 (the prior is off)")
    points = (prior_points(capture, config, load_capture(points_capture_dir, with_depth=False))
              if points_capture_dir is not None else None)
    ckpt = out_path.with_suffix(out_path.suffix + ".ckpt")
    model, metrics = fit(capture, config, ckpt, resume=resume, progress=progress, points=points)
    nmap = NerfMap.from_model(model, metadata=_metadata(capture, config, metrics))
    nmap.save(out_path)
    ckpt.unlink(missing_ok=True)
    metrics["map_path"] = str(out_path)
    metrics["model_bytes"] = out_path.stat().st_size
    return metrics


def _metadata(capture: Capture, config: TrainConfig, metrics: dict[str, Any]) -> dict[str, Any]:
    return {
        "scenario": capture.meta.get("scenario"),
        "seed": capture.meta.get("seed"),
        "capture_hash": capture.meta.get("capture_hash"),
        "train_config": config.to_dict(),
        "train_seed": config.seed,
        "build": build_config(config),
        "train_metrics": {k: v for k, v in metrics.items() if isinstance(v, (int, float, str))},
    }
