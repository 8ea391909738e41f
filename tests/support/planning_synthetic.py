"""Small synthetic terrain + stereo renderer for the planning tests, benchmarks and figures.

Not the project's simulator (nerf_nav/sim/): a pure-numpy ray marcher over a height
field, enough to check the stereo costmap end to end with a known truth.
All rasters are in grid layout: row i along map y, column j along map x, cell (0, 0)
corner at (origin_x_m, origin_y_m).
"""
from __future__ import annotations

import dataclasses

import numpy as np
from scipy import ndimage

from nerf_nav.planning.clusters import ClusterConfig
from nerf_nav.sim.geometry import pose_matrix as sim_pose_matrix


@dataclasses.dataclass(frozen=True)
class Terrain:
    """A height field with albedo.

    Attributes:
        height_m: (H, W) float64 terrain height [m].
        albedo: (H, W) float64 reflectance in [0, 1].
        resolution_m: raster cell size [m].
        origin_x_m: map x of the raster corner [m].
        origin_y_m: map y of the raster corner [m].
    """

    height_m: np.ndarray
    albedo: np.ndarray
    resolution_m: float
    origin_x_m: float = 0.0
    origin_y_m: float = 0.0

    def _bilinear(self, a: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        gx = (x - self.origin_x_m) / self.resolution_m - 0.5
        gy = (y - self.origin_y_m) / self.resolution_m - 0.5
        return ndimage.map_coordinates(a, [gy.ravel(), gx.ravel()], order=1, mode="nearest").reshape(x.shape)

    def height_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinear height [m] at map points."""
        return self._bilinear(self.height_m, x, y)

    def albedo_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinear albedo at map points."""
        return self._bilinear(self.albedo, x, y)


def random_texture(rng: np.random.Generator, shape: tuple[int, int], sigma_px: float = 1.0) -> np.ndarray:
    """Band-limited random texture in [0, 1] (regolith-like speckle at several scales)."""
    t = np.zeros(shape)
    for s, wgt in ((sigma_px, 0.6), (4 * sigma_px, 0.3), (16 * sigma_px, 0.1)):
        n = ndimage.gaussian_filter(rng.standard_normal(shape), s)
        t += wgt * n / (n.std() + 1e-12)
    t = (t - t.min()) / (t.max() - t.min() + 1e-12)
    return 0.15 + 0.7 * t


def add_rocks(height: np.ndarray, rng: np.random.Generator, resolution_m: float, mask: np.ndarray,
              n_rocks: int, h_range_m: tuple[float, float], r_range_m: tuple[float, float]) -> np.ndarray:
    """Add hemispherical-cap rocks with random heights/radii at random cells of ``mask``."""
    out = height.copy()
    ii, jj = np.nonzero(mask)
    if ii.size == 0:
        return out
    pick = rng.integers(0, ii.size, n_rocks)
    hh, ww = height.shape
    for k in range(n_rocks):  # rocks are few; a loop over rocks is fine here
        ci, cj = ii[pick[k]], jj[pick[k]]
        hgt = rng.uniform(*h_range_m)
        rad = rng.uniform(*r_range_m)
        rp = int(np.ceil(rad / resolution_m)) + 1
        i0, i1 = max(0, ci - rp), min(hh, ci + rp + 1)
        j0, j1 = max(0, cj - rp), min(ww, cj + rp + 1)
        di, dj = np.meshgrid(np.arange(i0, i1) - ci, np.arange(j0, j1) - cj, indexing="ij")
        d2 = (di * di + dj * dj) * resolution_m ** 2
        cap = hgt * np.sqrt(np.clip(1.0 - d2 / rad ** 2, 0.0, None))
        out[i0:i1, j0:j1] = np.maximum(out[i0:i1, j0:j1], height[i0:i1, j0:j1] + cap)
    return out


def render_view(terrain: Terrain, K: np.ndarray, image_size: tuple[int, int], T_map_cam: np.ndarray,
                max_range_m: float = 60.0, step_m: float = 0.05,
                sun_dir: tuple[float, float, float] = (0.4, 0.3, 0.87)) -> tuple[np.ndarray, np.ndarray]:
    """Ray-march a pinhole camera over the height field.

    Args:
        K: 3x3 intrinsics; image_size: (H, W) [px]; T_map_cam: 4x4 optical -> map.
    Returns:
        (image (H, W) float64 in [0, 1] (Lambert-shaded albedo, 0 for sky), depth (H, W)
        optical z [m], inf where the ray hits nothing).
    """
    h, w = image_size
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    d_opt = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u)], -1)
    r = T_map_cam[:3, :3]
    o = T_map_cam[:3, 3]
    d = d_opt @ r.T  # direction per unit optical z
    norm = np.linalg.norm(d, axis=-1)
    t_max = max_range_m
    # per-unit-z steps so the depth is directly optical z
    dz = step_m / norm
    n_steps = int(np.ceil(t_max / step_m))
    hit_t = np.full((h, w), np.inf)
    prev_t = np.zeros((h, w))
    prev_gap = o[2] - terrain.height_at(np.full((h, w), o[0]), np.full((h, w), o[1]))
    active = np.ones((h, w), bool)
    for k in range(1, n_steps + 1):
        t = k * dz
        idx = np.nonzero(active)
        if idx[0].size == 0:
            break
        tt = t[idx]
        p = o + d[idx] * tt[:, None]
        gap = p[:, 2] - terrain.height_at(p[:, 0], p[:, 1])
        crossed = gap <= 0
        if np.any(crossed):
            g0 = prev_gap[idx][crossed]
            g1 = gap[crossed]
            t0 = prev_t[idx][crossed]
            t1 = tt[crossed]
            frac = g0 / np.maximum(g0 - g1, 1e-12)
            ci = (idx[0][crossed], idx[1][crossed])
            hit_t[ci] = t0 + frac * (t1 - t0)
            active[ci] = False
        prev_gap[idx] = gap
        prev_t[idx] = tt
        beyond = tt * norm[idx] > t_max
        active[idx[0][beyond], idx[1][beyond]] = False
    img = np.zeros((h, w))
    hit = np.isfinite(hit_t)
    p = o + d[hit] * hit_t[hit][:, None]
    e = terrain.resolution_m
    gx = (terrain.height_at(p[:, 0] + e, p[:, 1]) - terrain.height_at(p[:, 0] - e, p[:, 1])) / (2 * e)
    gy = (terrain.height_at(p[:, 0], p[:, 1] + e) - terrain.height_at(p[:, 0], p[:, 1] - e)) / (2 * e)
    nrm = np.stack([-gx, -gy, np.ones_like(gx)], -1)
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    sun = np.asarray(sun_dir) / np.linalg.norm(sun_dir)
    shade = 0.25 + 0.75 * np.clip(nrm @ sun, 0.0, 1.0)
    img[hit] = np.clip(terrain.albedo_at(p[:, 0], p[:, 1]) * shade, 0.0, 1.0)
    return img, hit_t


