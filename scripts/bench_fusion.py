#!/usr/bin/env python3
"""Does fusing frames help the local costmap tell a rock field from regolith at range?

The rover drives straight at every rock-field edge, one frame every 3 m from 14 m to
5 m, and the same approach is repeated over open ground (nerf_nav.eval.perception says
how). After each frame but the first, the cells of the map it has built are scored by
their range from the rover: the memoryless local costmap ('single'), every cell's
newest view ('newest', what the global map keeps by default) and the running mean of
its non-lethal views ('mean', `observation_fusion: mean`). Printed per range band:
the AUC of the local cost (contrast term on, as the perception profile runs it) and
of the contrast layer alone, field cells vs open-ground cells (0.5 = chance), and the
gain of 'mean' over 'single' with a paired bootstrap interval over the approaches.

    python scripts/bench_fusion.py [--sequences N] [--out docs/results/perception_fusion.json]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from nerf_nav.eval.perception import FUSION_POLICIES, measure_fusion, render_sequences
from nerf_nav.paths import REPO_ROOT, scenario_path
from nerf_nav.planning.stereo_costmap import StereoCostmapConfig
from nerf_nav.sim.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_perception import REPORT, TUNE, generated, write_result  # noqa: E402  (the same sites as the single-frame bench)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sequences", type=int, default=0,
                    help="approaches per site, spread over all of them (and as many open-ground twins); 0 = all")
    ap.add_argument("--max-count", type=int, default=4, help="observation_fusion_max_count of the 'mean' policy")
    ap.add_argument("--sites", nargs="+", help="only these site names (default: every tune and report site)")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "perception_fusion.json")
    args = ap.parse_args(argv)
    sites = [("tune", scenario_path(f"{n}.yaml")) for n in TUNE] + [("report", generated(s, r)) for s, r in REPORT]
    cfg = StereoCostmapConfig(w_contrast=6.0)
    result = {"stereo_config": {"w_contrast": cfg.w_contrast}, "sequences_per_site": args.sequences or "all",
              "max_count": args.max_count, "sites": {}}
    print("| site | set | band [m] | " + " | ".join(f"AUC cost {p}" for p in FUSION_POLICIES) + " | "
          + " | ".join(f"AUC contrast {p}" for p in FUSION_POLICIES) + " | cost: mean - single [95 % CI] |")
    print("|---|---|---|" + "---|" * (2 * len(FUSION_POLICIES) + 1))
    for set_name, path in sites:
        sc = load_scenario(path)
        if args.sites and sc.name not in args.sites:
            continue
        t0 = time.perf_counter()
        frames = render_sequences(sc, max_sequences=args.sequences or None)
        reg = sc.region
        r = measure_fusion(frames, (reg.x_min, reg.x_max, reg.y_min, reg.y_max), cfg, args.max_count)
        r.update(set=set_name, sun_azimuth_deg=sc.sun.azimuth_deg, sun_elevation_deg=sc.sun.elevation_deg,
                 seconds=time.perf_counter() - t0)
        result["sites"][sc.name] = r
        for band, b in r["bands"].items():
            g = b["mean_minus_single"]["cost"]
            print(f"| {sc.name} | {set_name} | {band} | "
                  + " | ".join(f"{b[p]['auc_cost']:.2f}" for p in FUSION_POLICIES) + " | "
                  + " | ".join(f"{b[p]['auc_contrast']:.2f}" for p in FUSION_POLICIES)
                  + f" | {g['value']:+.3f} [{g['ci95'][0]:+.3f}, {g['ci95'][1]:+.3f}] |", flush=True)
    write_result(args.out, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
