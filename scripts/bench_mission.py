#!/usr/bin/env python3
"""Benchmark of a whole lockstep mission: wall time of the graph alone on this machine (not a test).

  scripts/bench_mission.py [--sites small_rocks medium_rocks] [--map-seeds 1 2] [--seeds 0 1 2]
                           [--profiles default perception] [--method krr_nerf] [--out FILE]

Runs the shipped 345 m missions one after another, never two at once, so each run's graph
(seven processes) has the machine's cores to itself: that is the setting of the speed target
(<= 60 s of wall time for a 345 m lockstep mission on 2 cores). Each site is driven on its
`--map-seeds` build (paired with the site in order) for every seed and profile: `default` is
the shipped parameters, `perception` adds config/experiments/perception_params.yaml. A
lockstep run is deterministic, so its route and sim time are the experiment's; only its wall
time depends on the machine, which is why the sweeps' wall times (two runs in parallel, other
work beside them) are not this figure. The 1-minute load average before each run is recorded
(from the second run on it includes the previous run's graph, which has just ended): the
first run's says whether the machine was idle when the bench began.

Prints per site and profile the median and maximum wall time against the target, the frames,
wall time per frame and cycle p95; --out writes every run and those medians as JSON
(docs/results/bench_mission.json is the committed one, which scripts/write_results.py renders
into README.md).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import tempfile
from pathlib import Path

from nerf_nav.experiment import runner
from nerf_nav.experiment.aggregate import wall_time_groups
from nerf_nav.experiment.spec import RunJob, map_path
from nerf_nav.machine import cpu_model
from nerf_nav.paths import REPO_ROOT

PROFILES = {"default": None, "perception": REPO_ROOT / "ros_ws/src/nerf_nav/config/experiments/perception_params.yaml"}
TARGET_WALL_S = 60.0
SCENARIOS = REPO_ROOT / "ros_ws/src/nerf_nav/config/scenarios"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sites", nargs="+", default=["small_rocks", "medium_rocks"])
    ap.add_argument("--map-seeds", nargs="+", type=int, default=[1, 2],
                    help="the map build per site, in the order of --sites (data/maps/<site>_seed<k>.nerfmap)")
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--profiles", nargs="+", choices=sorted(PROFILES), default=["default", "perception"])
    ap.add_argument("--method", default="krr_nerf")
    ap.add_argument("--timeout-s", type=float, default=900.0, help="wall-clock limit per run [s]")
    ap.add_argument("--out", help="write the runs and the medians to this JSON file")
    args = ap.parse_args()
    if len(args.map_seeds) != len(args.sites):
        ap.error("--map-seeds needs one build per site")
    runs = []
    with tempfile.TemporaryDirectory(prefix="bench_mission_") as tmp:
        for site, map_seed in zip(args.sites, args.map_seeds):
            path = map_path(site, map_seed)
            if not path.is_file():
                ap.error(f"map {path} missing: build it with scripts/build_map.py or run the experiment first")
            info = runner.map_info(path)
            for profile in args.profiles:
                for seed in args.seeds:
                    job = RunJob(site=site, set="bench", method=args.method, seed=seed, map_seed=map_seed,
                                 map_key=path.stem, map_path=path, scenario_file=SCENARIOS / f"{site}.yaml",
                                 run_dir=Path(tmp) / f"{site}_{profile}_s{seed}", params=PROFILES[profile],
                                 timeout_s=args.timeout_s)
                    load = os.getloadavg()[0]
                    s = runner.run_one(job, info)
                    row = {"site": site, "map_seed": map_seed, "map_hash": info.get("map_hash"), "profile": profile,
                           "seed": seed, "load_1min_before": round(load, 2),
                           **{k: s.get(k) for k in ("outcome", "wall_s", "frames", "time_s", "distance_m",
                                                    "cycle_p50_ms", "cycle_p95_ms", "true_cost", "node_cpu_s")}}
                    runs.append(row)
                    print(f"{site} map {map_seed} {profile:>10} seed {seed}: {row['outcome']}, "
                          f"wall {_fmt(row['wall_s'])} s, {row['frames']} frames, load {load:.2f}", flush=True)
    groups = wall_time_groups(runs)
    print(f"\n{'site':>13} {'profile':>10} {'runs':>4} {'wall median / max [s]':>22} {'target':>7} "
          f"{'frames':>7} {'wall per frame [ms]':>19} {'cycle p95 [ms]':>15}")
    for g in groups:
        print(f"{g['site']:>13} {g['profile']:>10} {g['runs']:>4} {g['wall_median_s']:>12.1f} / {g['wall_max_s']:<7.1f} "
              f"{'met' if g['wall_max_s'] <= TARGET_WALL_S else 'missed':>7} {g['frames_median']:>7.0f} "
              f"{g['wall_per_frame_ms']:>19.0f} {g['cycle_p95_ms_median']:>15.0f}")
    if args.out:
        Path(args.out).write_text(json.dumps({
            "target_wall_s": TARGET_WALL_S, "method": args.method, "cpus": os.cpu_count(),
            "cpu": cpu_model(), "date": datetime.date.today().isoformat(),
            "command": "scripts/bench_mission.py " + " ".join(
                ["--sites", *args.sites, "--map-seeds", *map(str, args.map_seeds), "--seeds", *map(str, args.seeds),
                 "--profiles", *args.profiles]),
            "groups": groups, "runs": runs}, indent=1) + "\n")
        print(f"wrote {args.out}")
    return 0 if all(r["outcome"] not in ("crashed", "failed") for r in runs) else 1


def _fmt(v) -> str:
    return "n/a" if v is None else f"{v:.1f}"


if __name__ == "__main__":
    raise SystemExit(main())
