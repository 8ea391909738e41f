"""The NeRF map: a trained terrain radiance field plus the queries the planner needs.

docs/method.md section 3: the feature Phi(x) of a 2-D point x renders `n_rays` rays
pointing straight down on a square patch centred at x and concatenates each ray's
colour and depth: Phi(x) = [r_1, g_1, b_1, d_1, ..., r_N, g_N, b_N, d_N].

Ray layout inside a patch: a `side x side` grid (side = sqrt(n_rays)), offsets
`((i + 0.5) / side - 0.5) * patch_size_m`, row-major with y (south -> north) outer
and x (west -> east) inner; ray 1 is the south-west one. Depth is metres below
`camera_z_m` (the rays start at that height), so depth = camera_z_m - elevation.

A vertical ray meets the 2.5-D field's surface exactly once, at z = h(x, y), where
the colour is c(x, y); the volume-rendered colour/depth of such a ray equals
(c, camera_z_m - h) up to the shell width 1/s. `features` uses that closed form
(millions of rays/s on CPU); the tests check it against `TerrainField.render_rays`.

Raster layout (OccupancyGrid): row i <-> y = y_min + (i + 0.5) * cell, column j <->
x = x_min + (j + 0.5) * cell; row 0 is the southern edge.

Map file (torch.save, loaded with weights_only=True): magic, version, AABB, model
and feature configs, fp16 weights, metadata (scenario, capture hash, train config).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
from pathlib import Path
from typing import Any

import numpy as np
import torch

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import InputError, MapLoadError, OutOfMapError
from nerf_nav.nerf.model import ModelConfig, TerrainField, select_device

LOG = logging.getLogger(__name__)

MAP_MAGIC = "nerf-nav-map"
MAP_VERSION = 1
#: Points per internal batch of the feature / raster queries.
_CHUNK = 1 << 16


@dataclasses.dataclass(frozen=True)
class FeatureConfig:
    """NeRF terrain features Phi(x) (docs/method.md section 3)."""

    n_rays: int = doc_field(9, "Rays per feature patch, a square number (3x3 default) [-].")
    patch_size_m: float = doc_field(1.0, "Side of the square patch the rays cover [m].")
    camera_z_m: float = doc_field(100.0, "Height the vertical rays start from; depth is measured below it [m].")

    def __post_init__(self) -> None:
        n = type(self).__name__
        side = int(round(math.sqrt(self.n_rays)))
        require(self.n_rays >= 1 and side * side == self.n_rays, n, "n_rays", self.n_rays, "must be a square number >= 1")
        require(self.patch_size_m >= 0, n, "patch_size_m", self.patch_size_m, "must be >= 0")
        require(math.isfinite(self.camera_z_m), n, "camera_z_m", self.camera_z_m, "must be finite")

    @property
    def side(self) -> int:
        return int(round(math.sqrt(self.n_rays)))

    @property
    def dim(self) -> int:
        """Feature length 4 * n_rays."""
        return 4 * self.n_rays

    def offsets(self) -> np.ndarray:
        """(n_rays, 2) ray offsets from the patch centre [m] (y outer, x inner)."""
        k = self.side
        a = ((np.arange(k) + 0.5) / k - 0.5) * self.patch_size_m
        oy, ox = np.meshgrid(a, a, indexing="ij")
        return np.stack([ox.ravel(), oy.ravel()], -1)


@dataclasses.dataclass(frozen=True)
class NerfServerConfig:
    """Parameters of the `nerf_server` node (config/nerf_server.yaml; same names)."""

    map_path: str = doc_field("", "NeRF map file (scripts/build_map.py writes it); the launcher gives it, and "
                              "the node exits with an error while it is empty.")
    max_points: int = doc_field(65536, "Largest GetTerrainFeatures request [points].")
    max_pixels: int = doc_field(4_000_000, "Largest RenderTopDown request [cells].")
    cache_entries: int = doc_field(64, "Feature responses kept in the in-memory LRU cache [-].")
    torch_threads: int = doc_field(1, "torch.set_num_threads of the server [-].")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(self.max_points >= 1, n, "max_points", self.max_points, "must be >= 1")
        require(self.max_pixels >= 1, n, "max_pixels", self.max_pixels, "must be >= 1")
        require(self.cache_entries >= 1, n, "cache_entries", self.cache_entries, "must be >= 1")
        require(self.torch_threads >= 1, n, "torch_threads", self.torch_threads, "must be >= 1")


def raster_shape(x_min: float, y_min: float, x_max: float, y_max: float, cell: float) -> tuple[int, int]:
    """(H, W) cells of the raster over a region: ceil(extent / cell), less 1e-6 cell of slack.

    The one size rule of `NerfMap.feature_raster` / `render_top_down` and of the
    nerf_server's max_pixels check. Raises InputError for non-finite bounds or cell
    size, cell <= 0, an empty region, or a cell count too large to be a number.
    """
    if not all(math.isfinite(v) for v in (x_min, y_min, x_max, y_max, cell)):
        raise InputError("region and cell size must be finite")
    if cell <= 0:
        raise InputError(f"cell size must be > 0, got {cell}")
    if x_max <= x_min or y_max <= y_min:
        raise InputError(f"empty region x [{x_min}, {x_max}], y [{y_min}, {y_max}]")
    w_f, h_f = (x_max - x_min) / cell, (y_max - y_min) / cell
    if not (math.isfinite(w_f) and math.isfinite(h_f)):
        raise InputError(f"{w_f:.3g}x{h_f:.3g} cells: region too large for cell size {cell}")
    return int(math.ceil(h_f - 1e-6)), int(math.ceil(w_f - 1e-6))


def default_camera_z(aabb: np.ndarray) -> float:
    """Feature camera height: 10 m above the AABB top, rounded up to a metre."""
    return float(math.ceil(float(aabb[1][2]) + 10.0))


class NerfMap:
    """A loaded NeRF map. Build with `NerfMap.load(path)` or `NerfMap.from_model`.

    The constructor takes ownership of `model`: it is frozen (no grad, eval mode) and its
    weights are rounded to fp16 in place, so the in-memory map equals its saved file.
    """

    def __init__(
        self,
        model: TerrainField,
        sharpness: float,
        metadata: dict[str, Any] | None = None,
        feature_config: FeatureConfig | None = None,
        device: str = "auto",
    ) -> None:
        self.device = select_device(device)
        self.model = model.to(self.device).eval()
        with torch.no_grad():
            for p in self.model.parameters():
                p.requires_grad_(False)
                p.copy_(p.half().float())  # what the map file stores: save/load is exact
        self.sharpness = float(sharpness)
        self.metadata = dict(metadata or {})
        aabb = self.model.aabb.detach().cpu().double().numpy()
        self.feature_config = feature_config or FeatureConfig(camera_z_m=default_camera_z(aabb))
        self._aabb = aabb
        self.map_hash = self._compute_hash()

    # ------------------------------------------------------------ creation/io
    @classmethod
    def from_model(
        cls, model: TerrainField, sharpness: float | None = None, metadata: dict[str, Any] | None = None,
        feature_config: FeatureConfig | None = None,
    ) -> "NerfMap":
        """Wrap (a copy of) a trained field; weights are rounded to fp16 (what the file stores)."""
        fresh = TerrainField(model.aabb.detach().cpu(), model.config)
        fresh.load_state_dict({k: v.detach().cpu() for k, v in model.state_dict().items()})
        if sharpness is None:
            sharpness = float((metadata or {}).get("train_metrics", {}).get("final_sharpness_per_m", 30.0))
        return cls(fresh, sharpness, metadata, feature_config)

    def save(self, path: str | Path) -> None:
        """Write the map file atomically (fp16 weights)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        payload = {
            "magic": MAP_MAGIC,
            "version": MAP_VERSION,
            "aabb": self._aabb.tolist(),
            "model_config": json.dumps(dataclasses.asdict(self.model.config)),
            "feature_config": json.dumps(dataclasses.asdict(self.feature_config)),
            "sharpness": self.sharpness,
            "state": {k: v.detach().cpu().half() if v.is_floating_point() else v.cpu() for k, v in self.model.state_dict().items()},
            "metadata": json.dumps(self.metadata, default=str),
        }
        tmp = path.with_name(path.name + ".tmp")
        torch.save(payload, tmp)
        tmp.replace(path)

    @classmethod
    def load(cls, path: str | Path, device: str = "auto", feature_config: FeatureConfig | None = None) -> "NerfMap":
        """Read a map file.

        Args:
            path: the .nerfmap file.
            device: auto | cpu | cuda.
            feature_config: replaces the stored feature settings when given.
        Raises:
            MapLoadError: file missing, unreadable/corrupt, not a map, wrong version.
        """
        path = Path(path)
        if not path.is_file():
            raise MapLoadError(f"NeRF map file not found: {path} (build it with scripts/build_map.py)")
        try:
            payload = torch.load(path, map_location="cpu", weights_only=True)
        except Exception as exc:  # noqa: BLE001 - any unpickling failure means a bad file
            raise MapLoadError(f"NeRF map file {path} is corrupt or not a map file: {type(exc).__name__}: {exc}") from exc
        if not isinstance(payload, dict) or payload.get("magic") != MAP_MAGIC:
            raise MapLoadError(f"{path} is not a nerf-nav map file (no '{MAP_MAGIC}' header)")
        version = payload.get("version")
        if version != MAP_VERSION:
            raise MapLoadError(
                f"{path}: map file version {version!r} is not supported (this code reads version {MAP_VERSION}); "
                "rebuild it with scripts/build_map.py"
            )
        try:
            model_cfg = ModelConfig(**json.loads(payload["model_config"]))
            model = TerrainField(np.asarray(payload["aabb"]), model_cfg)
            model.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in payload["state"].items()})
            fc = feature_config or FeatureConfig(**json.loads(payload["feature_config"]))
            meta = json.loads(payload["metadata"])
            sharp = float(payload["sharpness"])
        except Exception as exc:  # noqa: BLE001
            raise MapLoadError(f"{path}: inconsistent map file contents: {type(exc).__name__}: {exc}") from exc
        return cls(model, sharp, meta, fc, device)

    def _compute_hash(self) -> str:
        h = hashlib.sha256()
        cfg = dataclasses.asdict(self.model.config)
        if not cfg["detail_fraction"]:
            # without a detail patch its settings change nothing: the hash of maps built before they existed holds
            cfg = {k: v for k, v in cfg.items() if not k.startswith("detail_")}
        h.update(json.dumps(cfg, sort_keys=True).encode())
        h.update(np.asarray(self._aabb, dtype=np.float32).tobytes())
        for k, v in sorted(self.model.state_dict().items()):
            h.update(k.encode())
            h.update(v.detach().cpu().half().numpy().tobytes() if v.is_floating_point() else v.cpu().numpy().tobytes())
        return h.hexdigest()[:16]

    # -------------------------------------------------------------- queries
    @property
    def aabb(self) -> np.ndarray:
        """(2, 3) float64 terrain bounds [[xmin, ymin, zmin], [xmax, ymax, zmax]] [m]."""
        return self._aabb.copy()

    def _check_points(self, xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, dtype=np.float64)
        if xy.ndim != 2 or xy.shape[1] != 2:
            raise InputError(f"points must have shape (N, 2), got {xy.shape}")
        if not np.isfinite(xy).all():
            raise InputError("points contain NaN or inf")
        lo, hi = self._aabb[0, :2], self._aabb[1, :2]
        out = ~((xy >= lo) & (xy <= hi)).all(axis=1)
        if out.any():
            i = int(np.argmax(out))
            raise OutOfMapError(
                f"{int(out.sum())} of {len(xy)} points outside the map x in [{lo[0]:.2f}, {hi[0]:.2f}], "
                f"y in [{lo[1]:.2f}, {hi[1]:.2f}] m (first: index {i}, ({xy[i, 0]:.2f}, {xy[i, 1]:.2f}))"
            )
        return xy

    @torch.no_grad()
    def surface(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Colour (N, 3) float32 [0, 1] and elevation (N,) float32 [m] at points xy (N, 2) [m].

        No bounds check (border-clamped); see `features` for the checked query.
        """
        xy = np.asarray(xy, dtype=np.float64)
        rgb = np.empty((len(xy), 3), np.float32)
        z = np.empty(len(xy), np.float32)
        for s in range(0, len(xy), _CHUNK):
            p = torch.from_numpy(xy[s : s + _CHUNK]).float().to(self.device)
            rgb[s : s + _CHUNK] = self.model.color(p).cpu().numpy()
            z[s : s + _CHUNK] = self.model.height(p).cpu().numpy()
        return rgb, z

    def features(self, xy: np.ndarray) -> np.ndarray:
        """Phi at points xy (N, 2) float64 map metres -> (N, 4 * n_rays) float32.

        Raises:
            InputError: wrong shape or non-finite values.
            OutOfMapError: a point lies outside the AABB footprint.
        """
        xy = self._check_points(xy)
        fc = self.feature_config
        pts = (xy[:, None, :] + fc.offsets()[None]).reshape(-1, 2)
        rgb, z = self.surface(pts)
        depth = (fc.camera_z_m - z).astype(np.float32)
        phi = np.concatenate([rgb, depth[:, None]], 1).reshape(len(xy), fc.dim)
        return phi

    def _cells(self, x_min: float, y_min: float, x_max: float, y_max: float, cell: float) -> tuple[int, int]:
        return raster_shape(x_min, y_min, x_max, y_max, cell)

    def _centres(self, x_min: float, y_min: float, h: int, w: int, cell: float) -> np.ndarray:
        xs = x_min + (np.arange(w) + 0.5) * cell
        ys = y_min + (np.arange(h) + 0.5) * cell
        gx, gy = np.meshgrid(xs, ys)  # (H, W): row <-> y
        return np.stack([gx.ravel(), gy.ravel()], -1)

    def feature_raster(
        self, x_min: float, y_min: float, x_max: float, y_max: float, cell_size_m: float,
        cache_dir: str | Path | None = None,
    ) -> np.ndarray:
        """Phi at every cell centre of a region -> (H, W, 4 * n_rays) float32 (row 0 = south).

        Cached as .npy in `cache_dir` under the map hash + region + feature settings.
        Raises OutOfMapError when a cell centre lies outside the map.
        """
        h, w = self._cells(x_min, y_min, x_max, y_max, cell_size_m)
        cache_path = None
        if cache_dir is not None:
            key = json.dumps([self.map_hash, x_min, y_min, x_max, y_max, cell_size_m, dataclasses.asdict(self.feature_config)])
            cache_path = Path(cache_dir) / f"phi_{self.map_hash}_{hashlib.sha256(key.encode()).hexdigest()[:12]}.npy"
            if cache_path.is_file():
                try:
                    arr = np.load(cache_path)
                    if arr.shape == (h, w, self.feature_config.dim) and arr.dtype == np.float32:
                        return arr
                except (OSError, ValueError) as exc:
                    LOG.warning("ignoring unreadable feature cache %s: %s", cache_path, exc)
        phi = self.features(self._centres(x_min, y_min, h, w, cell_size_m)).reshape(h, w, -1)
        if cache_path is not None:
            cache_path.parent.mkdir(parents=True, exist_ok=True)
            tmp = cache_path.with_name(cache_path.name + ".tmp")
            with open(tmp, "wb") as fh:
                np.save(fh, phi)
            tmp.replace(cache_path)
        return phi

    def render_top_down(
        self, x_min: float, y_min: float, x_max: float, y_max: float, resolution_m: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Straight-down render of a region: rgb (H, W, 3) float32 [0, 1], depth (H, W) float32
        [m below camera_z_m], row 0 = south. Raises OutOfMapError for cells outside the map."""
        h, w = self._cells(x_min, y_min, x_max, y_max, resolution_m)
        xy = self._check_points(self._centres(x_min, y_min, h, w, resolution_m))
        rgb, z = self.surface(xy)
        return rgb.reshape(h, w, 3), (self.feature_config.camera_z_m - z).reshape(h, w).astype(np.float32)

    @torch.no_grad()
    def render_views(
        self, c2w: np.ndarray, k: np.ndarray, width: int, height: int, depth_mode: str = "expected",
        distortion: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Volume-render pinhole views (evaluation).

        Args:
            c2w: (N, 4, 4) camera-to-world, nerfstudio/OpenGL convention, map frame.
            k: (3, 3) intrinsics [px].
            width, height: image size [px].
            depth_mode: "expected" (weighted mean) or "threshold" (accumulation = 0.5).
            distortion: optional OpenCV (k1, k2, p1, p2).
        Returns:
            rgb (N, H, W, 3) float32 [0, 1], depth (N, H, W) float32 z-depth [m]
            (inf where the ray leaves the map without meeting the terrain).
        """
        from nerf_nav.nerf.capture import camera_rays, intrinsics_from_matrix, pixel_directions_cam

        if depth_mode not in ("expected", "threshold"):
            raise InputError(f"depth_mode must be 'expected' or 'threshold', got {depth_mode!r}")
        c2w = np.asarray(c2w, dtype=np.float64).reshape(-1, 4, 4)
        dirs = torch.from_numpy(pixel_directions_cam(width, height, intrinsics_from_matrix(k), distortion))
        dirs = dirs.reshape(-1, 3).float().to(self.device)
        anti_alias = bool(self.metadata.get("train_config", {}).get("anti_alias", True))
        pixel_scale = 1.0 / float(np.asarray(k)[0, 0]) if anti_alias else None
        rgb = np.empty((len(c2w), height * width, 3), np.float32)
        depth = np.empty((len(c2w), height * width), np.float32)
        for n, pose in enumerate(c2w):
            o, d = camera_rays(torch.from_numpy(pose).float().to(self.device)[None], dirs)
            for s in range(0, o.shape[0], _CHUNK // 2):
                out = self.model.render_rays(o[s : s + _CHUNK // 2], d[s : s + _CHUNK // 2], self.sharpness,
                                             pixel_scale=pixel_scale)
                dd = out.depth if depth_mode == "expected" else out.depth_threshold
                dd = torch.where(out.hit, dd, torch.full_like(dd, math.inf))
                rgb[n, s : s + _CHUNK // 2] = out.rgb.clamp(0, 1).cpu().numpy()
                depth[n, s : s + _CHUNK // 2] = dd.cpu().numpy()
        return rgb.reshape(-1, height, width, 3), depth.reshape(-1, height, width)
