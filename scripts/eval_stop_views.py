#!/usr/bin/env python3
"""How the local costmap saw the rock that stopped the rover, in the last frames before the stop.

  scripts/eval_stop_views.py RUN_DIR [RUN_DIR ...] [--last 6] [--out docs/results/stop_views.json]

RUN_DIR is a `scripts/launch.py` run directory recorded with a bag (its summary.json names the
bag, the scenario and the seed). For a run that a rock stopped (outcome `stuck`: the simulator
names the rock), nerf_nav.eval.stop_views reports, for each of the last --last local costmaps,
the rock's range from the rover, the cost of its cell and the largest cost of its 3 x 3
neighbourhood, and the arc selector's lethal memory of the run (the overrides its bag keeps); a
run that was not stopped is listed with its outcome only.
`scripts/write_results.py` renders the JSON.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import yaml

from nerf_nav.eval import rounded
from nerf_nav.eval.stop_views import read_local_frames, rock_views, summarise_views
from nerf_nav.paths import REPO_ROOT, recorded_scenario
from nerf_nav.planning.arcs import ArcSelectorConfig
from nerf_nav.sim.scenario import load_scenario
from nerf_nav.sim.world import World

#: the arc selector's lethal cost (config/arc_selector.yaml), the OccupancyGrid scale's 100
LETHAL_COST = 10.0
ROCK = re.compile(r"blocked by rock (\d+)")


def lethal_memory_frames(bag: Path) -> int | None:
    """The arc selector's lethal_memory_frames of a recorded run: the parameter overrides the bag keeps
    (nerf_nav_params.yaml; absent: the shipped default, 0); None when the bag is gone."""
    if not bag.is_dir():
        return None
    path = bag / "nerf_nav_params.yaml"
    overrides = (yaml.safe_load(path.read_text()) or {}) if path.is_file() else {}
    arc = (overrides.get("arc_selector") or {}).get("ros__parameters") or {}
    return int(arc.get("lethal_memory_frames", ArcSelectorConfig().lethal_memory_frames))


def one_run(run: Path, last: int) -> dict:
    """The stop views of one run directory; ValueError with the reason when it cannot be read."""
    try:
        summary = json.loads((run / "summary.json").read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(f"{run}: no readable summary.json ({exc})") from exc
    out = {k: summary.get(k) for k in ("scenario", "method", "seed", "map_hash", "outcome", "message")}
    bag = Path(summary.get("bag") or "")
    out["lethal_memory_frames"] = lethal_memory_frames(bag)
    m = ROCK.search(summary.get("message") or "")
    if summary.get("outcome") != "stuck" or m is None:
        return out
    if not summary.get("bag") or not bag.is_dir():
        raise ValueError(f"{run}: the run recorded no bag that is still here ({summary.get('bag')!r}); "
                         "run it again with scripts/launch.py --record DIR")
    sc = load_scenario(recorded_scenario(summary.get("scenario_file"), summary.get("scenario", "")),
                       seed=summary.get("seed"))
    rocks = World.from_scenario(sc).rocks
    rid = int(m.group(1))
    if not 0 <= rid < len(rocks.x):
        raise ValueError(f"{run}: rock {rid} is not a rock of {sc.name}")
    frames = read_local_frames(bag, LETHAL_COST)
    if not frames:
        raise ValueError(f"{run}: bag {bag} holds no /local_costmap with an /odom before it")
    rows = rock_views(frames, (float(rocks.x[rid]), float(rocks.y[rid])), LETHAL_COST, last)
    out.update(rock=rid, rock_xy=[float(rocks.x[rid]), float(rocks.y[rid])], views=rows,
               summary=summarise_views(rows))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", type=Path, help="run directories with a summary.json and a recorded bag")
    ap.add_argument("--last", type=int, default=6, help="local costmaps before the stop to report [count]")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "stop_views.json")
    args = ap.parse_args(argv)
    if args.last < 1:
        ap.error("--last must be >= 1")
    results = []
    for run in args.runs:
        try:
            r = one_run(run, args.last)
        except ValueError as exc:
            print(exc, file=sys.stderr)
            return 2
        results.append(r)
        s = r.get("summary")
        if s is None:
            print(f"{r['scenario']} {r['method']} s{r['seed']}: {r['outcome']} (no rock stop)")
        else:
            print(f"{r['scenario']} {r['method']} s{r['seed']}: stopped by rock {r['rock']}; seen lethal before the "
                  f"last frame: {s['seen_lethal_before_last']} ({s['frames_from_last_lethal_view']} frames before, "
                  f"at {s['range_at_last_lethal_view_m']} m)", flush=True)
    out = {"command": "scripts/eval_stop_views.py " + " ".join(sys.argv[1:] if argv is None else argv),
           "last": args.last, "lethal_cost": LETHAL_COST, "runs": results}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rounded(out, 3), indent=1, allow_nan=True) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
