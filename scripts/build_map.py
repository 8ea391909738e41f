#!/usr/bin/env python3
"""Build the NeRF map of a scenario in one command (docs/method.md section 2).

    scripts/build_map.py --scenario ros_ws/src/nerf_nav/config/scenarios/small_rocks.yaml \
        [--out data/maps/small_rocks.nerfmap] [--preset tiny|default] [--poses known|sfm] [--seed N]

Deterministic: training is step-based, seeded (`--seed`, the map instance: several
maps of one site differ only in it) and runs on a fixed thread count (`--threads`,
default the preset's 2), so the same command on the same machine writes the same
map hash under any load. `--time-budget` is the explicit, non-reproducible option.

Steps: aerial capture from the simulator (nerf_nav.sim.aerial) -> (optional pycolmap
SfM poses) -> training -> evaluation on the held-out views -> map file, metrics JSON
(`<map>.metrics.json`) and a held-out comparison PNG (`<map>_heldout.png`) next to the
map; prints a table. `--publish` also writes docs/results/nerf_metrics.json and
docs/images/nerf_heldout.png. Run long builds with `nice`.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import shutil
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: The preset's model settings a flag overrides: (ModelConfig field, type, help); flag = --field-with-dashes
MODEL_FLAGS = (
    ("height_cell_m", float, "override the finest elevation cell [m]"),
    ("max_height_params", int, "override the elevation grid's parameter budget"),
    ("detail_fraction", float, "a detail patch of finer grid levels over the region's central part, half extents "
                               "this fraction of the region's (default 0: none)"),
    ("detail_color_cell_m", float, "colour cell of the detail patch [m]"),
    ("detail_height_cell_m", float, "elevation cell of the detail patch [m]"),
)

#: Capture settings per preset: images, width, height [px].
CAPTURE = {"tiny": (80, 160, 120), "default": (200, 320, 240)}
#: Targets of the map build (required, aim).
TARGETS = {"psnr_db": (28.0, 30.0), "ssim": (0.85, 0.90), "model_mb": (32.0, 16.0), "train_min": (15.0, 10.0)}


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", required=True, help="scenario YAML (ros_ws/src/nerf_nav/config/scenarios/<name>.yaml)")
    p.add_argument("--out", default=None, help="map file (default data/maps/<name>.nerfmap)")
    p.add_argument("--preset", default="default", choices=["tiny", "default"], help="training preset")
    p.add_argument("--poses", default="known", choices=["known", "sfm"], help="capture poses or pycolmap SfM")
    p.add_argument("--seed", type=int, default=None, help="training seed: the map instance (default: the preset's 0)")
    p.add_argument("--scenario-seed", type=int, default=None, help="scenario seed override (another terrain)")
    p.add_argument("--capture-dir", default=None, help="capture directory (default data/captures/<name>_<preset>)")
    p.add_argument("--recapture", action="store_true", help="re-render the capture even if it exists")
    p.add_argument("--n-images", type=int, default=None, help="aerial images (preset default)")
    p.add_argument("--altitudes", type=float, nargs="+", default=None,
                   help="capture ring altitudes [m] (default: nerf_nav.sim.aerial.DEFAULT_ALTITUDES_M)")
    p.add_argument("--capture-pattern", default="rings", choices=["rings", "grid"],
                   help="'rings' (concentric, the paper's) or 'grid' (look points over the whole region; "
                        "nerf_nav.sim.aerial.aerial_poses)")
    p.add_argument("--width", type=int, default=None, help="image width [px] (preset default)")
    p.add_argument("--height", type=int, default=None, help="image height [px] (preset default)")
    p.add_argument("--steps", type=int, default=None, help="override the preset's training steps")
    for field, kind, text in MODEL_FLAGS:
        p.add_argument(f"--{field.replace('_', '-')}", type=kind, default=None, help=f"{text} (ModelConfig.{field})")
    p.add_argument("--point-prior-weight", type=float, default=None,
                   help="weight of the elevation prior from points triangulated from the training views "
                        "(TrainConfig.point_prior_weight; default 0: colour only)")
    p.add_argument("--points-image-size", type=int, nargs=2, default=None, metavar=("W", "H"),
                   help="triangulate the prior's points from a capture of the same poses at this image size "
                        "(rendered or reused under <capture-dir>_points_<W>x<H>; needs --point-prior-weight)")
    p.add_argument("--time-budget", type=float, default=None,
                   help="stop training after this wall time [s]: the map then depends on the machine's speed")
    p.add_argument("--threads", type=int, default=None,
                   help="torch threads while training (default: the preset's 2; another count gives another map)")
    p.add_argument("--no-resume", action="store_true", help="ignore an existing training checkpoint")
    p.add_argument("--publish", action="store_true", help="also write docs/results/nerf_metrics.json + docs/images/nerf_heldout.png")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p.parse_args(argv)


def capture(scenario_path: Path, seed: int | None, out_dir: Path, n_images: int, width: int, height: int,
            recapture: bool, altitudes_m: list[float] | None = None, pattern: str = "rings") -> float:
    """Render the aerial capture with the simulator unless a matching one exists; returns seconds."""
    from nerf_nav.sim.aerial import DEFAULT_ALTITUDES_M, capture_aerial

    altitudes_m = sorted({float(a) for a in (altitudes_m or DEFAULT_ALTITUDES_M)})
    meta_path = out_dir / "transforms.json"
    if meta_path.is_file() and not recapture:
        meta = json.loads(meta_path.read_text())
        same_seed = seed is None or meta.get("seed") == seed
        rings = sorted({float(f["altitude_m"]) for f in meta.get("frames", []) if "altitude_m" in f})
        if (len(meta.get("frames", [])) == n_images and (meta.get("w"), meta.get("h")) == (width, height) and same_seed
                and rings == altitudes_m and meta.get("pattern", "rings") == pattern):
            logging.info("reusing capture %s", out_dir)
            return 0.0
    from nerf_nav.sim.scenario import load_scenario
    from nerf_nav.sim.world import World

    t0 = time.perf_counter()
    if out_dir.exists():
        shutil.rmtree(out_dir)
    world = World.from_scenario(load_scenario(scenario_path, seed=seed))
    capture_aerial(world, out_dir, n_images=n_images, width=width, height=height, altitudes_m=altitudes_m,
                   pattern=pattern)
    return time.perf_counter() - t0


def by_altitude(capture_dir: Path, per_view: list[dict]) -> dict[str, dict[str, float]]:
    """Mean held-out metrics per capture ring altitude (frames carry `altitude_m`)."""
    frames = json.loads((capture_dir / "transforms.json").read_text())["frames"]
    groups: dict[str, list[dict]] = {}
    for row in per_view:
        alt = frames[row["frame"]].get("altitude_m")
        if alt is not None:
            groups.setdefault(f"{float(alt):g}", []).append(row)
    out = {}
    for alt, rows in sorted(groups.items(), key=lambda kv: float(kv[0])):
        out[alt] = {"n_views": len(rows)}
        for key in ("psnr_db", "ssim", "depth_mae_m"):
            vals = [r[key] for r in rows if key in r]
            if vals:
                out[alt][key] = float(sum(vals) / len(vals))
    return out


def status(value: float, required: float, aim: float, higher_better: bool = True) -> str:
    ok = value >= required if higher_better else value <= required
    great = value >= aim if higher_better else value <= aim
    return "aim met" if great else ("met" if ok else "MISSED")


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    import torch

    from nerf_nav.nerf.capture import load_capture
    from nerf_nav.nerf.evaluate import comparison_figure, cpu_name, evaluate_map, json_ready
    from nerf_nav.nerf.map import NerfMap
    from nerf_nav.nerf.train import preset, train_nerf

    measured_build = (args.altitudes is not None or args.capture_pattern != "rings" or args.height_cell_m is not None
                      or args.max_height_params is not None or args.point_prior_weight is not None)
    if measured_build and (args.out is None or args.capture_dir is None):
        print("build_map.py: --altitudes, --capture-pattern, --height-cell-m, --max-height-params and "
              "--point-prior-weight build another "
              "map than the default: give --out and --capture-dir too, so that the default map and capture "
              "(which the experiments use) are not overwritten", file=sys.stderr)
        return 2
    if args.points_image_size is not None and (not args.point_prior_weight or args.poses == "sfm"):
        print("build_map.py: --points-image-size needs --point-prior-weight > 0 and --poses known "
              "(the points capture is flown at the capture's poses)", file=sys.stderr)
        return 2
    scenario_path = Path(args.scenario)
    name = scenario_path.stem
    out = Path(args.out) if args.out else REPO / "data" / "maps" / f"{name}.nerfmap"
    n_img, w, h = CAPTURE[args.preset]
    n_img, w, h = args.n_images or n_img, args.width or w, args.height or h
    cap_dir = Path(args.capture_dir) if args.capture_dir else REPO / "data" / "captures" / f"{name}_{args.preset}"
    capture_s = capture(scenario_path, args.scenario_seed, cap_dir, n_img, w, h, args.recapture, args.altitudes,
                        args.capture_pattern)

    points_dir = None
    if args.points_image_size is not None:
        pw, ph = args.points_image_size
        points_dir = cap_dir.parent / f"{cap_dir.name}_points_{pw}x{ph}"
        capture_s += capture(scenario_path, args.scenario_seed, points_dir, n_img, pw, ph, args.recapture,
                             args.altitudes, args.capture_pattern)

    sfm_stats = None
    train_dir = cap_dir
    if args.poses == "sfm":
        from nerf_nav.nerf.sfm import estimate_poses

        train_dir = cap_dir.parent / f"{cap_dir.name}_sfm"
        sfm_stats = estimate_poses(cap_dir, train_dir)

    overrides = {}
    if args.seed is not None:
        overrides["seed"] = args.seed
    if args.steps:
        overrides["n_steps"] = args.steps
    if args.time_budget:
        overrides["time_budget_s"] = args.time_budget
    if args.threads is not None:
        overrides["threads"] = args.threads
    if args.point_prior_weight is not None:
        overrides["point_prior_weight"] = args.point_prior_weight
    model = {f: getattr(args, f) for f, _, _ in MODEL_FLAGS if getattr(args, f) is not None}
    if model:
        overrides["model"] = dataclasses.replace(preset(args.preset).model, **model)
    cfg = preset(args.preset, **overrides)
    train_metrics = train_nerf(train_dir, cfg, out, resume=not args.no_resume, progress=not args.quiet,
                               points_capture_dir=points_dir)

    nmap = NerfMap.load(out)
    cap = load_capture(train_dir)
    t0 = time.perf_counter()
    ev = evaluate_map(nmap, cap, split="test")
    eval_s = time.perf_counter() - t0
    a = nmap.aabb
    t0 = time.perf_counter()
    phi = nmap.feature_raster(a[0, 0], a[0, 1], a[1, 0], a[1, 1], 1.0)
    features_s = time.perf_counter() - t0

    metrics = {
        "scenario": name,
        "preset": args.preset,
        "poses": args.poses,
        "psnr_db": ev["psnr_db"],
        "ssim": ev["ssim"],
        "lpips": ev["lpips"],
        "depth_mae_m": ev.get("depth_mae_m"),
        "depth_median_ae_m": ev.get("depth_median_ae_m"),
        "depth_rel_mae": ev.get("depth_rel_mae"),
        "depth_mae_all_pixels_m": ev.get("depth_mae_all_pixels_m"),
        "model_bytes": out.stat().st_size,
        "train_s": train_metrics["train_s"],
        "train_steps": train_metrics["steps"],
        "cpu": cpu_name(),
        "device": train_metrics["device"],
        "torch": torch.__version__,
        "n_train_views": train_metrics["n_train_views"],
        "n_test_views": ev["n_views"],
        "image_size": [w, h],
        "capture_s": capture_s,
        "eval_s": eval_s,
        "features_region_1m_s": features_s,
        "features_region_cells": int(phi.shape[0] * phi.shape[1]),
        "feature_config": dataclasses.asdict(nmap.feature_config),
        "map_hash": nmap.map_hash,
        "train_seed": cfg.seed,
        "build": nmap.metadata.get("build"),
        "capture_hash": nmap.metadata.get("capture_hash"),
        "outer_margin_m": train_metrics.get("outer_margin_m"),
        "n_params": train_metrics["n_params"],
        "finest_color_cell_m": nmap.model.finest_color_cell_m,
        "finest_height_cell_m": nmap.model.finest_height_cell_m,
        "per_view": ev["per_view"],
    }
    metrics["by_altitude"] = by_altitude(train_dir, ev["per_view"])
    metrics["capture_pattern"] = args.capture_pattern
    metrics["capture_altitudes_m"] = sorted({float(f["altitude_m"]) for f in json.loads(
        (cap_dir / "transforms.json").read_text())["frames"] if "altitude_m" in f})
    if sfm_stats is not None:
        metrics["sfm"] = sfm_stats
    if train_metrics.get("points") is not None:
        metrics["points"] = dict(train_metrics["points"],
                                 image_size=list(args.points_image_size) if points_dir is not None else [w, h])
    stem = out.with_suffix("")
    metrics_path = Path(f"{stem}.metrics.json")
    png_path = Path(f"{stem}_heldout.png")
    metrics_path.write_text(json.dumps(json_ready(metrics), indent=1))
    title = (f"{name} ({args.preset}, {args.poses} poses): held-out PSNR {metrics['psnr_db']:.2f} dB, "
             f"SSIM {metrics['ssim']:.3f}, depth MAE {metrics['depth_mae_m'] or float('nan'):.2f} m")
    comparison_figure(cap, ev["renders"], png_path, n_views=3, title=title)
    if args.publish:
        (REPO / "docs" / "results").mkdir(parents=True, exist_ok=True)
        (REPO / "docs" / "images").mkdir(parents=True, exist_ok=True)
        shutil.copyfile(metrics_path, REPO / "docs" / "results" / "nerf_metrics.json")
        shutil.copyfile(png_path, REPO / "docs" / "images" / "nerf_heldout.png")

    rows = [
        ("held-out PSNR [dB]", f"{metrics['psnr_db']:.2f}", ">= 28 (aim 30)", status(metrics["psnr_db"], *TARGETS["psnr_db"])),
        ("held-out SSIM", f"{metrics['ssim']:.3f}", ">= 0.85 (aim 0.90)", status(metrics["ssim"], *TARGETS["ssim"])),
        ("LPIPS", "n/a", "", "not computable offline"),
        ("depth MAE in map [m]", f"{metrics['depth_mae_m'] or float('nan'):.3f}", "", ""),
        ("depth median AE [m]", f"{metrics['depth_median_ae_m'] or float('nan'):.3f}", "", ""),
        ("map file [MB]", f"{metrics['model_bytes'] / 1e6:.1f}", "<= 32 (aim 16)",
         status(metrics["model_bytes"] / 1e6, *TARGETS["model_mb"], higher_better=False)),
        ("training [min]", f"{metrics['train_s'] / 60:.1f}", "<= 15 (aim 10)",
         status(metrics["train_s"] / 60, *TARGETS["train_min"], higher_better=False)),
        ("features, 1 m cells [s]", f"{features_s:.1f}", f"{metrics['features_region_cells']} cells", ""),
    ]
    if sfm_stats is not None:
        rows.append(("SfM registered", f"{sfm_stats['registered']}/{sfm_stats['n_images']}", "", ""))
        rows.append(("SfM centre RMSE [m]", f"{sfm_stats['center_rmse_m']:.3f}", "after similarity", ""))
        rows.append(("SfM time [s]", f"{sfm_stats['total_s']:.0f}", "", ""))
    if train_metrics.get("points") is not None:
        pts = train_metrics["points"]
        rows.append(("prior points", f"{pts['n_points']}", f"{pts['n_pairs']} view pairs", ""))
        rows.append(("prior |h - z| median [m]", f"{pts['median_abs_residual_m']:.3f}",
                     f"{pts['within_2_sigma']:.0%} within 2 sigma", ""))
    width = max(len(r[0]) for r in rows)
    print(f"\nNeRF map {out} ({metrics['cpu']})")
    for r in rows:
        print(f"  {r[0]:<{width}}  {r[1]:>10}  {r[2]:<20} {r[3]}")
    print(f"metrics: {metrics_path}\nfigure:  {png_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
