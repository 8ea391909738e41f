#!/usr/bin/env python3
"""Where each run's true cost came from: inside a rock field, or on the way around it.

  scripts/eval_routes.py RESULTS_DIR[=LABEL] [...] [--scenarios small_rocks ...]
                         [--params FILE ...] [--out docs/results/route_breakdown.json]

RESULTS_DIR is an experiment's results directory (docs/results/experiment_<spec>/, its
runs/*/summary.json are read; terminal runs only). Each run's recorded trajectory is
priced on its own ground truth (scenario and run seed: the seed places the rocks) and
split by nerf_nav.eval.routes into terrain cost inside and outside the rock fields,
metres driven in a field and the closest approach to one. Groups are (directory,
site, map hash, method); the JSON keeps every run and each group's medians, and
`scripts/write_results.py` renders them. The true-cost grid's cell and the cost of a rock
contact are the simulator's: config/sim_node.yaml under the parameter file each run was
given, which its summary names by sha256 and which is looked up among the experiment
parameter files (config/experiments/*.yaml) and the --params files. Runs whose file is not
found that way (a summary older than the record, or a file edited since the run) are priced
with the --params files, in order (the shipped values without any), with a warning; the
JSON's `pricing` lists every pricing used, with its run count and whether it came from
the runs' own files.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from nerf_nav.eval.report import terminal_summaries
from nerf_nav.errors import ConfigError
from nerf_nav.eval.routes import breakdown_runs, run_param_files, sim_pricing
from nerf_nav.experiment.runner import file_sha256
from nerf_nav.paths import REPO_ROOT, config_dir, recorded_scenario
from nerf_nav.sim.scenario import ScenarioError, load_scenario
from nerf_nav.sim.world import World


def _scenario_file(summary: dict) -> Path:
    """The run's scenario YAML (`paths.recorded_scenario`); a clear error where it is gone."""
    p = recorded_scenario(summary.get("scenario_file"), summary.get("scenario", ""))
    if not p.is_file():
        raise ScenarioError(f"run {summary.get('run')!r}: scenario {summary.get('scenario')!r} not found "
                            f"(recorded {summary.get('scenario_file')!r}); a generated site's YAML is written by "
                            "scripts/run_experiment.py")
    return p


def _rel(path: Path) -> str:
    p = Path(path).resolve()
    return str(p.relative_to(REPO_ROOT)) if p.is_relative_to(REPO_ROOT) else str(path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+", help="RESULTS_DIR[=LABEL]")
    ap.add_argument("--scenarios", nargs="*", default=None, help="only these sites (default: all)")
    ap.add_argument("--step-m", type=float, default=0.25, help="resampling step along the path [m]")
    ap.add_argument("--params", nargs="*", type=Path, default=[],
                    help="parameter override files (YAML, as scripts/launch.py --params) the runs may name by sha256, "
                         "besides config/experiments/*.yaml; also the pricing, in order, of runs whose file is not "
                         "found by its hash")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "route_breakdown.json")
    args = ap.parse_args(argv)
    if not args.step_m > 0:
        ap.error(f"--step-m must be > 0, got {args.step_m}")
    try:
        known = {file_sha256(p): p for p in [*sorted((config_dir() / "experiments").glob("*.yaml")), *args.params]}
    except OSError as exc:
        print(f"parameter file: {exc}", file=sys.stderr)
        return 2
    prices: dict[tuple, tuple[float, float]] = {}  # (files, found by hash) -> (cost_cell_m, rock_contact_cost)
    used: dict[tuple, set] = {}  # the same key -> the runs priced so

    def price(summary: dict) -> tuple[float, float]:
        files = run_param_files(summary, known)
        key = (files, True) if files is not None else (tuple(args.params), False)
        if key not in prices:
            prices[key] = sim_pricing(key[0])
        used.setdefault(key, set()).add(str(summary.get("run")))
        return prices[key]

    try:
        sim_pricing(args.params)  # a bad --params file fails here, before any work
    except ConfigError as exc:
        print(exc, file=sys.stderr)
        return 2
    sources = []
    for item in args.dirs:
        d, _, label = item.partition("=")
        d = Path(d)
        if not (d / "runs").is_dir():
            print(f"{d}: no runs/ directory (give an experiment's results directory)", file=sys.stderr)
            return 2
        summaries = [s for s in terminal_summaries(d / "runs").values()
                     if args.scenarios is None or s.get("scenario") in args.scenarios]
        sources.append((label or d.name, _rel(d), summaries))
        unresolved = sorted({str(s["params_sha256"])[:16] for s in summaries
                             if s.get("params_sha256") and run_param_files(s, known) is None})
        if unresolved:
            print(f"warning: {d}: runs name parameter files that no known file matches (sha256 "
                  f"{', '.join(unresolved)}...; edited since the run?): priced with "
                  f"{', '.join(map(str, args.params)) or 'the shipped values'}", file=sys.stderr)
    truths: dict[tuple, object] = {}

    def truth(summary: dict):
        key = (str(_scenario_file(summary)), int(summary["seed"]), price(summary)[0])
        if key not in truths:
            truths[key] = World.from_scenario(load_scenario(key[0], seed=key[1])).ground_truth(key[2])
        return truths[key]

    def skipped(summary: dict, exc: Exception) -> None:
        print(f"skipped run {summary.get('run')!r}: {exc}", file=sys.stderr)

    try:
        groups = breakdown_runs(sources, truth, args.step_m, skipped, lambda summary: price(summary)[1])
    except ValueError as exc:
        print(exc, file=sys.stderr)
        return 2
    if not groups:
        print("no terminal runs found", file=sys.stderr)
        return 2
    for g in groups.values():
        for m, v in g["methods"].items():
            closest = v["median_min_field_distance_m"]
            print(f"{g['label']} {g['scenario']} {m}: n {v['n']}, entered a field {v['entered_field']}, median in field "
                  f"{v['median_field_m']:.1f} m, terrain cost in / out {v['median_terrain_cost_field']:.1f} / "
                  f"{v['median_terrain_cost_outside']:.1f}, closest "
                  + ("n/a (no fields)" if closest is None else f"{closest:.1f} m"), flush=True)
    result = {"command": "python scripts/eval_routes.py " + " ".join(argv if argv is not None else sys.argv[1:]),
              "step_m": args.step_m,
              "pricing": [{"param_files": [_rel(f) for f in files], "found_by_hash": found, "runs": len(runs),
                           "cost_cell_m": prices[files, found][0], "rock_contact_cost": prices[files, found][1]}
                          for (files, found), runs in sorted(used.items(), key=lambda kv: (list(map(str, kv[0][0])),
                                                                                             kv[0][1]))],
              "groups": groups}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1, allow_nan=False) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
