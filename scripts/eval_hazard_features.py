#!/usr/bin/env python3
"""AUC of each NeRF feature for "inside a rock field" vs the 40 m around it.

  scripts/eval_hazard_features.py SITE=MAP [SITE=MAP ...] [--out docs/results/hazard_features.json]
  scripts/eval_hazard_features.py --by-capture-band SITE=MAP [...] [--out docs/results/hazard_bands.json]

SITE is a scenario name or YAML path, MAP its .nerfmap. Compares the paper's
per-ray regressors (mean colour, mean height) with the hazard features that
'krr_nerf_hazard' regresses on (nerf_nav.eval.hazard, nerf_nav.planning.hazard_features).
With --by-capture-band: the roughness features' AUC for field vs every other cell within
bands of the aerial capture's ring coordinate (nerf_nav.eval.hazard.capture_band_aucs),
one record per map (several maps of a site may be given).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from nerf_nav.eval.hazard import capture_band_aucs, feature_aucs
from nerf_nav.nerf.map import NerfMap
from nerf_nav.paths import REPO_ROOT, scenario_path
from nerf_nav.sim.scenario import load_scenario


def capture_of(map_path: Path) -> dict | None:
    """The capture rings and held-out metrics from the build's `<map>.metrics.json` (None if absent)."""
    metrics = map_path.with_suffix(".metrics.json")
    if not metrics.is_file():
        return None
    m = json.loads(metrics.read_text())
    return {"pattern": m.get("capture_pattern", "rings"),  # builds before the option: rings
            # builds before capture_altitudes_m was recorded: the rings that have held-out views
            "altitudes_m": m.get("capture_altitudes_m") or sorted(float(a) for a in m.get("by_altitude", {})),
            "psnr_db": m.get("psnr_db"),
            "ssim": m.get("ssim"), "depth_median_ae_m": m.get("depth_median_ae_m"),
            "height_cell_m": m.get("finest_height_cell_m"),
            # builds before the option: colour only
            "point_prior_weight": ((m.get("build") or {}).get("train_config") or {}).get("point_prior_weight", 0.0),
            # builds before the option: no detail patch
            **{k: (((m.get("build") or {}).get("train_config") or {}).get("model") or {}).get(k, d)
               for k, d in (("detail_fraction", 0.0), ("detail_color_cell_m", None), ("detail_height_cell_m", None))},
            "points_image_size": (m.get("points") or {}).get("image_size")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pairs", nargs="+", help="SITE=MAP")
    ap.add_argument("--by-capture-band", action="store_true",
                    help="AUC within bands of the capture's ring coordinate (default out: docs/results/hazard_bands.json)")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    out = args.out or REPO_ROOT / "docs" / "results" / (
        "hazard_bands.json" if args.by_capture_band else "hazard_features.json")
    results = {}
    records = []
    for pair in args.pairs:
        site, _, map_path = pair.partition("=")
        if not map_path or not Path(map_path).is_file():
            print(f"{pair}: give SITE=MAP with an existing map file", file=sys.stderr)
            return 2
        sc = load_scenario(scenario_path(site))
        nerf = NerfMap.load(map_path)
        r = capture_band_aucs(nerf, sc) if args.by_capture_band else feature_aucs(nerf, sc)
        r["map"] = str(Path(map_path).resolve().relative_to(REPO_ROOT)) if Path(map_path).resolve().is_relative_to(REPO_ROOT) else map_path
        if args.by_capture_band:
            r["capture"] = capture_of(Path(map_path))
            records.append({"site": sc.name, **r})
            print(f"{sc.name} (map {r['map_hash']}): matched AUC " + ", ".join(
                f"{k} {v:.2f}" for k, v in r["matched"].items() if v is not None) + "; all cells " + ", ".join(
                f"{k} {v:.2f}" for k, v in r["auc_all"].items()), flush=True)
        else:
            results[sc.name] = r
            print(f"{sc.name} (map {r['map_hash']}): " + ", ".join(f"{k} {v:.2f}" for k, v in r["auc"].items()), flush=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(records if args.by_capture_band else results, indent=1) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
