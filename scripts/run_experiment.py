#!/usr/bin/env python3
"""Run an experiment through the real ROS graph, every run a task on a Dask cluster.

  scripts/run_experiment.py --spec default            # config/experiments/default.yaml
  scripts/run_experiment.py --spec full --scheduler tcp://HOST:8786
  scripts/run_experiment.py [--scenarios small_rocks /any/dir/site.yaml ...] [--methods none krr_nerf ...]
                            [--seeds 10 | --seed-list 0 1 2] [--map-seeds 0 1 2] [--jobs 2]
                            [--out docs/results/experiment] [--record none|first_seed|all] [--timeout-s 900]
                            [--map-preset tiny] [--params FILE]

A spec (config/experiments/*.yaml, docs/experiment.md) names the sites (tune and report
sets), methods, map seeds per site and paired run seeds; without --spec the options
above make one. Each (site, map, seed, method) is one `scripts/launch.py` run in
lockstep. Missing maps are built first, as tasks too (data/maps/<site>[_seed<k>].nerfmap).
Without --scheduler a LocalCluster of --jobs single-threaded worker processes runs
the tasks; --scheduler ADDRESS sends the same sweep to a running Dask scheduler.
Every run leases its own ROS domain on its host and uses localhost discovery.

Runs finished in this checkout (a terminal summary.json next to their launch.log,
on the same map hash) are skipped, so an interrupted experiment resumes; the
committed summaries have no launch.log, so a fresh clone re-runs them, unless
--resume-committed: then a committed summary on the same map hash, parameter file and
time limit is kept too, so a sweep longer than one sitting resumes from the results
committed along the way (on any host that rebuilds the same maps). A run whose
worker dies is re-run once, then reported as failed. Writes <out>/runs.csv (a row per
planned run, with the map hash, training seed and build config), <out>/table.md and
table.json (rates with Wilson intervals, mean +- std, paired comparisons with
bootstrap intervals and McNemar p) and <out>/timing.json (wall times, runs per
core-hour). Exit status 1 when any run or map failed.
"""
from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import sys
from pathlib import Path

from tqdm import tqdm

from nerf_nav.eval.report import terminal_summaries
from nerf_nav.experiment import domains, sweep
from nerf_nav.experiment.aggregate import markdown_table, read_csv
from nerf_nav.experiment.runner import finished_here  # noqa: F401  (re-exported for tests and tools)
from nerf_nav.experiment.spec import METHODS, Spec, SpecError, load_spec, site_from_arg
from nerf_nav.machine import machine_description
from nerf_nav.paths import REPO_ROOT


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--spec", help="experiment spec: a name in config/experiments/ or a YAML path")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    ap.add_argument("--scenarios", nargs="+", help="sites without a spec (names or YAML paths)")
    ap.add_argument("--methods", nargs="+", choices=METHODS, help="methods (default: all)")
    seeds = ap.add_mutually_exclusive_group()
    seeds.add_argument("--seeds", type=int, help="run seeds 0..N-1 (default 10)")
    seeds.add_argument("--seed-list", type=int, nargs="+", help="explicit run seeds")
    ap.add_argument("--map-seeds", type=int, nargs="+",
                    help="map (training) seeds per site (default: the unseeded map; with --spec: narrows its maps)")
    ap.add_argument("--jobs", type=int, help="LocalCluster workers = runs in parallel (default: the spec's, else 2)")
    ap.add_argument("--out", type=Path, help="results directory (default: the spec's, else docs/results/experiment)")
    ap.add_argument("--record", choices=("none", "first_seed", "all"), default=None,
                    help="which runs record a bag (default: the spec's `record`, none on the command line)")
    ap.add_argument("--timeout-s", type=float, help="wall limit per run [s] (default 900)")
    ap.add_argument("--map-preset", default=None, help="build_map.py preset for missing maps")
    ap.add_argument("--params", type=Path, help="parameter override YAML passed to every launch.py run")
    ap.add_argument("--domain-base", type=int, default=domains.DEFAULT_BASE,
                    help="first ROS_DOMAIN_ID of the runs' pool (each worker: a range of "
                         f"{domains.DEFAULT_SPAN} above it)")
    ap.add_argument("--resume-committed", action="store_true",
                    help="also keep committed run summaries on the same map hash, parameter file and time "
                         "limit (a sweep spread over sessions or hosts; default: only runs finished here)")
    ap.add_argument("--collect", action="store_true",
                    help="write runs.csv and the tables from the run summaries present for the whole plan "
                         "(after narrowed or interrupted sweeps) and exit; names the runs still missing")
    ap.add_argument("--dry-run", action="store_true", help="print the plan and exit")
    ap.add_argument("--print-out", action="store_true", help="print the results directory and exit")
    ap.add_argument("--tables-only", action="store_true",
                    help="rewrite table.md and table.json from <out>/runs.csv, run nothing")
    return ap.parse_args(argv)


