#!/usr/bin/env python3
"""Field separation of the stereo local costmap at equal range, on the simulator.

For each site, the rover faces every rock-field edge from 5-14 m, and the same poses
are repeated over open ground (nerf_nav.eval.perception says how). Printed per range
band: the AUC of the full local cost, of its geometric part alone and of the
image-contrast layer alone (field cells vs open-ground cells; 0.5 = chance), and the
lethal-cell precision/recall against the true rock mask within 10 m. The local cost is
also measured with the contrast term pooled over k x k cells (`contrast_window_cells`,
`--windows`). Every AUC comes
with a 95 % bootstrap interval over the poses (a field pose and its open-ground twin
resampled together), which says how much the figure depends on the poses drawn. The `tune`
sites are the shipped ones the stereo parameters were chosen on; the `report` sites
are generated (scripts/make_scenario.py) with other terrain, field shapes and sun.

    python scripts/bench_perception.py [--poses N] [--out docs/results/perception.json]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
import time
from pathlib import Path

from nerf_nav.eval.perception import measure, render_frames, stereo_disparities
from nerf_nav.eval.report import auc_with_interval
from nerf_nav.paths import REPO_ROOT, scenario_path
from nerf_nav.planning.stereo_costmap import StereoCostmapConfig
from nerf_nav.sim.scenario import load_scenario

TUNE = ("small_rocks", "medium_rocks")
REPORT = ((101, "small"), (102, "medium"), (103, "small"))


def generated(seed: int, rocks: str) -> Path:
    out = REPO_ROOT / "data" / "scenarios" / f"generated_{seed}_{rocks}.yaml"
    if not out.exists():
        subprocess.run([sys.executable, str(REPO_ROOT / "scripts" / "make_scenario.py"), "--seed", str(seed),
                        "--rocks", rocks, "--out", str(out)], check=True)
    return out


def write_result(out: Path, result: dict) -> None:
    """The bench's JSON result file (NaN kept as JSON NaN, numpy scalars as floats)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1, default=float) + "\n")
    print(f"wrote {out}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--poses", type=int, default=0,
                    help="field-edge poses per site, spread over all of them (and as many open-ground twins); 0 = all")
    ap.add_argument("--windows", type=int, nargs="*", default=[3, 5],
                    help="contrast_window_cells values also measured (the local cost with the contrast pooled)")
    ap.add_argument("--resamples", type=int, default=2000, help="bootstrap resamples of each AUC interval (0: none)")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "perception.json")
    args = ap.parse_args(argv)
    sites = [("tune", scenario_path(f"{n}.yaml")) for n in TUNE] + [("report", generated(s, r)) for s, r in REPORT]
    # the contrast layer as measured (its cost term is off in the shipped defaults) and the fusion rule
    cfg = StereoCostmapConfig(w_contrast=6.0)
    fused = StereoCostmapConfig(w_contrast=6.0, contrast_lethal=0.15, fused_step_ratio=0.3)
    result = {"stereo_config": {k: getattr(cfg, k) for k in ("w_contrast", "contrast_floor", "contrast_full",
                                                              "contrast_max_depth_m", "max_depth_m")},
              "fused_config": {k: getattr(fused, k) for k in ("contrast_lethal", "fused_step_ratio")},
              "pooled_windows": args.windows, "poses_per_site": args.poses or "all",
              "bootstrap_resamples": args.resamples, "sites": {}}
    pooled_cols = "".join(f" AUC cost, contrast {k}x{k} |" for k in args.windows)
    print(f"| site | set | sun az/el [deg] | band [m] | n field / open | AUC cost | AUC geometric | AUC contrast |{pooled_cols}")
    print("|---|---|---|---|---|---|---|---|" + "---|" * len(args.windows))
    for set_name, path in sites:
        sc = load_scenario(path)
        t0 = time.perf_counter()
        frames = render_frames(sc, max_poses=args.poses or None)
        disp = stereo_disparities(frames, cfg)  # SGBM once per frame: the configs below differ only after it
        r = measure(frames, cfg, n_resamples=args.resamples, disparities=disp)
        f = measure(frames, fused, n_resamples=0, channels=("cost",), disparities=disp)
        r["fused_lethal_precision_10m"], r["fused_lethal_recall_10m"] = f["lethal_precision_10m"], f["lethal_recall_10m"]
        for k in args.windows:
            pooled = measure(frames, dataclasses.replace(cfg, contrast_window_cells=k), n_resamples=args.resamples,
                             channels=("cost",), disparities=disp)
            r[f"open_cost_quantiles_pool{k}"] = pooled["open_cost_quantiles"]
            for band, b in pooled["bands"].items():
                r["bands"][band][f"auc_cost_pool{k}"] = b["auc_cost"]
                r["bands"][band][f"auc_cost_pool{k}_ci95"] = b.get("auc_cost_ci95")
        r.update(set=set_name, sun_azimuth_deg=sc.sun.azimuth_deg, sun_elevation_deg=sc.sun.elevation_deg,
                 seconds=time.perf_counter() - t0)
        result["sites"][sc.name] = r
        for band, b in r["bands"].items():
            print(f"| {sc.name} | {set_name} | {sc.sun.azimuth_deg:.0f}/{sc.sun.elevation_deg:.0f} | {band} | "
                  f"{b['n_field']} / {b['n_open']} | {auc_with_interval(b, 'cost')} | {b['auc_geometric']:.2f} | "
                  f"{b['auc_contrast']:.2f} |" + "".join(f" {b[f'auc_cost_pool{k}']:.2f} |" for k in args.windows))
        print(f"|  | lethal within 10 m: precision {r['lethal_precision_10m']:.2f}, recall "
              f"{r['lethal_recall_10m']:.2f}; fused {r['fused_lethal_precision_10m']:.2f} / "
              f"{r['fused_lethal_recall_10m']:.2f} ({r['n_rock_cells_10m']} rock cells) | | | | | | |", flush=True)
    write_result(args.out, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
