#!/usr/bin/env python3
"""Figure: a stereo local costmap with the scored arc fan (like the paper's AutoNav figure).

Renders a synthetic rocky scene with the test support's small ray marcher (tests/support/planning_synthetic.py), runs the
stereo costmap pipeline (SGBM -> points -> plane-fit cells), poses the grid in map and
scores the arcs toward an off-axis local goal. Writes docs/images/planning_local_arcs.png.

Usage: python scripts/plot_local_costmap.py [--out PATH] [--seed N]
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import colors  # noqa: E402
from scipy import ndimage  # noqa: E402

from nerf_nav.planning.arcs import ArcSelector, ArcSelectorConfig  # noqa: E402
from nerf_nav.planning.stereo_costmap import StereoCostmap, StereoCostmapConfig, grid_to_map  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the synthetic scenes are test support, not package code
from support.planning_synthetic import Terrain, add_rocks, random_texture, render_stereo  # noqa: E402


def grid_corners(grid) -> np.ndarray:
    h, w = grid.shape
    r = grid.resolution_m
    return grid.grid_to_parent(np.array([[0, 0], [w * r, 0], [w * r, h * r], [0, h * r], [0, 0]], float))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "planning_local_arcs.png")
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    res, n = 0.05, 1000  # 50 m x 50 m terrain centred on the rover
    base = ndimage.gaussian_filter(rng.standard_normal((n, n)), 100) * 25.0
    field = np.zeros((n, n), bool)
    field[500:570, 600:700] = True  # rocks 5-10 m ahead, y 0-3.5 m (left of centre); rows = y, cols = x
    field[380:460, 720:820] = True  # rocks 11-16 m ahead, y -6..-2 m (right)
    hgt = add_rocks(base, rng, res, field, 40, (0.15, 0.45), (0.25, 0.6))
    terrain = Terrain(hgt, random_texture(rng, (n, n), 1.0), res, -25.0, -25.0)
    pose = (0.0, 0.0, 0.0)
    s = render_stereo(terrain, pose, step_m=0.04)
    sc_cfg = StereoCostmapConfig()
    grid_b = StereoCostmap(sc_cfg).compute(s["left"], s["right"], s["K"], s["baseline_m"], s["T_base_cam"])
    # show the same costmap for a rover somewhere in map: pose the base grid with a heading
    map_pose = (120.0, 40.0, math.radians(30.0))
    grid_m = grid_to_map(grid_b, *map_pose)
    c, sn = math.cos(map_pose[2]), math.sin(map_pose[2])
    goal_b = np.array([17.0, 6.0])  # local goal ahead-left in base_link
    goal = (map_pose[0] + c * goal_b[0] - sn * goal_b[1], map_pose[1] + sn * goal_b[0] + c * goal_b[1])
    arc_cfg = ArcSelectorConfig(lethal_cost=sc_cfg.lethal_cost)
    choice = ArcSelector(arc_cfg).select(grid_m, map_pose, goal)

    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(14, 6.2), gridspec_kw={"width_ratios": [1.0, 1.25]})
    ax0.imshow(s["left"], cmap="gray")
    ax0.set_title("left rectified image (synthetic rocky regolith, 320x240)")
    ax0.axis("off")
    # costmap drawn cell by cell in map coordinates (rotated grid) with pcolormesh
    h, w = grid_m.shape
    jj, ii = np.meshgrid(np.arange(w + 1), np.arange(h + 1))
    corners = grid_m.grid_to_parent(np.stack([jj * grid_m.resolution_m, ii * grid_m.resolution_m], -1))
    data = np.ma.masked_invalid(grid_m.data)
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_over("red")
    cmap.set_bad("0.85")
    norm = colors.Normalize(0.0, sc_cfg.lethal_cost * 0.999)
    mesh = ax1.pcolormesh(corners[..., 0], corners[..., 1], data, cmap=cmap, norm=norm, shading="flat")
    cb = fig.colorbar(mesh, ax=ax1, extend="max", shrink=0.85)
    cb.set_label("cell cost [cost units] (red = lethal, grey = unknown)")
    finite = np.isfinite(choice.scores)
    if finite.any():
        snorm = colors.Normalize(choice.scores[finite].min(), choice.scores[finite].max())
    for k, arc in enumerate(choice.arcs_xy):
        pts = np.vstack([[map_pose[0], map_pose[1]], arc])
        if not choice.admissible[k]:
            ax1.plot(pts[:, 0], pts[:, 1], color="k", lw=1.0, ls="--", alpha=0.7)
        else:
            ax1.plot(pts[:, 0], pts[:, 1], color=plt.get_cmap("autumn")(snorm(choice.scores[k])), lw=1.6)
    if choice.index >= 0:
        best = np.vstack([[map_pose[0], map_pose[1]], choice.arcs_xy[choice.index]])
        ax1.plot(best[:, 0], best[:, 1], color="white", lw=4.0)
        ax1.plot(best[:, 0], best[:, 1], color="magenta", lw=2.0, label=f"chosen: omega = {choice.omega_rad_s:+.3f} rad/s")
    ax1.plot([], [], color="k", ls="--", label="inadmissible (crosses a lethal cell)")
    ax1.plot([], [], color="orange", label="admissible, coloured by score (yellow = worse)")
    ax1.plot(*grid_corners(grid_m).T, color="k", lw=0.8)
    ax1.plot(map_pose[0], map_pose[1], marker=(3, 0, math.degrees(map_pose[2]) - 90), ms=14, color="blue",
             label="rover (map pose)")
    ax1.plot(*goal, marker="*", ms=16, color="gold", mec="k", label="local goal")
    ax1.set_aspect("equal")
    ax1.set_xlabel("map x [m]")
    ax1.set_ylabel("map y [m]")
    ax1.set_title(f"local costmap in map ({sc_cfg.cell_size_m:g} m cells, {sc_cfg.d_thresh_m:g} m ahead x "
                  f"{2 * sc_cfg.d_thresh_m:g} m across) and {arc_cfg.n_arcs} arcs")
    ax1.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}; chosen arc {choice.index} omega {choice.omega_rad_s:+.3f} rad/s; "
          f"{int((~choice.admissible).sum())} inadmissible; reason '{choice.reason}'")


if __name__ == "__main__":
    main()