def stereo_rig(fx_px: float, image_size: tuple[int, int], baseline_m: float, cam_height_m: float,
               pitch_down_rad: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(K, T_base_left, T_base_right): a forward camera pair on a rover, right camera +B along optical x."""
    from nerf_nav.planning.stereo_costmap import optical_to_base_transform

    h, w = image_size
    k = np.array([[fx_px, 0.0, w / 2.0], [0.0, fx_px, h / 2.0], [0.0, 0.0, 1.0]])
    t_left = optical_to_base_transform(0.0, baseline_m / 2.0, cam_height_m, pitch_down_rad)
    t_right = t_left.copy()
    t_right[:3, 3] = t_left[:3, 3] + t_left[:3, :3] @ np.array([baseline_m, 0.0, 0.0])
    return k, t_left, t_right


def pose_matrix(x_m: float, y_m: float, yaw_rad: float, z_m: float = 0.0) -> np.ndarray:
    """4x4 base_link -> map for a planar pose (the simulator's pose_matrix, level)."""
    return sim_pose_matrix(x_m, y_m, z_m, yaw_rad, 0.0, 0.0)


def render_stereo(terrain: Terrain, rover_xy_yaw: tuple[float, float, float], fx_px: float = 277.0,
                  image_size: tuple[int, int] = (240, 320), baseline_m: float = 0.3,
                  cam_height_m: float = 1.5, pitch_down_rad: float = 0.25, step_m: float = 0.05,
                  max_range_m: float = 40.0) -> dict:
    """Render a rectified stereo pair from a rover pose on the terrain (ground height added to z).

    Returns a dict with left, right (uint8 mono), depth_left (optical z [m]), K,
    T_base_cam (left), baseline_m.
    """
    x, y, yaw = rover_xy_yaw
    k, t_l, t_r = stereo_rig(fx_px, image_size, baseline_m, cam_height_m, pitch_down_rad)
    z0 = float(terrain.height_at(np.array([x]), np.array([y]))[0])
    t_mb = pose_matrix(x, y, yaw, z0)
    left, depth = render_view(terrain, k, image_size, t_mb @ t_l, max_range_m, step_m)
    right, _ = render_view(terrain, k, image_size, t_mb @ t_r, max_range_m, step_m)
    to_u8 = lambda a: np.clip(np.rint(a * 255), 0, 255).astype(np.uint8)  # noqa: E731
    return {"left": to_u8(left), "right": to_u8(right), "depth_left": depth, "K": k,
            "T_base_cam": t_l, "baseline_m": baseline_m, "ground_z_m": z0}


@dataclasses.dataclass(frozen=True)
class GlobalScene:
    """A synthetic global region with a rock field (grid layout, 1 cell = resolution_m).

    Attributes:
        rgb: (H, W, 3) float top-down colour in [0, 1] (one ray per cell centre).
        height_m: (H, W) top-down height at the cell centres [m].
        features: (H, W, D) float32 NeRF-like features: rgb + depth of n x n rays per cell.
        rock_mask: (H, W) bool, the rock field region.
        true_cost: (H, W) float32 cost a local costmap would see [cost units].
        resolution_m: cell size [m].
        cell_texture: (H, W) grey std within each cell of the fine render.
    """

    rgb: np.ndarray
    height_m: np.ndarray
    features: np.ndarray
    rock_mask: np.ndarray
    true_cost: np.ndarray
    resolution_m: float
    cell_texture: np.ndarray | None = None


#: Cluster weights for `rock_field_scene`, whose rocks show in colour texture only (its
#: height has no rock relief); the defaults are tuned on NeRF renders, where height
#: roughness leads (planning/clusters.py).
TEXTURE_LED_CLUSTERS = ClusterConfig(n_clusters=3, w_albedo=0.3, w_texture=1.0, w_slope=0.5, w_rough=0.3)


def rock_field_scene(rng: np.random.Generator, shape: tuple[int, int] = (135, 275), resolution_m: float = 2.0,
                     sub: int = 8, rock_h_m: tuple[float, float] = (0.2, 0.4), rocks_per_m2: float = 0.08,
                     field_center_frac: tuple[float, float] = (0.5, 0.5),
                     field_radii_frac: tuple[float, float] = (0.25, 0.12), altitude_m: float = 100.0,
                     lethal_cost: float = 10.0) -> GlobalScene:
    """Generate a lunar-like region: smooth rolling regolith with an elliptical rock field.

    The fine height/albedo rasters have ``sub`` samples per cell; the top-down render
    takes one sample per cell centre; features take a 2x2 grid of rays per cell
    (D = 16); the true cost per cell is 20 * std(h) + 10 * (max - min) over the
    cell's fine samples, lethal_cost when max - min >= 0.2 m.
    """
    h, w = shape
    fr = resolution_m / sub
    hf, wf = h * sub, w * sub
    yy, xx = np.mgrid[0:hf, 0:wf] * fr
    base = ndimage.gaussian_filter(rng.standard_normal((hf, wf)), 20.0 / fr)
    base = 1.5 * base / (np.abs(base).max() + 1e-12)
    cy, cx = field_center_frac[0] * h * resolution_m, field_center_frac[1] * w * resolution_m
    ry, rx = field_radii_frac[0] * h * resolution_m, field_radii_frac[1] * w * resolution_m
    # an irregular blob: ellipse with a wobbly boundary
    ang = np.arctan2(yy - cy, xx - cx)
    wob = 1.0 + 0.15 * np.sin(3 * ang + rng.uniform(0, 6.28)) + 0.08 * np.sin(5 * ang + rng.uniform(0, 6.28))
    field_fine = ((xx - cx) / rx) ** 2 + ((yy - cy) / ry) ** 2 <= wob ** 2
    n_rocks = int(rocks_per_m2 * field_fine.sum() * fr * fr)
    height = add_rocks(base, rng, fr, field_fine, n_rocks, rock_h_m, (0.3, 0.7))
    alb = random_texture(rng, (hf, wf), 1.0)
    alb = 0.35 + 0.3 * alb
    gy, gx = np.gradient(height, fr)
    nrm = np.stack([-gx, -gy, np.ones_like(gx)], -1)
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    sun = np.array([0.6, 0.2, 0.77])
    sun /= np.linalg.norm(sun)
    shaded = np.clip(alb * (0.2 + 0.8 * np.clip(nrm @ sun, 0, 1)) / 0.8, 0, 1)
    rgb_f = np.stack([shaded, 0.97 * shaded, 0.93 * shaded], -1)
    c = sub // 2
    rgb = rgb_f[c::sub, c::sub]
    height_c = height[c::sub, c::sub]
    q = sub // 4
    feats = []
    for a in (q, 3 * q):
        for b in (q, 3 * q):
            feats.append(np.concatenate([rgb_f[a::sub, b::sub], (altitude_m - height[a::sub, b::sub])[..., None]], -1))
    features = np.concatenate(feats, -1).astype(np.float32)
    blocks = height.reshape(h, sub, w, sub)
    rng_h = blocks.max(axis=(1, 3)) - blocks.min(axis=(1, 3))
    std_h = blocks.std(axis=(1, 3))
    true_cost = np.minimum(20 * std_h + 10 * rng_h, lethal_cost)
    true_cost[rng_h >= 0.2] = lethal_cost
    rock_mask = field_fine[c::sub, c::sub]
    cell_tex = shaded.reshape(h, sub, w, sub).std(axis=(1, 3))
    return GlobalScene(rgb, height_c, features, rock_mask, true_cost.astype(np.float32), resolution_m, cell_tex)