def make_spec(args) -> Spec:
    if args.spec:
        spec = load_spec(args.spec)
        if args.scenarios:
            wanted = {site_from_arg(s).name for s in args.scenarios}
            spec.sites = [s for s in spec.sites if s.name in wanted]
            if not spec.sites:
                raise SpecError(f"none of {sorted(wanted)} is a site of {spec.name}")
        if args.methods:
            spec.methods = tuple(args.methods)
        if args.map_seeds:  # narrow each site to these of its map seeds
            wanted_maps = set(args.map_seeds)
            spec.sites = [dataclasses.replace(s, map_seeds=tuple(k for k in s.map_seeds if k in wanted_maps))
                          for s in spec.sites]
            spec.sites = [s for s in spec.sites if s.map_seeds]
            if not spec.sites:
                raise SpecError(f"no site of {spec.name} has map seeds {sorted(wanted_maps)}")
    else:
        map_seeds = tuple(args.map_seeds) if args.map_seeds else (None,)
        scenarios = args.scenarios or ["small_rocks", "medium_rocks"]
        spec = Spec(name="command line", sites=[site_from_arg(s, map_seeds=map_seeds) for s in scenarios],
                    methods=tuple(args.methods or METHODS), seeds=tuple(range(10)),
                    out=REPO_ROOT / "docs" / "results" / "experiment", map_preset=args.map_preset,
                    params=args.params, record=args.record or "none")
    if args.seeds is not None:
        spec.seeds = tuple(range(args.seeds))
    if args.seed_list is not None:
        spec.seeds = tuple(args.seed_list)
    if args.out is not None:
        spec.out = args.out.resolve()
    if args.timeout_s is not None:
        spec.timeout_s = args.timeout_s
    if args.jobs is not None:
        spec.workers = args.jobs
    if args.spec and args.params is not None:
        spec.params = args.params
    if args.spec and args.record is not None:
        spec.record = args.record
    return spec


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        spec = make_spec(args)
    except SpecError as exc:
        print(f"[experiment] {exc}", file=sys.stderr)
        return 2
    if args.print_out:
        print(spec.out)
        return 0
    if args.tables_only:
        rows = read_csv(spec.out / "runs.csv")
        sweep.write_tables(spec, rows)
        print((spec.out / "table.md").read_text())
        return 0
    if args.collect:
        rows, missing = sweep.collect(spec)
        sweep.write_outputs(spec, rows)
        print(f"[experiment] {spec.name}: {len(rows)} of {len(spec.runs())} planned runs collected -> {spec.out}"
              + (f"; missing: {', '.join(j.name for j in missing[:10])}" + (" ..." if len(missing) > 10 else "")
                 if missing else ""))
        return 0
    if args.dry_run:
        maps, todo, kept = sweep.plan(spec, sweep.existing_map_infos(spec), args.resume_committed)
        print(f"[experiment] {spec.name}: {len(spec.sites)} sites, {len(spec.methods)} methods, "
              f"{len(spec.seeds)} seeds; {len(spec.maps())} maps ({len(maps)} to build), "
              f"{len(spec.runs())} runs ({len(todo)} to do, {len(kept)} kept) -> {spec.out}")
        for m in maps:
            print(f"  build {m.path.relative_to(REPO_ROOT)} ({m.preset}, seed {m.map_seed}, threads {m.threads})")
        rate, timing_file = None, None
        for timing_file in (spec.out / "timing.json", REPO_ROOT / "docs" / "results" / "experiment" / "timing.json"):
            rate = sweep.measured_rate(json.loads(timing_file.read_text())) if timing_file.exists() else None
            if rate:
                break
        task_s = sweep.task_seconds_by_site(terminal_summaries(spec.out / "runs").values())
        hours = sweep.projected_core_hours([j.site for j in todo], task_s, 3600.0 / rate if rate else None)
        if hours is not None and todo:
            sites = sorted({j.site for j in todo})
            own, other = [s for s in sites if s in task_s], [s for s in sites if s not in task_s]
            whose = "its" if len(own) == 1 else "each one's"
            parts = [f"{', '.join(own)} at the mean task time of {whose} finished runs"] if own else []
            if other:
                parts.append(f"{', '.join(other)} at {rate:.1f} runs per core-hour "
                             f"(measured: {timing_file.relative_to(REPO_ROOT)})")
            print(f"  runs: {hours:.1f} core-hours ({'; '.join(parts)}), plus the map builds")
        return 0

    bar = None

    def on_plan(maps, todo, kept):
        nonlocal bar
        bar = tqdm(total=len(todo), unit="run")

    def progress(res, summary):
        if res.kind == "run":
            bar.set_postfix_str(f"{res.key}: {(summary or {}).get('outcome')}")
            bar.update(1)
        else:
            tqdm.write(f"[experiment] map {res.key}: {'ok' if res.ok else 'FAILED'}"
                       + (f", built in {res.value['build_s']:.0f} s" if res.ok and res.value.get("built") else ""))

    with sweep.interrupt_on_signals():  # Ctrl-C or kill PID: finished runs kept, tables written
        timing = sweep.execute(spec, scheduler=args.scheduler, n_workers=spec.workers, domain_base=args.domain_base,
                               log=tqdm.write, progress=progress, on_plan=on_plan,
                               resume_committed=args.resume_committed)
    if bar is not None:
        bar.close()
    timing["machine"] = machine_description()
    narrowed = bool(args.spec) and any(v is not None for v in (args.scenarios, args.methods, args.map_seeds,
                                                               args.seeds, args.seed_list))
    timing["scope"] = sweep.scope_label(spec) if narrowed else "whole spec"
    timing["finished_utc"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    timing_file = spec.out / "timing.json"
    if timing["runs_done"] or timing["maps_built"] or timing["runs_failed"]:
        previous = json.loads(timing_file.read_text()) if timing_file.exists() else None
        timing = sweep.accumulate_timing(previous, timing, resumes=narrowed or timing["runs_kept"] > 0)
        timing_file.write_text(json.dumps(timing, indent=1) + "\n")
    else:  # a resume with nothing to do keeps the measured timing
        print(f"[experiment] nothing run: {timing_file} kept")
    if narrowed:
        # a narrowed sweep of a spec: the spec's runs.csv and tables cover all of it that has run
        whole = make_spec(argparse.Namespace(**{**vars(args), "scenarios": None, "methods": None,
                                                "map_seeds": None, "seeds": None, "seed_list": None}))
        collected, missing = sweep.collect(whole)
        sweep.write_outputs(whole, collected)
        print(f"[experiment] {spec.name}: runs.csv and tables rewritten from {len(collected)} of "
              f"{len(whole.runs())} planned runs ({len(missing)} not run yet)")
    rows = read_csv(spec.out / "runs.csv")
    print((spec.out / "table.md").read_text() if rows else markdown_table([]))
    print(f"[experiment] {len(rows)} runs in runs.csv, {timing['runs_failed']} failed; {timing['runs_done']} runs done "
          f"in {timing['sweep_s']:.0f} s on {timing['slots']} slots ({timing['runs_per_core_hour']} runs per "
          f"core-hour) -> {spec.out}/runs.csv, table.md, timing.json")
    if timing["interrupted"]:
        return 130
    return 1 if timing["runs_failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
