#!/usr/bin/env python3
"""The stereo costmap's rock classifier: fitted on training sites, scored on sites it never saw.

Protocol of bench_perception.py and bench_lethal_rule.py (field-edge poses at 5-14 m and their
open-ground twins, cells within 10 m). The classifier (nerf_nav.eval.rock_model) is fitted on the
TRAIN sites and its operating point chosen there (precision >= the target on every training site with
rock cells, the best worst-site recall). Then, per site, the lethal precision and recall against the
true rock mask and the false lethal marks per frame, for three rules side by side: the geometric step
rule alone, the perception profile's fused rule, and the rock classifier; and the classifier minus the
fused rule with 95 % bootstrap intervals over the poses (a field-edge pose and its twin resampled together). The REPORT sites, generated
with other terrain, field shapes and suns, are never used for the fit or the operating point.

It prints the fitted parameters as the stereo_costmap YAML lines to use them.

    python scripts/bench_rock_model.py [--poses N] [--out docs/results/rock_model.json]
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

from nerf_nav.eval.perception import lethal_differences, lethal_scores, render_frames, stereo_disparities
from nerf_nav.eval.report import LETHAL_PRECISION_TARGET, LETHAL_RECALL_TARGET
from nerf_nav.eval.rock_model import FEATURES, RockCells, choose_threshold, fit_logistic, rock_cells, rock_config
from nerf_nav.paths import REPO_ROOT, scenario_path
from nerf_nav.planning.stereo_costmap import StereoCostmapConfig
from nerf_nav.sim.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_lethal_rule import PROFILE_RULE  # noqa: E402
from bench_perception import generated, write_result  # noqa: E402

#: shipped sites and one generated medium site (not a site of the experiment specs)
TRAIN = (("shipped", "medium_rocks"), ("shipped", "small_rocks"), ("generated", (104, "medium")))
#: the experiment's held-out sites, the perception benches' third site, and a medium site with a high sun
REPORT = (("generated", (101, "small")), ("generated", (102, "medium")), ("generated", (103, "small")),
          ("generated", (105, "medium")))
L2 = 1e-2
#: bootstrap resamples of the paired intervals over poses
N_RESAMPLES = 2000


def _path(kind, what) -> Path:
    return scenario_path(f"{what}.yaml") if kind == "shipped" else generated(*what)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--poses", type=int, default=0, help="field-edge poses per site (and their twins); 0 = all")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "rock_model.json")
    args = ap.parse_args(argv)
    base = StereoCostmapConfig(w_contrast=6.0)  # the profile's contrast term (never lethal by itself)
    sites = {}
    for set_name, group in (("train", TRAIN), ("report", REPORT)):
        for kind, what in group:
            sc = load_scenario(_path(kind, what))
            t0 = time.perf_counter()
            frames = render_frames(sc, max_poses=args.poses or None)
            sites[sc.name] = {"set": set_name, "frames": frames, "disp": stereo_disparities(frames, base),
                              "seconds_render": time.perf_counter() - t0}
            print(f"rendered {sc.name} ({set_name}): {len(frames['field'])} field-edge poses", flush=True)
    cells = {name: rock_cells(s["frames"], base, s["disp"]) for name, s in sites.items()}
    train = [name for name, s in sites.items() if s["set"] == "train"]
    fit_cells = RockCells.concat([cells[n] for n in train])
    bias, weights = fit_logistic(fit_cells.X[fit_cells.decided], fit_cells.rock[fit_cells.decided], L2)
    op = choose_threshold([bias + cells[n].X @ weights for n in train], [cells[n] for n in train],
                          LETHAL_PRECISION_TARGET)
    model = rock_config(base, bias, weights, op["threshold"])
    rules = {"geometric": dataclasses.replace(base, contrast_lethal=0.0),
             "fused_profile": dataclasses.replace(base, contrast_lethal=PROFILE_RULE[0], fused_step_ratio=PROFILE_RULE[1]),
             "rock_model": model}
    result = {"features": list(FEATURES), "l2": L2, "targets": {"precision": LETHAL_PRECISION_TARGET,
                                                                "recall": LETHAL_RECALL_TARGET},
              "poses_per_site": args.poses or "all", "profile_rule": list(PROFILE_RULE),
              "operating_point": op, "n_train_cells": int(fit_cells.decided.sum()),
              "n_train_rock_cells": int(fit_cells.rock[fit_cells.decided].sum()),
              "n_train_cells_undecided": int((~fit_cells.decided).sum()),
              "parameters": {"rock_bias": model.rock_bias, "rock_w_step_ratio": model.rock_w_step_ratio,
                             "rock_w_contrast": model.rock_w_contrast,
                             "rock_w_contrast_pooled": model.rock_w_contrast_pooled,
                             "rock_window_cells": model.rock_window_cells},
              "sites": {}}
    print("| site | set | rule | precision | recall | false marks / field frame | false marks / open frame |")
    print("|---|---|---|---|---|---|---|")
    for name, s in sites.items():
        t0 = time.perf_counter()
        scores = {rule: lethal_scores(s["frames"], cfg, s["disp"], per_frame=True) for rule, cfg in rules.items()}
        result["sites"][name] = {"set": s["set"], "n_field_poses": len(s["frames"]["field"]), "rules": scores,
                                 "rock_model_minus_fused": lethal_differences(scores["fused_profile"],
                                                                              scores["rock_model"], N_RESAMPLES),
                                 "seconds": s["seconds_render"] + time.perf_counter() - t0}
        for rule, v in scores.items():
            print(f"| {name} | {s['set']} | {rule} | {v['precision']:.2f} | {v['recall']:.2f} | "
                  f"{v['false_marks_per_field_frame']:.2f} | {v['false_marks_per_open_frame']:.2f} |", flush=True)
    print("stereo_costmap parameters (config/stereo_costmap.yaml):")
    print("    rock_model: true")
    for k, v in result["parameters"].items():
        print(f"    {k}: {v:.6g}" if isinstance(v, float) else f"    {k}: {v}")
    write_result(args.out, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
