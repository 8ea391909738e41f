#!/usr/bin/env python3
"""Write the simulator's documentation images (docs/images/sim_*.png).

  sim_stereo_pair.png  rover stereo pair (left | right) and the left z-depth, 3 m in front
                       of the medium-rock field, and the same for the small-rock field
  sim_top_down.png     the site from above: top-down prior image and true cost C* with
                       start, goal, straight route and rock-field outlines, plus a
                       nadir render of the field edge from 25 m (rocks and shadows)
  sim_aerial.png       aerial capture images, one per ring (10 m ... 200 m)

Usage: python scripts/render_sim_pngs.py [--out docs/images]
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from nerf_nav.sim.aerial import capture_aerial  # noqa: E402
from nerf_nav.sim.camera import PinholeCamera, StereoRig, look_at  # noqa: E402
from nerf_nav.sim.renderer import TerrainRenderer  # noqa: E402
from nerf_nav.sim.rover import pose_matrix  # noqa: E402
from nerf_nav.sim.scenario import load_scenario  # noqa: E402
from nerf_nav.sim.world import World  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _depth_vis(depth: np.ndarray, max_m: float = 40.0) -> np.ndarray:
    d = np.where(np.isfinite(depth), np.clip(depth, 0, max_m), max_m) / max_m
    rgb = (plt.get_cmap("turbo")(1.0 - d)[..., :3] * 255).astype(np.uint8)
    rgb[~np.isfinite(depth)] = 0
    return rgb


def stereo_pair(out: Path) -> None:
    rows = []
    labels = []
    for name in ("medium_rocks", "small_rocks"):
        sc = load_scenario(name)
        world = World.from_scenario(sc)
        r = TerrainRenderer(world)
        x0 = min(p[0] for p in sc.rock_fields[0].outline()) - 3.0  # 3 m before the field
        y0 = sc.start.y
        base = pose_matrix(x0, y0, float(world.ground_height_at(x0, y0)), 0.0, 0.0, 0.0)
        st = r.render_stereo(base, StereoRig())
        rows.append(np.concatenate([st.left_rgb, st.right_rgb, _depth_vis(st.left_depth)], axis=1))
        labels.append(f"{name}: left | right | left z-depth (0-40 m, black = sky), rover 3 m before the field")
        r.release()
    fig, axes = plt.subplots(len(rows), 1, figsize=(14.4, 3.9 * len(rows)), dpi=100)
    for ax, img, lab in zip(axes, rows, labels):
        ax.imshow(img)
        ax.set_title(lab, fontsize=9)
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(out / "sim_stereo_pair.png")
    plt.close(fig)


def top_down(out: Path) -> None:
    sc = load_scenario("medium_rocks")
    world = World.from_scenario(sc)
    gt = world.ground_truth(1.0)
    reg = sc.region
    ext = (reg.x_min, reg.x_max, reg.y_min, reg.y_max)
    fig = plt.figure(figsize=(14, 7.2), dpi=100)
    ax1 = fig.add_subplot(2, 2, 1)
    ax2 = fig.add_subplot(2, 2, 3)
    ax3 = fig.add_subplot(1, 2, 2)
    ax1.imshow(gt.top_down_rgb, origin="lower", extent=ext)
    ax1.set_title("top-down image at 1 m/px (the prior's input: rocks unresolved)", fontsize=9)
    im = ax2.imshow(np.log10(gt.cost + 1e-3), origin="lower", extent=ext, cmap="magma")
    ax2.set_title("true cost C* (log10), lethal rock cells bright", fontsize=9)
    fig.colorbar(im, ax=ax2, fraction=0.025)
    for ax in (ax1, ax2):
        for f in sc.rock_fields:
            pts = np.array(f.outline() + [f.outline()[0]])
            ax.plot(pts[:, 0], pts[:, 1], "c-", lw=1.2)
        ax.plot([sc.start.x, sc.goal[0]], [sc.start.y, sc.goal[1]], "w--", lw=0.8)
        ax.plot(sc.start.x, sc.start.y, "go", ms=7, label="start")
        ax.plot(*sc.goal, "r*", ms=11, label="goal")
        ax.add_patch(plt.Circle(sc.goal, sc.goal_tolerance_m, fill=False, color="r", lw=0.8))
        ax.set_xlabel("x east [m]")
        ax.set_ylabel("y north [m]")
    ax1.legend(loc="lower right", fontsize=8)
    # nadir render over the field's west edge
    r = TerrainRenderer(world, shadow_map_size=2048, shadow_max_distance_m=60.0, rock_max_distance_m=None)
    fx = min(p[0] for p in sc.rock_fields[0].outline()) + 4.0
    fy = sc.start.y
    gz = float(world.ground_height_at(fx, fy))
    c2w = look_at(np.array([fx, fy, gz + 25.0]), np.array([fx, fy, gz]))
    img = r.render(c2w, PinholeCamera(480, 480, 40.0)).rgb
    r.release()
    half = 25.0 * np.tan(np.radians(20.0))
    # look_at of a nadir view puts image-up = north, image-right = east
    ax3.imshow(img, extent=(fx - half, fx + half, fy - half, fy + half))
    ax3.set_title(f"nadir render from 25 m over the field's west edge ({sc.name}); sun az "
                  f"{sc.sun.azimuth_deg:.0f} deg, el {sc.sun.elevation_deg:.0f} deg", fontsize=9)
    ax3.set_xlabel("x east [m]")
    ax3.set_ylabel("y north [m]")
    fig.tight_layout()
    fig.savefig(out / "sim_top_down.png")
    plt.close(fig)


def aerial(out: Path) -> None:
    import json

    import cv2

    sc = load_scenario("medium_rocks")
    world = World.from_scenario(sc)
    with tempfile.TemporaryDirectory() as d:
        capture_aerial(world, d, n_images=40, width=320, height=240)
        meta = json.loads((Path(d) / "transforms.json").read_text())
        picks = {}
        for f in meta["frames"]:
            picks.setdefault(f["ring"], f)  # first image of every ring
        fig, axes = plt.subplots(1, len(picks), figsize=(3.2 * len(picks), 2.9), dpi=100)
        for ax, (ring, f) in zip(axes, sorted(picks.items())):
            img = cv2.imread(str(Path(d) / f["file_path"]))[:, :, ::-1]
            ax.imshow(img)
            ax.set_title(f"ring {ring}: {f['altitude_m']:.0f} m, pitch 45 deg", fontsize=9)
            ax.axis("off")
    fig.tight_layout()
    fig.savefig(out / "sim_aerial.png")
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "images")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    stereo_pair(args.out)
    top_down(args.out)
    aerial(args.out)
    for name in ("sim_stereo_pair.png", "sim_top_down.png", "sim_aerial.png"):
        print(args.out / name)


if __name__ == "__main__":
    main()
