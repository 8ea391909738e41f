#!/usr/bin/env python3
"""Reproduce the paper's experiment through the real ROS graph (issue 8).

  scripts/run_experiment.py [--scenarios small_rocks medium_rocks] [--methods none krr_nerf ...]
                            [--seeds 10 | --seed-list 0 1 2] [--jobs 1] [--out docs/results/experiment]
                            [--record-first-seed] [--timeout-s 900]

Each (scenario, method, seed) is one `scripts/launch.py` run in lockstep, in its
own ROS domain, in parallel up to --jobs. Runs finished in this checkout (a
summary.json with a terminal outcome next to their launch.log) are skipped, so an
interrupted experiment resumes. The committed summaries have no launch.log (it is
not committed), so a fresh clone re-runs every run instead of reusing them. Writes <out>/runs.csv (one row per
run), <out>/table.md and <out>/table.json (aggregate: success rate, stuck rate,
mean +- std of every metric). Seeds perturb rock placement, terrain detail and
sensor noise, not the scenario's intent; the NeRF map is built once per scenario.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from tqdm import tqdm

from nerf_nav.experiment.aggregate import aggregate, load_rows, markdown_table, write_csv
from nerf_nav.machine import machine_description
from nerf_nav.paths import REPO_ROOT, scenario_path

METHODS = ("none", "krr_nerf", "naive", "krr_position", "oracle")


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenarios", nargs="+", default=["small_rocks", "medium_rocks"])
    ap.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    seeds = ap.add_mutually_exclusive_group()
    seeds.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1")
    seeds.add_argument("--seed-list", type=int, nargs="+", help="explicit seeds")
    ap.add_argument("--jobs", type=int, default=1, help="runs in parallel (each run is 7 processes)")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "results" / "experiment")
    ap.add_argument("--record-first-seed", action="store_true", help="record a bag of the first seed's runs")
    ap.add_argument("--timeout-s", type=float, default=900.0, help="wall limit per run [s]")
    ap.add_argument("--map-preset", default=None, help="build_map.py preset for missing maps")
    ap.add_argument("--params", type=Path, help="parameter override YAML passed to every launch.py run")
    ap.add_argument("--domain-base", type=int, default=110, help="first ROS_DOMAIN_ID of the runs (+ job slot)")
    return ap.parse_args(argv)


def ensure_map(scenario: str, preset: str | None) -> Path:
    map_path = REPO_ROOT / "data" / "maps" / f"{scenario}.nerfmap"
    if not map_path.exists():
        preset = preset or ("tiny" if scenario == "tiny" else "default")
        cmd = [sys.executable, str(REPO_ROOT / "scripts" / "build_map.py"), "--scenario",
               str(scenario_path(scenario)), "--out", str(map_path), "--preset", preset]
        print(f"[experiment] building the {scenario} map: {' '.join(cmd)}", flush=True)
        if subprocess.run(cmd).returncode != 0:
            raise SystemExit(f"[experiment] map build failed for {scenario}")
    return map_path


def finished_here(run_dir: Path) -> bool:
    """A run this checkout finished: terminal summary plus its (uncommitted) launch log."""
    summary, log = run_dir / "summary.json", run_dir / "launch.log"
    if not (summary.exists() and log.exists()):
        return False
    try:
        return json.loads(summary.read_text()).get("outcome") in ("reached", "stuck", "timeout")
    except json.JSONDecodeError:
        return False  # a run killed while writing: do it again


def run_one(job: dict, slot: int, args) -> dict:
    run_dir = job["run_dir"]
    cmd = [sys.executable, str(REPO_ROOT / "scripts" / "launch.py"), "--scenario", job["scenario"],
           "--method", job["method"], "--seed", str(job["seed"]), "--map", str(job["map"]),
           "--run-dir", str(run_dir), "--domain-id", str(args.domain_base + slot),
           "--timeout-s", str(args.timeout_s), "--quiet"]
    cmd += ["--record", str(run_dir / "bag")] if job["record"] else ["--no-record"]
    if args.params is not None:
        cmd += ["--params", str(args.params)]
    run_dir.mkdir(parents=True, exist_ok=True)
    summary_file = run_dir / "summary.json"
    summary_file.unlink(missing_ok=True)  # a committed or stale summary must not stand in for this run
    with open(run_dir / "launch.log", "w") as log:
        code = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode
    summary = json.loads(summary_file.read_text()) if summary_file.exists() else {"outcome": "crashed"}
    summary["exit_code"] = code
    return summary


def main(argv=None) -> int:
    args = parse_args(argv)
    seeds = args.seed_list if args.seed_list is not None else list(range(args.seeds))
    runs_dir = args.out / "runs"
    t_maps = time.monotonic()
    maps = {s: ensure_map(s, args.map_preset) for s in args.scenarios}
    maps_s = time.monotonic() - t_maps
    jobs = []
    for scenario in args.scenarios:
        for seed in seeds:
            for method in args.methods:
                run_dir = runs_dir / f"{scenario}_{method}_s{seed}"
                if finished_here(run_dir):
                    continue  # resumable
                jobs.append({"scenario": scenario, "method": method, "seed": seed, "map": maps[scenario],
                             "run_dir": run_dir, "record": args.record_first_seed and seed == seeds[0]})
    print(f"[experiment] {len(jobs)} runs to do ({len(args.scenarios)} scenarios x {len(args.methods)} methods x "
          f"{len(seeds)} seeds, finished runs skipped), {args.jobs} in parallel", flush=True)
    t0 = time.monotonic()
    failures = 0
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool, tqdm(total=len(jobs), unit="run") as bar:
        free_slots = list(range(max(1, args.jobs)))
        futures = {}
        pending = list(jobs)
        while pending or futures:
            while pending and free_slots:
                slot = free_slots.pop()
                job = pending.pop(0)
                futures[pool.submit(run_one, job, slot, args)] = (job, slot)
            done = next(as_completed(futures))
            job, slot = futures.pop(done)
            free_slots.append(slot)
            summary = done.result()
            if summary.get("outcome") not in ("reached", "stuck", "timeout"):
                failures += 1
                tqdm.write(f"[experiment] {job['run_dir'].name}: {summary.get('outcome')} "
                           f"(see {job['run_dir'] / 'launch.log'})")
            bar.set_postfix_str(f"{job['scenario']}/{job['method']}/s{job['seed']}: {summary.get('outcome')}")
            bar.update(1)
    rows = load_rows(runs_dir)
    write_csv(rows, args.out / "runs.csv")
    table = aggregate(rows)
    (args.out / "table.json").write_text(json.dumps(table, indent=1))
    (args.out / "table.md").write_text(markdown_table(table))
    print(markdown_table(table))
    runs_s = time.monotonic() - t0
    timing = {"maps_s": round(maps_s, 1), "runs_s": round(runs_s, 1), "runs_done": len(jobs), "jobs": args.jobs,
              "machine": machine_description()}
    (args.out / "timing.json").write_text(json.dumps(timing, indent=1) + "\n")
    print(f"[experiment] {len(rows)} runs in the table, {failures} failed; maps {maps_s:.0f} s, "
          f"{len(jobs)} runs {runs_s:.0f} s -> {args.out}/runs.csv, table.md, timing.json")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
