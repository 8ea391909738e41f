"""A small synthetic terrain and aerial capture for tests and development.

Stands in for the simulator (`nerf_nav.sim`): a 2.5-D height field (gentle relief,
craters, rocks) with a baked albedo x Lambert shading texture, ray-cast in torch and
written in the simulator's capture format (see `capture.py`). Cameras fly concentric
ellipses around the region, pitched down like the paper's capture (docs/method.md section 2).
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from nerf_nav.config_utils import doc_field, require
from nerf_nav.nerf.model import ModelConfig
from nerf_nav.sim.geometry import forward_from_yaw_pitch, look_along, opencv_to_opengl_c2w


#: A small radiance field for fitting the synthetic captures in tests (seconds per run).
SMALL_MODEL = ModelConfig(color_cell_m=0.25, color_levels=5, height_cell_m=0.5, height_levels=5,
                          n_search_samples=16, n_samples=8)


@dataclasses.dataclass(frozen=True)
class SyntheticConfig:
    """Synthetic terrain + capture parameters."""

    size_x_m: float = doc_field(60.0, "Region extent east-west [m].")
    size_y_m: float = doc_field(40.0, "Region extent north-south [m].")
    cell_m: float = doc_field(0.1, "Resolution of the ground-truth height/colour grids [m].")
    relief_m: float = doc_field(2.0, "Amplitude of the gentle sinusoidal relief [m].")
    n_craters: int = doc_field(4, "Number of craters [-].")
    n_rocks: int = doc_field(200, "Number of rocks (0.1-0.4 m high) [-].")
    flat: bool = doc_field(False, "A flat textured plane at z = 0 (no relief, craters or rocks).")
    n_images: int = doc_field(40, "Number of aerial images [-].")
    width: int = doc_field(96, "Image width [px].")
    height: int = doc_field(72, "Image height [px].")
    hfov_deg: float = doc_field(60.0, "Horizontal field of view [deg].")
    pitch_deg: float = doc_field(45.0, "Camera pitch below the horizon [deg].")
    altitudes_m: tuple = doc_field((12.0, 20.0, 30.0), "Ring altitudes above z = 0 [m].")
    test_every: int = doc_field(8, "Every n-th frame is held out (split 'test') [-].")
    seed: int = doc_field(0, "RNG seed [-].")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(self.size_x_m > 0 and self.size_y_m > 0, n, "size_x_m", self.size_x_m, "must be > 0")
        require(self.cell_m > 0, n, "cell_m", self.cell_m, "must be > 0")
        require(self.n_images >= 2, n, "n_images", self.n_images, "must be >= 2")
        require(self.width >= 8 and self.height >= 8, n, "width", self.width, "image must be >= 8x8")
        require(0 < self.pitch_deg <= 90, n, "pitch_deg", self.pitch_deg, "must be in (0, 90]")
        require(self.test_every >= 2, n, "test_every", self.test_every, "must be >= 2")


@dataclasses.dataclass
class SyntheticTerrain:
    """Ground truth on a regular grid: heights (Hg, Wg) [m] and colours (Hg, Wg, 3) in [0, 1].

    Row i <-> y = y_min + i * cell_m, column j <-> x = x_min + j * cell_m (grid nodes).
    """

    height_m: np.ndarray
    color: np.ndarray
    x_min: float
    y_min: float
    cell_m: float

    @property
    def aabb(self) -> np.ndarray:
        hg, wg = self.height_m.shape
        return np.array(
            [
                [self.x_min, self.y_min, float(self.height_m.min())],
                [self.x_min + (wg - 1) * self.cell_m, self.y_min + (hg - 1) * self.cell_m, float(self.height_m.max())],
            ]
        )

    def _grid_coords(self, xy: torch.Tensor) -> torch.Tensor:
        hg, wg = self.height_m.shape
        gx = (xy[..., 0] - self.x_min) / ((wg - 1) * self.cell_m) * 2 - 1
        gy = (xy[..., 1] - self.y_min) / ((hg - 1) * self.cell_m) * 2 - 1
        return torch.stack([gx, gy], -1).reshape(1, -1, 1, 2)

    def sample(self, xy: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Bilinear height (N,) [m] and colour (N, 3) at map points xy (N, 2)."""
        g = self._grid_coords(xy.double()).float()
        hmap = torch.from_numpy(self.height_m).float()[None, None]
        cmap = torch.from_numpy(self.color).float().permute(2, 0, 1)[None]
        h = F.grid_sample(hmap, g, align_corners=True, padding_mode="border").reshape(-1)
        c = F.grid_sample(cmap, g, align_corners=True, padding_mode="border")[0, :, :, 0].T
        return h.double(), c


