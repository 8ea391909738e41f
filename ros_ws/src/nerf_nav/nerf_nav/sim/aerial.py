"""Aerial image capture for the NeRF map (docs/method.md section 2).

The paper flies roughly concentric circles over the global region at 10-200 m with
the camera pitched 45 deg down, ~200 images. Here each ring k has an altitude h_k
(above the region's mean ground height) and a "look ellipse" with semi-axes
f_k * (half width, half height) of the region around its centre: the camera's
optical axis hits the ground datum on that ellipse, and the camera stands
h_k / tan(pitch) further out, looking inwards. f_k grows log-linearly with altitude
from 0.15 (lowest ring: close-ups of the region's middle, where scenarios put the rock
field between start and goal) to 0.55 (highest ring).

Coverage: at 45 deg pitch and 70 deg hfov an image sees the ground from ~0.3 h to
~3.2 h ahead, ~2 h wide. A 200 m ring therefore sees (almost) the whole 600 m x
300 m region in every image; a 10 m ring sees a 20 m-wide strip along its look
ellipse (covering the region at 10 m would take ~2000 images), so the low rings add
close-up detail of the middle and the high rings give full coverage. Images per ring
grow with sqrt(ring perimeter / footprint width).

Output (nerfstudio-style, see docs/sim.md): ``transforms.json``, ``images/NNNN.png``,
``depth/NNNN.npy`` (float32 z-depth [m], +inf = sky).
"""
from __future__ import annotations

import dataclasses
import json
import logging
import math
import time
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from nerf_nav.errors import InputError
from nerf_nav.sim.camera import PinholeCamera, opencv_to_opengl_c2w
from nerf_nav.sim.world import World

_LOG = logging.getLogger(__name__)

DEFAULT_ALTITUDES_M = (10.0, 25.0, 50.0, 100.0, 200.0)
LOW_RING_FRACTION = 0.15  # look-ellipse size of the lowest ring / region half extents
HIGH_RING_FRACTION = 0.55  # ... of the highest ring (log-linear in altitude between)


@dataclasses.dataclass(frozen=True)
class AerialPose:
    """One planned aerial view."""

    c2w: np.ndarray  # (4, 4) camera-to-map, OpenCV axes
    altitude_m: float  # above the region's mean ground height [m]
    ring: int  # ring index (0 = lowest)


@dataclasses.dataclass(frozen=True)
class AerialCapture:
    """Result of ``capture_aerial``."""

    out_dir: Path
    transforms_path: Path
    n_train: int
    n_test: int
    seconds: float  # wall time of rendering + writing [s]


def _ring_counts(n_images: int, weights: np.ndarray) -> list[int]:
    raw = weights / weights.sum() * n_images
    counts = np.maximum(np.floor(raw).astype(int), 1)
    while counts.sum() < n_images:
        counts[np.argmax(raw - counts)] += 1
    while counts.sum() > n_images:
        counts[np.argmax(counts)] -= 1
    return [int(c) for c in counts]


