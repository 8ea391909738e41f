#!/usr/bin/env python3
"""Does stereo's density of lethal marks at a rock field's edge tell a medium-rock field from a small one?

The global map's field-evidence floor prices a window by the share of lethal marks among its
observed cells. A floor high enough to turn A* round a medium-rock field (which stops the rover)
must stay low on a small-rock field (which it can cross), so the share has to separate the two
kinds of field before such a floor is worth a closed-loop run. On the single-frame protocol of
bench_perception.py (the rover facing each field edge from 5-14 m, and the same poses over open
ground), with the perception profile's stereo (contrast term 6, fused lethal rule 0.15 / 0.3), it
prints per site the per-frame lethal share of the field cells within 10 m and the largest 7 x 7 m
window share on a field cell, and the 0.9 quantile of the field cells' step ratio (step over the
lethal step: how tall the seen rocks are, whatever the lethal rule; nerf_nav.eval.perception.mark_shares),
as quantiles over the frames,
and the AUCs: field frames against open-ground frames of the same site, and the medium-rock sites'
field frames against the small-rock sites' (tune sites against each other, report sites against
each other).

    python scripts/bench_field_marks.py [--poses N] [--out docs/results/field_marks.json]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from nerf_nav.eval.perception import auc, mark_shares, render_frames, stereo_disparities
from nerf_nav.paths import REPO_ROOT, scenario_path
from nerf_nav.planning.stereo_costmap import StereoCostmapConfig
from nerf_nav.sim.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_perception import REPORT, TUNE, generated, write_result  # noqa: E402  (the same sites and poses)

QUANTILES = (0.1, 0.25, 0.5, 0.75, 0.9)
#: the floor's window half-width and evidence (perception_field_evidence_params.yaml), stereo's 10 m range
RADIUS_M, MIN_OBSERVED, MAX_RANGE_M = 3.0, 10, 10.0


def quantiles(v) -> list:
    v = np.asarray(v, float)
    v = v[np.isfinite(v)]
    return np.quantile(v, QUANTILES).round(3).tolist() if v.size else []


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--poses", type=int, default=0, help="field-edge poses per site (and their twins); 0 = all")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "field_marks.json")
    args = ap.parse_args(argv)
    cfg = StereoCostmapConfig(w_contrast=6.0, contrast_lethal=0.15, fused_step_ratio=0.3)
    result = {"stereo_config": {"w_contrast": cfg.w_contrast, "contrast_lethal": cfg.contrast_lethal,
                                "fused_step_ratio": cfg.fused_step_ratio},
              "window_m": int(2 * RADIUS_M + 1), "min_observed": MIN_OBSERVED, "max_range_m": MAX_RANGE_M,
              "quantiles": list(QUANTILES),
              "poses_per_site": args.poses or "all", "sites": {}}
    sites = [("tune", scenario_path(f"{n}.yaml")) for n in TUNE] + [("report", generated(s, r)) for s, r in REPORT]
    print("| site | set | rocks | field frames | frame share, field: q10 / q50 / q90 | open | "
          "window share, field: q10 / q50 / q90 | open | step ratio q90, field: q10 / q50 / q90 | open | "
          "AUC field vs open (frame, window, step) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for set_name, path in sites:
        sc = load_scenario(path)
        rocks = "medium" if "medium" in sc.name else "small"
        t0 = time.perf_counter()
        frames = render_frames(sc, max_poses=args.poses or None)
        s = mark_shares(frames, cfg, stereo_disparities(frames, cfg), radius_m=RADIUS_M, min_observed=MIN_OBSERVED,
                        max_range_m=MAX_RANGE_M)
        r = result["sites"][sc.name] = {
            "set": set_name, "rocks": rocks, "n_field_poses": len(frames["field"]), **s,
            **{f"{k}_quantiles_{kind}": quantiles(s[kind][k]) for k in ("frame", "window", "step_q90") for kind in ("field", "open")},
            **{f"auc_{k}_field_vs_open": auc(s["field"][k], s["open"][k]) for k in ("frame", "window", "step_q90")},
            "seconds": time.perf_counter() - t0}

        def q(k, kind):
            v = r[f"{k}_quantiles_{kind}"]
            return f"{v[0]:.2f} / {v[2]:.2f} / {v[4]:.2f}" if v else "-"
        print(f"| {sc.name} | {set_name} | {rocks} | {r['n_field_poses']} | {q('frame', 'field')} | "
              f"{q('frame', 'open')} | {q('window', 'field')} | {q('window', 'open')} | {q('step_q90', 'field')} | "
              f"{q('step_q90', 'open')} | {r['auc_frame_field_vs_open']:.2f}, {r['auc_window_field_vs_open']:.2f}, "
              f"{r['auc_step_q90_field_vs_open']:.2f} |", flush=True)
    result["medium_vs_small"] = {}
    for set_name in ("tune", "report"):
        by = {rocks: [v for v in result["sites"].values() if v["set"] == set_name and v["rocks"] == rocks]
              for rocks in ("medium", "small")}
        if not by["medium"] or not by["small"]:
            continue
        m = result["medium_vs_small"][set_name] = {
            k: auc(np.concatenate([v["field"][k] for v in by["medium"]]),
                   np.concatenate([v["field"][k] for v in by["small"]])) for k in ("frame", "window", "step_q90")}
        print(f"{set_name} sites, AUC medium-rock field frames vs small-rock field frames: "
              f"frame share {m['frame']:.2f}, window share {m['window']:.2f}, step ratio q90 {m['step_q90']:.2f}")
    write_result(args.out, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
