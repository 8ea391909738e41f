#!/usr/bin/env python3
"""Figure: prior vs KRR-updated global costmap with the old and the new A* plan.

Synthetic scenario (tests/support/planning_synthetic.py, rock_field_scene): a 550 m x 270 m
region with an elliptical rock field between start and goal that the intensity prior
cannot see. The rover, driving the old plan, sees one local-costmap footprint
(20 m ahead x 40 m across) at the field's western edge; the updater fits the field's
cluster and A* re-routes around the whole field. Writes docs/images/planning_global_update.png.

Usage: python scripts/plot_global_update.py [--out PATH] [--seed N] [--method krr_nerf]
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

from nerf_nav.planning import astar  # noqa: E402
from nerf_nav.planning.clusters import best_cluster_iou, segment_terrain  # noqa: E402
from nerf_nav.planning.global_costmap import (GlobalCostmapConfig, GlobalCostmapUpdater,  # noqa: E402
                                              initial_costmap_from_top_down)

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the synthetic scenes are test support, not package code
from support.planning_synthetic import TEXTURE_LED_CLUSTERS, rock_field_scene  # noqa: E402


def footprint_samples(pose, ahead_m=20.0, half_width_m=20.0, fov_rad=math.radians(60), step_m=1.0):
    """Centres of 1 m local cells inside the camera wedge of a local costmap at pose (map)."""
    x, y, yaw = pose
    gx, gy = np.meshgrid(np.arange(0.5, ahead_m, step_m), np.arange(-half_width_m + 0.5, half_width_m, step_m))
    keep = (np.abs(np.arctan2(gy, gx)) <= fov_rad / 2) & (gx >= 2.0)
    gx, gy = gx[keep], gy[keep]
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([x + c * gx - s * gy, y + s * gx + c * gy], 1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "planning_global_update.png")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--method", default="krr_nerf")
    ap.add_argument("--lambda", dest="lam", type=float, default=GlobalCostmapConfig().lambda_)
    ap.add_argument("--merge", default=GlobalCostmapConfig().merge_policy)
    args = ap.parse_args()
    sc = rock_field_scene(np.random.default_rng(args.seed))
    labels = segment_terrain(sc.rgb, sc.height_m, sc.resolution_m, TEXTURE_LED_CLUSTERS, cell_texture=sc.cell_texture)
    iou = best_cluster_iou(labels, sc.rock_mask)
    prior = initial_costmap_from_top_down(sc.rgb, sc.resolution_m)
    h, w = prior.shape
    start = (40.0, h * sc.resolution_m / 2)
    goal = (w * sc.resolution_m - 40.0, h * sc.resolution_m / 2)
    cfg = astar.AStarConfig()
    old = astar.plan(prior, start, goal, cfg)
    # the rover drives the old plan until 12 m before the rock field and looks ahead
    on_field = sc.rock_mask[old.cells[:, 0], old.cells[:, 1]]
    k_edge = int(np.argmax(on_field)) if on_field.any() else len(old.cells) // 2
    dense_xy = prior.cell_centers_map()[old.cells[:, 0], old.cells[:, 1]]
    d_along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(dense_xy, axis=0).T))])
    k_pose = int(np.searchsorted(d_along, max(0.0, d_along[k_edge] - 12.0)))
    nxt = dense_xy[min(k_pose + 3, len(dense_xy) - 1)]
    pose = (*dense_xy[k_pose], math.atan2(nxt[1] - dense_xy[k_pose][1], nxt[0] - dense_xy[k_pose][0]))
    xy = footprint_samples(pose)
    costs = np.asarray(prior.with_data(sc.true_cost).sample(xy), dtype=np.float64)
    up = GlobalCostmapUpdater(GlobalCostmapConfig(method=args.method, lambda_=args.lam, merge_policy=args.merge), prior, labels, sc.features,
                              oracle_cost=sc.true_cost)
    res = up.update(xy, costs)
    new = astar.plan(res.costmap, pose[:2], goal, cfg)
    old_on_new = astar.path_cost(res.costmap, old.cells[k_pose:], cfg)
    replace = astar.should_replace_path(old_on_new, new.cost, 0.05)

    ext = [0, w * sc.resolution_m, 0, h * sc.resolution_m]
    vmax = float(np.percentile(res.costmap.data, 99.5))
    fig, axes = plt.subplots(2, 2, figsize=(15, 8.6))
    ax = axes[0, 0]
    ax.imshow(sc.rgb, origin="lower", extent=ext)
    ax.contour(sc.rock_mask, levels=[0.5], colors="orange", origin="lower", extent=ext, linewidths=1.2)
    ax.set_title("top-down render (synthetic) and the true rock field (orange)")
    ax = axes[0, 1]
    ax.imshow(labels, origin="lower", extent=ext, cmap="tab20", interpolation="nearest")
    ax.contour(sc.rock_mask, levels=[0.5], colors="k", origin="lower", extent=ext, linewidths=1.0)
    ax.set_title(f"clusters ({labels.max() + 1}; k-means on render + sub-cell texture); best IoU with the field = {iou:.2f}")
    ax = axes[1, 0]
    im = ax.imshow(prior.data, origin="lower", extent=ext, cmap="magma")
    fig.colorbar(im, ax=ax, shrink=0.8, label="cost [cost units]")
    ax.plot(old.path_xy[:, 0], old.path_xy[:, 1], color="cyan", lw=2, label=f"initial plan (cost {old.cost:.0f})")
    ax.set_title("prior C_global = 0.1 mean(RGB) (paper's basic strategy)")
    ax.legend(loc="lower left", fontsize=8)
    ax = axes[1, 1]
    im = ax.imshow(res.costmap.data, origin="lower", extent=ext, cmap="magma", vmin=0, vmax=vmax)
    fig.colorbar(im, ax=ax, shrink=0.8, label="cost [cost units]")
    ax.plot(old.path_xy[:, 0], old.path_xy[:, 1], color="cyan", lw=1.5, ls="--",
            label=f"initial plan (cost on updated map {old_on_new:.0f})")
    ax.plot(new.path_xy[:, 0], new.path_xy[:, 1], color="lime", lw=2,
            label=f"replanned (cost {new.cost:.0f}; replace={replace})")
    ax.scatter(xy[:, 0], xy[:, 1], s=1, color="white", alpha=0.5, label=f"one local costmap ({len(xy)} samples)")
    ax.plot(*pose[:2], "o", color="blue", ms=7, label="rover")
    ax.set_title(f"after one update ({args.method}, lambda {args.lam:g}, merge '{args.merge}'): "
                 f"touched clusters {list(res.touched_clusters)}")
    ax.legend(loc="lower left", fontsize=8)
    for a in axes.ravel():
        a.plot(*start, "s", color="white", mec="k", ms=7)
        a.plot(*goal, "*", color="gold", mec="k", ms=14)
        a.set_xlabel("map x [m]")
        a.set_ylabel("map y [m]")
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}; IoU {iou:.3f}; old plan {old.cost:.1f}, on updated map {old_on_new:.1f}; "
          f"new plan {new.cost:.1f}; replace {replace}")


if __name__ == "__main__":
    main()
