#!/usr/bin/env python3
"""Does the global map price the rock field above the ground around it, frame by frame?

  scripts/eval_field_pricing.py RUN_DIR [RUN_DIR ...] [--ring-m 15] [--near-m 15]
                                [--out docs/results/field_pricing.json]

RUN_DIR is a `scripts/launch.py` run directory recorded with a bag (its summary.json
names the bag, the scenario, the method and the seed). Every /global_costmap of the bag
is priced by nerf_nav.eval.field_pricing against the scenario's rock fields: field cells
against a ring of cells within --ring-m outside them (medians and AUC), and the share of
the frame's /plan inside a field; the summary reads the frames with the rover within
--near-m of a field. `scripts/write_results.py` renders the JSON.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

import yaml

from nerf_nav.config_utils import from_mapping
from nerf_nav.errors import NerfNavError
from nerf_nav.eval import rounded
from nerf_nav.eval.field_pricing import detour_premium, price_run, read_bag_frames, read_goal
from nerf_nav.paths import REPO_ROOT, node_params, recorded_scenario
from nerf_nav.planning.astar import AStarConfig
from nerf_nav.planning.inflation import InflationConfig
from nerf_nav.sim.rocks import in_rock_field
from nerf_nav.sim.scenario import load_scenario

#: the global planner's lethal cost (config/global_planner.yaml), the OccupancyGrid scale's 100
LETHAL_COST = 10.0


def planner_configs() -> tuple[AStarConfig, InflationConfig]:
    """The global planner's A* and inflation parameters (config/global_planner.yaml; the experiment
    profiles do not change them)."""
    params = yaml.safe_load(node_params("global_planner").read_text())["global_planner"]["ros__parameters"]
    names = {f for f in AStarConfig.__dataclass_fields__}
    return (from_mapping(AStarConfig, {k: v for k, v in params.items() if k in names}),
            from_mapping(InflationConfig, params.get("inflation", {})))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", type=Path, help="run directories with a summary.json and a recorded bag")
    ap.add_argument("--ring-m", type=float, default=15.0, help="ring of cells outside the fields [m]")
    ap.add_argument("--near-m", type=float, default=15.0, help="frames with the rover this close to a field [m]")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "field_pricing.json")
    args = ap.parse_args(argv)
    configs = planner_configs()  # read once: every run is planned with the same parameters
    results = []
    for run in args.runs:
        try:
            summary = json.loads((run / "summary.json").read_text())
        except (OSError, ValueError) as exc:
            print(f"{run}: no readable summary.json ({exc})", file=sys.stderr)
            return 2
        bag = Path(summary.get("bag") or "")
        if not summary.get("bag") or not bag.is_dir():
            print(f"{run}: the run recorded no bag that is still here ({summary.get('bag')!r}); "
                  "run it again with scripts/launch.py --record DIR", file=sys.stderr)
            return 2
        scenario_file = recorded_scenario(summary.get("scenario_file"), summary.get("scenario", ""))
        sc = load_scenario(scenario_file, seed=summary.get("seed"))
        if not sc.rock_fields:
            print(f"{run}: scenario {sc.name} has no rock field to price", file=sys.stderr)
            return 2

        def field_mask_of(shape, origin, res):
            h, w = shape
            xx, yy = np.meshgrid(origin[0] + (np.arange(w) + 0.5) * res, origin[1] + (np.arange(h) + 0.5) * res)
            mask = np.zeros(shape, dtype=bool)
            for field in sc.rock_fields:
                mask |= in_rock_field(field, xx, yy)
            return mask

        try:
            maps, plans, odoms, clusters = read_bag_frames(bag, LETHAL_COST)
            if not maps:
                raise ValueError(f"bag {bag} holds no /global_costmap")
            r = price_run(maps, plans, odoms, field_mask_of, LETHAL_COST, args.ring_m, args.near_m, clusters)
        except (ValueError, NerfNavError) as exc:  # a field off the map, a rotated map, a truncated bag
            print(f"{run}: {exc}", file=sys.stderr)
            return 2
        # what keeping out of the field cost the planner as the rover came near it, and in the last
        # frame before it was in it
        goal = read_goal(bag)
        for key, frame in (("detour_at_first_near", r["summary"]["first_near"]),
                           ("detour_at_last_frame", r["summary"]["last_before_entry"])):
            r["summary"][key] = None
            if frame and frame.get("rover_xy") and goal:
                _, cost, origin, res = min(maps, key=lambda m: abs(m[0] - frame["t"]))
                r["summary"][key] = detour_premium(cost, field_mask_of(cost.shape, origin, res), origin, res,
                                                   frame["rover_xy"], goal, *configs)
        r.update({k: summary.get(k) for k in ("scenario", "method", "seed", "map_hash", "outcome", "time_s",
                                             "distance_m")})
        results.append(r)
        m = r["summary"]["near_medians"]
        print(f"{r['scenario']} {r['method']} s{r['seed']} ({r['outcome']}): {r['summary']['near_frames']} frames near "
              f"a field; there field / ring median cost {m['field_median']} / {m['ring_median']}, AUC "
              f"{m['auc_field_vs_ring']}, plan in a field {m['plan_field_share']}", flush=True)
    out = {"command": "scripts/eval_field_pricing.py " + " ".join(sys.argv[1:] if argv is None else argv),
           "ring_m": args.ring_m, "near_m": args.near_m, "lethal_cost": LETHAL_COST, "runs": results}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rounded(out, 4), indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
