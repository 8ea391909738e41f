#!/usr/bin/env python3
"""The fused lethal rule's trade-off, on the single-frame protocol of bench_perception.py.

Stereo marks a cell lethal when its step reaches the lethal step, or (the fused rule) when
its grey-level contrast is >= contrast_lethal and its step >= fused_step_ratio x the
lethal step. For a grid of (contrast_lethal, fused_step_ratio) it prints, per site, the
lethal precision and recall against the true rock mask within 10 m and the false lethal
marks per frame (cells with no rock taller than the clearance: walls the arcs will not
cross), on the field-edge frames and on their open-ground twins.

The rule is chosen on the tune sites only, by a rule fixed before the report sites are
seen: of the rules that meet precision >= 0.6 and recall >= 0.6 on medium_rocks, the one
with the fewest false marks per field-edge frame over both tune sites; the report sites
(generated, other suns) then say whether the choice carries over.

    python scripts/bench_lethal_rule.py [--poses N] [--out docs/results/lethal_rule.json]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from nerf_nav.eval.perception import choose_lethal_rule, lethal_rule_scores, render_frames, stereo_disparities
from nerf_nav.eval.report import LETHAL_PRECISION_TARGET, LETHAL_RECALL_TARGET
from nerf_nav.paths import REPO_ROOT, scenario_path
from nerf_nav.planning.stereo_costmap import StereoCostmapConfig
from nerf_nav.sim.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_perception import REPORT, TUNE, generated, write_result  # noqa: E402  (the same sites and poses)

#: the rule of the perception profile (config/experiments/perception_params.yaml)
PROFILE_RULE = (0.15, 0.3)
CONTRAST_LETHAL = (0.15, 0.2, 0.25, 0.3)
STEP_RATIO = (0.3, 0.4, 0.5, 0.6, 0.8)
#: the tune site whose rock cells set the precision / recall constraint
TUNE_ROCK_SITE = "medium_rocks"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--poses", type=int, default=0, help="field-edge poses per site (and their twins); 0 = all")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "lethal_rule.json")
    args = ap.parse_args(argv)
    rules = [(0.0, 0.3)] + [(c, r) for c in CONTRAST_LETHAL for r in STEP_RATIO]
    cfg = StereoCostmapConfig(w_contrast=6.0)  # the profile's contrast term; the rule is what varies
    result = {"stereo_config": {"w_contrast": cfg.w_contrast}, "profile_rule": list(PROFILE_RULE),
              "targets": {"precision": LETHAL_PRECISION_TARGET, "recall": LETHAL_RECALL_TARGET},
              "tune_rock_site": TUNE_ROCK_SITE, "poses_per_site": args.poses or "all", "sites": {}}
    sites = [("tune", scenario_path(f"{n}.yaml")) for n in TUNE] + [("report", generated(s, r)) for s, r in REPORT]
    print("| site | set | contrast_lethal | fused_step_ratio | precision | recall | false marks / field frame | "
          "false marks / open frame |")
    print("|---|---|---|---|---|---|---|---|")
    for set_name, path in sites:
        sc = load_scenario(path)
        t0 = time.perf_counter()
        frames = render_frames(sc, max_poses=args.poses or None)
        scores = lethal_rule_scores(frames, cfg, stereo_disparities(frames, cfg), rules)
        result["sites"][sc.name] = {"set": set_name, "n_field_poses": len(frames["field"]), "rules": scores,
                                    "seconds": time.perf_counter() - t0}
        for s in scores:
            print(f"| {sc.name} | {set_name} | {s['contrast_lethal']:g} | {s['fused_step_ratio']:g} | "
                  f"{s['precision']:.2f} | {s['recall']:.2f} | {s['false_marks_per_field_frame']:.2f} | "
                  f"{s['false_marks_per_open_frame']:.2f} |", flush=True)
    tune = [name for name, r in result["sites"].items() if r["set"] == "tune"]
    combined = []
    for k, s in enumerate(result["sites"][TUNE_ROCK_SITE]["rules"]):
        false = [result["sites"][name]["rules"][k]["false_marks_per_field_frame"] for name in tune]
        combined.append({**s, "false_marks_per_field_frame": sum(false) / len(false)})
    chosen = choose_lethal_rule(combined, LETHAL_PRECISION_TARGET, LETHAL_RECALL_TARGET)
    result["chosen_rule"] = [chosen["contrast_lethal"], chosen["fused_step_ratio"]]
    print(f"chosen on the tune sites: contrast_lethal {chosen['contrast_lethal']:g}, fused_step_ratio "
          f"{chosen['fused_step_ratio']:g}")
    write_result(args.out, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