def _value_noise(rng: np.random.Generator, shape: tuple[int, int], octaves: int) -> np.ndarray:
    """Multi-octave value noise in roughly [-1, 1] on a (H, W) grid."""
    hg, wg = shape
    out = np.zeros(shape, dtype=np.float32)
    amp, total = 1.0, 0.0
    for o in range(octaves):
        n = 2 ** (o + 2)
        coarse = torch.from_numpy(rng.uniform(-1, 1, (1, 1, max(2, hg * n // wg + 1), n + 1)).astype(np.float32))
        up = F.interpolate(coarse, size=shape, mode="bicubic", align_corners=True)[0, 0].numpy()
        out += amp * up
        total += amp
        amp *= 0.6
    return out / total


def make_terrain(cfg: SyntheticConfig) -> SyntheticTerrain:
    """Build the ground-truth height and colour grids (seeded)."""
    rng = np.random.default_rng(cfg.seed)
    wg = int(round(cfg.size_x_m / cfg.cell_m)) + 1
    hg = int(round(cfg.size_y_m / cfg.cell_m)) + 1
    x_min, y_min = -cfg.size_x_m / 2, -cfg.size_y_m / 2
    xs = x_min + np.arange(wg) * cfg.cell_m
    ys = y_min + np.arange(hg) * cfg.cell_m
    x, y = np.meshgrid(xs, ys)
    h = np.zeros_like(x)
    if not cfg.flat:
        h += cfg.relief_m * (np.sin(0.11 * x + 0.3) * np.cos(0.07 * y) + 0.5 * np.sin(0.05 * y - 0.2 * x))
        for _ in range(cfg.n_craters):
            cx, cy = rng.uniform(x_min, -x_min), rng.uniform(y_min, -y_min)
            r = rng.uniform(0.05, 0.15) * min(cfg.size_x_m, cfg.size_y_m)
            depth = 0.25 * r
            d = np.hypot(x - cx, y - cy) / r
            h += np.where(d < 1, -depth * (1 - d**2), 0.0) + 0.25 * depth * np.exp(-((d - 1) / 0.25) ** 2)
        for _ in range(cfg.n_rocks):
            cx, cy = rng.uniform(x_min, -x_min), rng.uniform(y_min, -y_min)
            rh, rr = rng.uniform(0.1, 0.4), rng.uniform(0.2, 0.6)
            h += rh * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * (rr / 2) ** 2))
    albedo = 0.45 + 0.25 * _value_noise(rng, x.shape, 6)
    tint = np.stack([albedo * 1.02, albedo, albedo * 0.95], -1)
    gy, gx = np.gradient(h, cfg.cell_m)
    normal = np.stack([-gx, -gy, np.ones_like(h)], -1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    sun = np.array([0.5, 0.3, 0.81])
    sun /= np.linalg.norm(sun)
    shade = 0.25 + 0.75 * np.clip(normal @ sun, 0, 1)
    color = np.clip(tint * shade[..., None], 0, 1).astype(np.float32)
    return SyntheticTerrain(h.astype(np.float32), color, x_min, y_min, cfg.cell_m)


def ray_cast(
    terrain: SyntheticTerrain, origins: torch.Tensor, dirs: torch.Tensor, step_m: float = 0.1
) -> tuple[torch.Tensor, torch.Tensor]:
    """First intersection of rays with the height field.

    Args:
        origins, dirs: (N, 3) float64; t is measured in units of |dirs|.
        step_m: march step along z-equivalent ray length [m] before bisection.
    Returns:
        t (N,) float64 (inf on miss), colour (N, 3) float32 (0 on miss).
    """
    aabb = torch.from_numpy(terrain.aabb)
    lo, hi = aabb[0].clone(), aabb[1].clone()
    lo[2] -= 0.01
    hi[2] += 0.01
    inv = 1.0 / torch.where(dirs.abs() < 1e-12, torch.full_like(dirs, 1e-12), dirs)
    t0 = (lo - origins) * inv
    t1 = (hi - origins) * inv
    t_near = torch.minimum(t0, t1).amax(-1).clamp_min(0)
    t_far = torch.maximum(t0, t1).amin(-1)
    hit_box = t_far > t_near
    n = origins.shape[0]
    t_hit = torch.full((n,), math.inf, dtype=torch.float64)
    step_t = step_m / dirs.norm(dim=-1)
    idx = torch.nonzero(hit_box).reshape(-1)
    chunk = 8192
    for s in range(0, idx.numel(), chunk):
        ii = idx[s : s + chunk]
        o, d = origins[ii], dirs[ii]
        tn, tf, st = t_near[ii], t_far[ii], step_t[ii]
        n_steps = int(((tf - tn) / st).max().ceil().item()) + 1
        prev_t = tn.clone()
        found = torch.zeros(ii.numel(), dtype=torch.bool)
        lo_t = torch.zeros_like(tn)
        hi_t = torch.zeros_like(tn)
        for k in range(1, n_steps + 1):
            t = torch.minimum(tn + k * st, tf)
            p = o + t[:, None] * d
            h, _ = terrain.sample(p[:, :2])
            below = (p[:, 2] <= h) & ~found
            lo_t = torch.where(below, prev_t, lo_t)
            hi_t = torch.where(below, t, hi_t)
            found |= below
            prev_t = t
            if bool(found.all()):
                break
        for _ in range(12):
            mid = 0.5 * (lo_t + hi_t)
            p = o + mid[:, None] * d
            h, _ = terrain.sample(p[:, :2])
            below = p[:, 2] <= h
            hi_t = torch.where(below, mid, hi_t)
            lo_t = torch.where(below, lo_t, mid)
        t_hit[ii] = torch.where(found, 0.5 * (lo_t + hi_t), torch.full_like(tn, math.inf))
    color = torch.zeros((n, 3), dtype=torch.float32)
    ok = torch.isfinite(t_hit)
    if bool(ok.any()):
        p = origins[ok] + t_hit[ok, None] * dirs[ok]
        _, c = terrain.sample(p[:, :2])
        color[ok] = c
    return t_hit, color


def look_at_c2w(position: np.ndarray, yaw_rad: float, pitch_rad: float) -> np.ndarray:
    """Camera-to-world (OpenGL: x right, y up, z back) looking along yaw, pitched down."""
    forward = forward_from_yaw_pitch(yaw_rad, pitch_rad)
    return opencv_to_opengl_c2w(look_along(position, forward, min_side_norm=0.0))


def ring_poses(cfg: SyntheticConfig) -> list[np.ndarray]:
    """Concentric-ellipse camera poses, each looking at the region, pitched down."""
    pitch = math.radians(cfg.pitch_deg)
    n_rings = len(cfg.altitudes_m)
    poses = []
    for i in range(cfg.n_images):
        ring = i % n_rings
        alt = cfg.altitudes_m[ring]
        theta = 2 * math.pi * i / cfg.n_images + ring * 0.7
        # Horizontal distance to the looked-at point is alt / tan(pitch); aim at a point
        # half way between the centre and the ring so the whole region is seen.
        reach = alt / math.tan(pitch) if pitch < math.pi / 2 - 1e-6 else 0.0
        rx = 0.25 * cfg.size_x_m + reach
        ry = 0.25 * cfg.size_y_m + reach
        pos = np.array([rx * math.cos(theta), ry * math.sin(theta), alt])
        yaw = math.atan2(-pos[1], -pos[0])
        poses.append(look_at_c2w(pos, yaw, pitch))
    return poses


def write_synthetic_capture(out_dir: str | Path, cfg: SyntheticConfig | None = None) -> SyntheticTerrain:
    """Render the synthetic capture into `out_dir` in the simulator's format."""
    import cv2

    from nerf_nav.nerf.capture import camera_rays, pixel_directions_cam

    cfg = cfg or SyntheticConfig()
    out_dir = Path(out_dir)
    (out_dir / "images").mkdir(parents=True, exist_ok=True)
    (out_dir / "depth").mkdir(parents=True, exist_ok=True)
    terrain = make_terrain(cfg)
    fx = cfg.width / (2 * math.tan(math.radians(cfg.hfov_deg) / 2))
    intr = np.array([fx, fx, cfg.width / 2, cfg.height / 2])
    dirs_cam = torch.from_numpy(pixel_directions_cam(cfg.width, cfg.height, intr)).reshape(-1, 3)
    frames = []
    for i, c2w in enumerate(ring_poses(cfg)):
        o, d = camera_rays(torch.from_numpy(c2w)[None], dirs_cam)
        t, c = ray_cast(terrain, o, d)
        img = (c.reshape(cfg.height, cfg.width, 3).numpy() * 255 + 0.5).astype(np.uint8)
        name = f"{i:04d}"
        cv2.imwrite(str(out_dir / "images" / f"{name}.png"), img[..., ::-1])
        np.save(out_dir / "depth" / f"{name}.npy", t.reshape(cfg.height, cfg.width).float().numpy())
        frames.append(
            {
                "file_path": f"images/{name}.png",
                "depth_file_path": f"depth/{name}.npy",
                "transform_matrix": c2w.tolist(),
                "split": "test" if i % cfg.test_every == cfg.test_every - 1 else "train",
            }
        )
    meta = {
        "camera_model": "OPENCV",
        "fl_x": fx,
        "fl_y": fx,
        "cx": cfg.width / 2,
        "cy": cfg.height / 2,
        "w": cfg.width,
        "h": cfg.height,
        "aabb": terrain.aabb.tolist(),
        "scenario": "synthetic-flat" if cfg.flat else "synthetic",
        "seed": cfg.seed,
        "frames": frames,
    }
    (out_dir / "transforms.json").write_text(json.dumps(meta, indent=1))
    return terrain
