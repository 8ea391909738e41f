#!/usr/bin/env python3
"""How much rock-field geometry the capture's triangulated points carry.

  scripts/eval_surface_points.py SITE=CAPTURE_DIR [SITE=CAPTURE_DIR ...] [--out docs/results/surface_points.json]

SITE is a scenario name or YAML path, CAPTURE_DIR an aerial capture of it
(data/captures/...). Triangulates the capture's training views with their known poses
(nerf_nav.nerf.points.surface_points, the points that TrainConfig.point_prior_weight
trains the elevation on) and reads them against the simulator's truth
(nerf_nav.eval.hazard.point_support): their height error, and how many points of each
accuracy land per 1 m cell in the rock field and outside it, and per capture altitude
(the lower of each point's two views) how many points it gave and how accurate they are.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from nerf_nav.eval.hazard import point_support
from nerf_nav.nerf.capture import load_capture
from nerf_nav.nerf.points import PointsConfig, surface_points
from nerf_nav.paths import REPO_ROOT, scenario_path
from nerf_nav.sim.scenario import load_scenario


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pairs", nargs="+", help="SITE=CAPTURE_DIR")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "surface_points.json")
    args = ap.parse_args(argv)
    cfg = PointsConfig()
    records = []
    pairs = [pair.partition("=")[::2] for pair in args.pairs]
    for pair, (site, cap_dir) in zip(args.pairs, pairs):  # every argument checked before minutes of work
        if not cap_dir or not (Path(cap_dir) / "transforms.json").is_file():
            print(f"{pair}: give SITE=CAPTURE_DIR with an existing capture", file=sys.stderr)
            return 2
    scenarios = [load_scenario(scenario_path(site)) for site, _ in pairs]
    for sc, (_, cap_dir) in zip(scenarios, pairs):
        cap = load_capture(cap_dir, with_depth=False)
        pts = surface_points(cap, cfg)
        frames = json.loads((Path(cap_dir) / "transforms.json").read_text())["frames"]
        altitude = np.array([float(frames[i].get("altitude_m", np.nan)) for i in range(len(frames))])
        # each point by the lower of its two views' altitudes
        groups = altitude[pts.views].min(axis=1) if len(pts) and np.isfinite(altitude).all() else None
        rec = {"site": sc.name, "capture": Path(cap_dir).name, "capture_hash": cap.meta.get("capture_hash"),
               "image_size": [cap.width, cap.height],
               "triangulation": pts.stats, **point_support(pts.xyz, pts.sigma_z, sc, groups=groups)}
        records.append(rec)
        best = rec["by_sigma"][1]
        print(f"{sc.name} ({rec['capture']}): {rec['n_points']} points, median |error| "
              f"{rec['abs_error_m']['median']} m; below {best['sigma_below_m']} m sigma: {best['n_field']} in the "
              f"field's {rec['n_field_cells']} cells (rocks {rec['rock_height_m']} m high)", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"points_config": dataclasses.asdict(cfg), "sites": records}, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