def look_ellipse_radius(region, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The capture's ring coordinate of map points: ((x - cx) / hx)^2 + ((y - cy) / hy)^2, square-rooted
    (0 at the region's centre, 1 at the middle of each edge, sqrt(2) at the corners).

    A ring whose look ellipse has size fraction f (module docstring) aims at the points
    where this is f: LOW_RING_FRACTION for the lowest ring, HIGH_RING_FRACTION for the
    highest. So the detail the capture gives a point falls off with it.
    """
    cx, cy = region.center
    hx, hy = 0.5 * region.width_m, 0.5 * region.height_m
    return np.hypot((np.asarray(x, float) - cx) / hx, (np.asarray(y, float) - cy) / hy)


PATTERNS = ("rings", "grid")


def _pose(look_x: float, look_y: float, fwd_h: np.ndarray, alt: float, datum: float, pitch: float,
          ring: int) -> AerialPose:
    """A camera `alt` above the datum whose optical axis meets the datum at (look_x, look_y),
    heading along the horizontal unit vector fwd_h, pitched `pitch` [rad] down, no roll."""
    back = alt / math.tan(pitch) if pitch < math.pi / 2 - 1e-9 else 0.0
    eye = np.array([look_x - fwd_h[0] * back, look_y - fwd_h[1] * back, datum + alt])
    z_axis = np.array([math.cos(pitch) * fwd_h[0], math.cos(pitch) * fwd_h[1], -math.sin(pitch)])
    x_axis = np.array([fwd_h[1], -fwd_h[0], 0.0])  # right of the heading
    y_axis = np.cross(z_axis, x_axis)
    c2w = np.eye(4)
    c2w[:3, 0], c2w[:3, 1], c2w[:3, 2], c2w[:3, 3] = x_axis, y_axis, z_axis, eye
    return AerialPose(c2w=c2w, altitude_m=alt, ring=ring)


def _grid_points(n: int, reg, phase: float) -> np.ndarray:
    """n look points on a lattice over the region's inner 90 %, about as many per metre in x as
    in y, shifted by `phase` of a lattice step (staggers one altitude against the next; the
    shifted lattice wraps its last column and row round to the west and south edges)."""
    ny = max(1, int(round(math.sqrt(n * reg.height_m / reg.width_m))))
    nx = int(math.ceil(n / ny))
    xs = reg.x_min + reg.width_m * (0.05 + 0.9 * np.sort((np.arange(nx) + 0.5 + phase) % nx) / nx)
    ys = reg.y_min + reg.height_m * (0.05 + 0.9 * np.sort((np.arange(ny) + 0.5 + phase) % ny) / ny)
    pts = [(x, y) for j, y in enumerate(ys) for x in (xs if j % 2 == 0 else xs[::-1])]  # boustrophedon
    pick = np.linspace(0, len(pts) - 1, n).round().astype(int)
    return np.asarray(pts)[pick]


def aerial_poses(world: World, n_images: int = 200, altitudes_m: Sequence[float] = DEFAULT_ALTITUDES_M,
                 pitch_deg: float = 45.0, hfov_deg: float = 70.0, pattern: str = "rings") -> list[AerialPose]:
    """Camera poses over ``world.region`` (see module docstring): on concentric rings ('rings'),
    or ('grid') on a lattice of look points over the whole region at every altitude, the
    heading turning by 90 deg from one image to the next (by 180 deg every 8th image, so that
    the held-out views, every 8th, do not all share one heading), so every part of the region
    gets the detail of every altitude (images per altitude in proportion to 1 / altitude).

    Raises:
        InputError: no altitudes, non-positive altitude, pitch outside (0, 90], n_images < number
            of altitudes, unknown pattern.
    """
    if pattern not in PATTERNS:
        raise InputError(f"pattern={pattern!r}: one of {PATTERNS}")
    alts = sorted(float(a) for a in altitudes_m)
    if not alts or alts[0] <= 0:
        raise InputError(f"altitudes_m={altitudes_m!r}: need at least one altitude > 0")
    if not 0 < pitch_deg <= 90:
        raise InputError(f"pitch_deg={pitch_deg!r}: must be in (0, 90]")
    if n_images < len(alts):
        raise InputError(f"n_images={n_images} must be >= the number of rings ({len(alts)})")
    reg = world.region
    cx, cy = reg.center
    hx, hy = 0.5 * reg.width_m, 0.5 * reg.height_m
    zs = world.ground_height_at(np.linspace(reg.x_min, reg.x_max, 64)[None, :],
                                np.linspace(reg.y_min, reg.y_max, 32)[:, None])
    datum = float(np.mean(zs))
    lo, hi = math.log(alts[0]), math.log(alts[-1])
    rel = [(math.log(a) - lo) / (hi - lo) if hi > lo else 0.0 for a in alts]  # 0 lowest .. 1 highest
    fracs = [LOW_RING_FRACTION + (HIGH_RING_FRACTION - LOW_RING_FRACTION) * q for q in rel]
    pitch = math.radians(pitch_deg)
    width_factor = 2 * math.sqrt(2) * math.tan(math.radians(hfov_deg) / 2)  # footprint width / altitude at 45 deg
    perims = np.array([2 * math.pi * math.sqrt(((f * hx) ** 2 + (f * hy) ** 2) / 2) for f in fracs])
    weights = np.sqrt(np.maximum(perims, 1.0) / (width_factor * np.array(alts)))
    if pattern == "grid":
        poses = []
        for k, (alt, n) in enumerate(zip(alts, _ring_counts(n_images, 1.0 / np.array(alts)))):
            for lx, ly in _grid_points(n, reg, 0.5 * (k % 2)):
                g = len(poses)  # the frame index, which capture_aerial's test split also counts
                t = 0.5 * math.pi * ((g + g // 8) % 4)
                poses.append(_pose(lx, ly, np.array([math.cos(t), math.sin(t)]), alt, datum, pitch, k))
        return poses
    counts = _ring_counts(n_images, weights)
    poses: list[AerialPose] = []
    for k, (alt, f, n) in enumerate(zip(alts, fracs, counts)):
        phase = 0.5 * k * 2 * math.pi / max(n, 1)  # stagger rings
        for i in range(n):
            t = phase + 2 * math.pi * i / n
            lx, ly = cx + f * hx * math.cos(t), cy + f * hy * math.sin(t)
            # outward direction: from the centre through the look point (fallback: the angle)
            d = np.array([lx - cx, ly - cy])
            nd = np.linalg.norm(d)
            d = d / nd if nd > 1e-6 else np.array([math.cos(t), math.sin(t)])
            poses.append(_pose(lx, ly, -d, alt, datum, pitch, k))  # looking inwards
    return poses


def capture_aerial(world: World, out_dir: str | Path, n_images: int = 200, width: int = 320, height: int = 240,
                   altitudes_m: Sequence[float] = DEFAULT_ALTITUDES_M, pitch_deg: float = 45.0,
                   held_out_every: int = 8, hfov_deg: float = 70.0, renderer=None,
                   progress: Callable[[int, int], None] | None = None, pattern: str = "rings") -> AerialCapture:
    """Render and save the aerial capture of ``world`` (format: module docstring and docs/sim.md).

    Args:
        world: the world to fly over (its region is the capture region).
        out_dir: output folder (created; existing files of the same names are overwritten).
        n_images: total images over all rings.
        width, height: image size [px].
        altitudes_m: ring altitudes above the region's mean ground height [m].
        pattern: 'rings' (concentric, the paper's) or 'grid' (`aerial_poses`).
        pitch_deg: camera pitch below the horizon [deg] (paper: 45).
        held_out_every: every n-th image gets split "test" (0 = none).
        hfov_deg: horizontal field of view [deg].
        renderer: a ``TerrainRenderer`` of ``world`` to reuse (default: a new one for aerial views).
        progress: optional callback(i, n) after each image.

    Returns:
        AerialCapture (paths, counts, wall time).
    """
    import cv2

    from nerf_nav.sim.renderer import TerrainRenderer

    if held_out_every < 0:
        raise InputError(f"held_out_every={held_out_every!r} must be >= 0")
    t0 = time.perf_counter()
    out = Path(out_dir)
    (out / "images").mkdir(parents=True, exist_ok=True)
    (out / "depth").mkdir(parents=True, exist_ok=True)
    cam = PinholeCamera(width, height, hfov_deg)
    poses = aerial_poses(world, n_images, altitudes_m, pitch_deg, hfov_deg, pattern)
    own = renderer is None
    if own:
        renderer = TerrainRenderer(world, shadow_map_size=2048, shadow_max_distance_m=800.0,
                                   rock_max_distance_m=None)
    frames = []
    n_test = 0
    try:
        for i, p in enumerate(poses):
            res = renderer.render(p.c2w, cam, with_depth=True)
            name = f"{i:04d}"
            cv2.imwrite(str(out / "images" / f"{name}.png"), res.rgb[:, :, ::-1])
            np.save(out / "depth" / f"{name}.npy", res.depth.astype(np.float32))
            split = "test" if held_out_every and i % held_out_every == held_out_every - 1 else "train"
            n_test += split == "test"
            frames.append({
                "file_path": f"images/{name}.png",
                "depth_file_path": f"depth/{name}.npy",
                "transform_matrix": opencv_to_opengl_c2w(p.c2w).tolist(),
                "split": split,
                "altitude_m": p.altitude_m,
                "ring": p.ring,
            })
            if progress is not None:
                progress(i + 1, len(poses))
    finally:
        if own:
            renderer.release()
    scen = world.scenario
    meta = {
        "camera_model": "OPENCV",
        "fl_x": cam.fx, "fl_y": cam.fy,
        # nerfstudio/COLMAP pixel convention (pixel centres at +0.5): cx = w/2 for a centred principal point
        "cx": cam.cx + 0.5, "cy": cam.cy + 0.5,
        "w": width, "h": height,
        "k1": 0.0, "k2": 0.0, "p1": 0.0, "p2": 0.0,
        "frames": frames,
        "aabb": world.terrain_aabb(),
        "scenario": scen.name if scen is not None else "",
        "seed": int(scen.seed) if scen is not None else 0,
        "terrain_seed": int(scen.terrain_seed) if scen is not None else 0,
        "region": list(world.region.as_tuple()),
        **({} if pattern == "rings" else {"pattern": pattern}),  # the default's files stay as they were
        "frame_id": "map",
        "axes": "map: x east, y north, z up [m]; transform_matrix: camera-to-map, OpenGL camera axes "
                "(x right, y up, z back)",
        "depth_format": "float32 .npy, z-depth along the optical axis [m], +inf = sky (no surface)",
        "sun_direction": [float(v) for v in world.sun_dir],
        "altitudes_m": sorted(float(a) for a in altitudes_m),
        "pitch_deg": float(pitch_deg),
        "hfov_deg": float(hfov_deg),
    }
    tpath = out / "transforms.json"
    tpath.write_text(json.dumps(meta, indent=1))
    secs = time.perf_counter() - t0
    _LOG.info("aerial capture: %d images (%d test) in %.1f s -> %s", len(frames), n_test, secs, out)
    return AerialCapture(out_dir=out, transforms_path=tpath, n_train=len(frames) - n_test, n_test=n_test, seconds=secs)
