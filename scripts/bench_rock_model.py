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

    python scripts/bench_rock_model.py [--poses N] [--cache DIR] [--out docs/results/rock_model.json]

Each site is scored under its own sun (StereoCostmapConfig.sun_elevation_deg, which the launcher sets
from the mission), the classifier's one input that is the same for every cell of a mission.
"""
from __future__ import annotations

import argparse
import dataclasses
import hashlib
import pickle
import sys
import time
from pathlib import Path

import numpy as np

import nerf_nav.eval.perception as perception_mod
import nerf_nav.sim as sim_pkg
from nerf_nav.eval.perception import lethal_differences, lethal_scores, render_frames, stereo_disparities
from nerf_nav.eval.report import LETHAL_PRECISION_TARGET, LETHAL_RECALL_TARGET
from nerf_nav.eval.rock_model import FEATURES, RockCells, choose_threshold, fit_logistic, rock_cells, rock_config
from nerf_nav.paths import REPO_ROOT, scenario_path
from nerf_nav.planning.stereo_costmap import StereoCostmapConfig
from nerf_nav.sim.scenario import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_lethal_rule import PROFILE_RULE  # noqa: E402
from bench_perception import generated, write_result  # noqa: E402

#: shipped sites and generated medium sites that no experiment spec uses, under a low (104: 9.7 deg) and
#: two high suns (106: 18.4 deg, 108: 19.3 deg), so the sun term is fitted across the light of the
#: generated sites (elevations drawn from 8-20 deg) rather than extrapolated from two close suns
TRAIN = (("shipped", "medium_rocks"), ("shipped", "small_rocks"), ("generated", (104, "medium")),
         ("generated", (106, "medium")), ("generated", (108, "medium")))
#: the experiment's held-out sites, the perception benches' third site, a medium site with a high sun, and two
#: medium sites added with the sun input, before their frames were ever scored (110: 11.5 deg, 112: 16.0 deg)
REPORT = (("generated", (101, "small")), ("generated", (102, "medium")), ("generated", (103, "small")),
          ("generated", (105, "medium")), ("generated", (110, "medium")), ("generated", (112, "medium")))
L2 = 1e-2
#: bootstrap resamples of the paired intervals over poses
N_RESAMPLES = 2000


def _path(kind, what) -> Path:
    return scenario_path(f"{what}.yaml") if kind == "shipped" else generated(*what)


def site_frames(path: Path, poses: int, base: StereoCostmapConfig, cache: Path | None) -> dict:
    """{'frames', 'disp', 'seconds_render'} of one site: rendered and matched, or loaded from `cache`.

    The cache key is the scenario file's bytes, the pose count, the matcher parameters and the source of
    the code that renders the frames (the simulator package and eval/perception.py), so a change to one
    of them renders again (the disparity is OpenCV's SGBM under those matcher parameters); the renders
    are deterministic, so a cached site equals a fresh one.
    """
    h = hashlib.sha256(path.read_bytes())
    h.update(repr((poses, sorted((f.name, getattr(base, f.name)) for f in dataclasses.fields(base)
                                 if f.name.startswith("sgbm_")))).encode())
    pkg = Path(sim_pkg.__file__).resolve().parent
    for src in sorted(pkg.glob("*.py")) + [Path(perception_mod.__file__)]:
        h.update(Path(src).read_bytes())
    key = h.hexdigest()[:16]
    hit = cache / f"{path.stem}_{key}.pkl" if cache is not None else None
    if hit is not None and hit.is_file():
        with hit.open("rb") as fh:
            return pickle.load(fh)
    t0 = time.perf_counter()
    frames = render_frames(load_scenario(path), max_poses=poses or None)
    out = {"frames": frames, "disp": stereo_disparities(frames, base), "seconds_render": time.perf_counter() - t0}
    if hit is not None:
        hit.parent.mkdir(parents=True, exist_ok=True)
        tmp = hit.with_suffix(".tmp")
        with tmp.open("wb") as fh:
            pickle.dump(out, fh, protocol=pickle.HIGHEST_PROTOCOL)
        tmp.replace(hit)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--poses", type=int, default=0, help="field-edge poses per site (and their twins); 0 = all")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "rock_model.json")
    ap.add_argument("--cache", type=Path, default=None,
                    help="keep each site's rendered frames here and reuse them on the next run (pickles, ~100 MB a site)")
    args = ap.parse_args(argv)
    base = StereoCostmapConfig(w_contrast=6.0)  # the profile's contrast term (never lethal by itself)
    sites = {}
    for set_name, group in (("train", TRAIN), ("report", REPORT)):
        for kind, what in group:
            path = _path(kind, what)
            sc = load_scenario(path)
            s = site_frames(path, args.poses, base, args.cache)
            # each site's stereo under its own sun (the mission's ephemeris)
            sites[sc.name] = {**s, "set": set_name, "sun_elevation_deg": sc.sun.elevation_deg,
                              "base": dataclasses.replace(base, sun_elevation_deg=sc.sun.elevation_deg)}
            print(f"rendered {sc.name} ({set_name}): {len(s['frames']['field'])} field-edge poses, sun "
                  f"{sc.sun.elevation_deg:g} deg", flush=True)
    cells = {name: rock_cells(s["frames"], s["base"], s["disp"]) for name, s in sites.items()}
    train = [name for name, s in sites.items() if s["set"] == "train"]
    fit_cells = RockCells.concat([cells[n] for n in train])
    bias, weights = fit_logistic(fit_cells.X[fit_cells.decided], fit_cells.rock[fit_cells.decided], L2)
    op = choose_threshold([bias + cells[n].X @ weights for n in train], [cells[n] for n in train],
                          LETHAL_PRECISION_TARGET)
    # the fitted weights (a site's sun is set per site below; any sun makes the config valid here)
    model = rock_config(sites[train[0]]["base"], bias, weights, op["threshold"])
    # the same fit and rule without the sun input: what the sun term adds
    sunless = len(FEATURES) - 1
    bias0, weights0 = fit_logistic(fit_cells.X[fit_cells.decided][:, :sunless], fit_cells.rock[fit_cells.decided], L2)
    op0 = choose_threshold([bias0 + cells[n].X[:, :sunless] @ weights0 for n in train], [cells[n] for n in train],
                           LETHAL_PRECISION_TARGET)
    model0 = rock_config(sites[train[0]]["base"], bias0, np.r_[weights0, 0.0], op0["threshold"])
    result = {"features": list(FEATURES), "l2": L2, "targets": {"precision": LETHAL_PRECISION_TARGET,
                                                                "recall": LETHAL_RECALL_TARGET},
              "poses_per_site": args.poses or "all", "profile_rule": list(PROFILE_RULE),
              "operating_point": op, "n_train_cells": int(fit_cells.decided.sum()),
              "n_train_rock_cells": int(fit_cells.rock[fit_cells.decided].sum()),
              "n_train_cells_undecided": int((~fit_cells.decided).sum()),
              "parameters": {"rock_bias": model.rock_bias, "rock_w_step_ratio": model.rock_w_step_ratio,
                             "rock_w_contrast": model.rock_w_contrast,
                             "rock_w_contrast_pooled": model.rock_w_contrast_pooled,
                             "rock_window_cells": model.rock_window_cells,
                             "rock_w_sun_shadow": model.rock_w_sun_shadow},
              "without_sun": {"operating_point": op0,
                              "parameters": {k: getattr(model0, k) for k in ("rock_bias", "rock_w_step_ratio",
                                                                              "rock_w_contrast", "rock_w_contrast_pooled")}},
              "sites": {}}
    print("| site | set | rule | precision | recall | false marks / field frame | false marks / open frame |")
    print("|---|---|---|---|---|---|---|")
    for name, s in sites.items():
        t0 = time.perf_counter()
        sun = s["sun_elevation_deg"]
        rules = {"geometric": dataclasses.replace(s["base"], contrast_lethal=0.0),
                 "fused_profile": dataclasses.replace(s["base"], contrast_lethal=PROFILE_RULE[0],
                                                      fused_step_ratio=PROFILE_RULE[1]),
                 "rock_model": dataclasses.replace(model, sun_elevation_deg=sun),
                 "rock_model_without_sun": dataclasses.replace(model0, sun_elevation_deg=sun)}
        scores = {rule: lethal_scores(s["frames"], cfg, s["disp"], per_frame=True) for rule, cfg in rules.items()}
        result["sites"][name] = {"set": s["set"], "sun_elevation_deg": sun,
                                 "n_field_poses": len(s["frames"]["field"]), "rules": scores,
                                 "rock_model_minus_fused": lethal_differences(scores["fused_profile"],
                                                                              scores["rock_model"], N_RESAMPLES),
                                 "rock_model_minus_without_sun": lethal_differences(
                                     scores["rock_model_without_sun"], scores["rock_model"], N_RESAMPLES),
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
