"""One experiment sweep, end to end (no rclpy in this process): plan, resume, run on the
cluster, gather runs.csv, the tables and the timing.

The plan is the spec's (site, map, seed, method) grid. A run finished in this checkout
on the same map hash is kept (resume); with `resume_committed`, so is a committed summary
of the same run (map hash, parameter file and time limit), for a sweep spread over
sessions or hosts; a map missing here is a build task; every other
run is a task. Every planned run has a row in runs.csv: its summary, or a failed row
(crashed, map build failed, worker died twice) that says why.
"""
from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import signal
import time
from pathlib import Path

from nerf_nav.experiment import engine, runner
from nerf_nav.experiment.aggregate import (FAILED, TERMINAL, aggregate, compare_table, markdown_table,
                                           row_from_summary, write_csv)
from nerf_nav.experiment.spec import MapJob, RunJob, Spec


def existing_map_infos(spec: Spec, map_info_fn=None) -> dict[str, dict]:
    """map_info of every map of the spec that exists in this checkout."""
    map_info_fn = map_info_fn or runner.map_info
    return {m.key: map_info_fn(m.path) for m in spec.maps() if m.path.exists()}


def plan(spec: Spec, infos: dict[str, dict], resume_committed: bool = False
         ) -> tuple[list[MapJob], list[RunJob], list[RunJob]]:
    """(maps to build, runs to do, runs kept from an earlier sweep in this checkout or, with
    `resume_committed`, from summaries committed on the same map, parameters and time limit)."""
    maps = [m for m in spec.maps() if m.key not in infos]
    todo, kept = [], []
    params_hashes: dict = {}  # one hash per parameter file, not per run
    for job in spec.runs():
        info = infos.get(job.map_key)
        if resume_committed and job.params not in params_hashes:
            params_hashes[job.params] = runner.params_sha256(job.params)
        if info is not None and (runner.finished_here(job.run_dir, info["map_hash"]) or (
                resume_committed and runner.committed_run_matches(
                    job.run_dir, info["map_hash"], params_hashes[job.params], job.timeout_s))):
            kept.append(job)
        else:
            todo.append(job)
    return maps, todo, kept


def failed_summary(job: RunJob, outcome: str, message: str, info: dict | None = None) -> dict:
    info = info or {}
    return {"scenario": job.site, "method": job.method, "seed": job.seed, "outcome": outcome, "reached": False,
            "stuck": False, "message": message, "set": job.set, "map_seed": job.map_seed,
            "map_hash": info.get("map_hash"), "map_train_seed": info.get("map_train_seed"),
            "map_build": info.get("map_build"), "scenario_file": runner._repo_relative(job.scenario_file)}


def job_row(job: RunJob, summary: dict) -> dict:
    return row_from_summary(summary, scenario=job.site, method=job.method, seed=job.seed, set=job.set,
                            map_seed=job.map_seed)


def execute(spec: Spec, scheduler: str | None = None, n_workers: int | None = None,
            domain_base: int = runner.domains.DEFAULT_BASE, log=print, progress=None, on_plan=None,
            map_fn=None, run_fn=None, map_info_fn=None, resume_committed: bool = False) -> dict:
    """Run the sweep; writes <out>/runs.csv, table.md, table.json. Returns the timing.

    map_fn(MapJob) -> map info, run_fn(RunJob, map info) -> summary and map_info_fn(path)
    default to the real ones (`runner`); tests pass stand-ins."""
    map_fn = map_fn or runner.ensure_map
    run_fn = run_fn or functools.partial(runner.run_one, domain_base=domain_base)
    t0 = time.monotonic()
    load_start = os.getloadavg()[0]
    for site in spec.sites:
        runner.ensure_scenario(site.scenario_file, site.generate)
    infos = existing_map_infos(spec, map_info_fn)
    maps, todo, kept = plan(spec, infos, resume_committed)
    n_workers = n_workers or spec.workers
    log(f"[experiment] {spec.name}: {len(spec.sites)} sites x {len(spec.methods)} methods x {len(spec.seeds)} seeds "
        f"x maps per site; {len(maps)} maps to build, {len(todo)} runs to do, {len(kept)} finished runs kept; "
        f"{'LocalCluster of ' + str(n_workers) + ' workers' if scheduler is None else 'scheduler ' + scheduler}")
    if on_plan is not None:
        on_plan(maps, todo, kept)
    for job in todo:
        (job.run_dir / "attempts").unlink(missing_ok=True)
    summaries: dict[str, dict] = {}
    map_results: dict[str, dict] = dict(infos)
    map_builds: list[dict] = []
    failures = 0
    slots = 0
    interrupted = False
    t_sweep = time.monotonic()
    if maps or todo:
        with engine.open_client(scheduler, n_workers) as client:
            slots = engine.slots(client)

            def on_result(res: engine.TaskResult) -> None:
                nonlocal failures
                if res.kind == "map":
                    if res.ok:
                        map_results[res.key] = res.value
                        map_builds.append({"map": res.key, "built": res.value.get("built"),
                                           "build_s": res.value.get("build_s"), "map_hash": res.value["map_hash"],
                                           "host": res.value.get("host")})
                    else:
                        failures += 1
                        log(f"[experiment] map {res.key} FAILED: {res.error}")
                else:
                    job = res.job
                    if res.ok:
                        summary = res.value
                    else:
                        outcome = "failed" if res.killed else "error"
                        summary = failed_summary(job, outcome, res.error, map_results.get(job.map_key))
                        summary["attempts"] = engine.ALLOWED_FAILURES + 1 if res.killed else None
                        _write_if_not_terminal(job.run_dir / "summary.json", summary)
                    summaries[job.name] = summary
                    if summary.get("outcome") not in TERMINAL:
                        failures += 1
                        log(f"[experiment] {job.name}: {summary.get('outcome')}: "
                            f"{(summary.get('message') or '')[:300]} (see {job.run_dir / 'launch.log'})")
                if progress is not None:
                    progress(res, summaries.get(res.key))

            try:
                engine.run_sweep(client, maps, map_fn, todo, run_fn, map_of=lambda j: j.map_key, ready_maps=infos,
                                 on_result=on_result)
            except KeyboardInterrupt:  # Ctrl-C: the finished runs still make runs.csv and the tables
                interrupted = True
                log(f"[experiment] interrupted: {len(summaries)} of {len(todo)} runs finished, the rest not run")
    sweep_s = time.monotonic() - t_sweep
    for job in kept:
        summaries[job.name] = json.loads((job.run_dir / "summary.json").read_text())
    rows = [job_row(job, summaries[job.name]) for job in spec.runs() if job.name in summaries]
    write_outputs(spec, rows)
    done = [summaries[j.name] for j in todo if summaries.get(j.name, {}).get("outcome") in TERMINAL]
    timing = throughput(done, sweep_s, slots)
    timing.update(spec=spec.name, spec_file=str(spec.source) if spec.source else None,
                  scheduler=scheduler or f"LocalCluster({n_workers} workers x 1 thread)",
                  maps_built=map_builds, maps_s=round(sum(b["build_s"] or 0 for b in map_builds if b["built"]), 1),
                  runs_planned=len(spec.runs()), runs_kept=len(kept), runs_failed=failures,
                  runs_s=round(sweep_s, 1), total_driver_s=round(time.monotonic() - t0, 1),
                  interrupted=interrupted, host_cpus=os.cpu_count(),
                  load_avg_1min=[round(load_start, 2), round(os.getloadavg()[0], 2)])
    return timing


@contextlib.contextmanager
def interrupt_on_signals(signals=(signal.SIGINT, signal.SIGTERM)):
    """While the sweep runs, SIGINT and SIGTERM raise KeyboardInterrupt in the driver, so it stops
    submitting, keeps the finished runs and writes runs.csv and the tables (`execute`). Set explicitly
    because a driver started as a shell's background job inherits SIGINT ignored, and SIGTERM would
    otherwise end it before it writes anything. The previous handlers come back afterwards."""
    def interrupt(signum, _frame):
        raise KeyboardInterrupt(f"signal {signal.Signals(signum).name}")

    previous = {sig: signal.signal(sig, interrupt) for sig in signals}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def throughput(done: list[dict], sweep_s: float, slots: int) -> dict:
    """Runs per core-hour from the runs' own task times (one slot = one single-threaded
    worker = one core) and from the sweep's wall time (map builds and idle slots included)."""
    walls = [float(s["task_wall_s"]) for s in done if s.get("task_wall_s") is not None]
    per_run = sum(walls) / len(walls) if walls else math.nan
    return {"runs_done": len(done), "slots": slots, "sweep_s": round(sweep_s, 1),
            "run_task_s_mean": round(per_run, 2) if walls else None,
            "runs_per_core_hour": round(3600.0 / per_run, 1) if walls else None,
            "sweep_runs_per_core_hour": round(len(done) / (sweep_s / 3600.0 * slots), 1)
            if done and slots and sweep_s > 0 else None}


#: the fields of one sweep that timing.json's `pieces` keeps (a spec run in pieces: several narrowed
#: or resumed sweeps, each its own session or host)
PIECE_FIELDS = ("scope", "finished_utc", "runs_done", "runs_failed", "slots", "sweep_s", "maps_s", "run_task_s_mean",
                "runs_per_core_hour", "sweep_runs_per_core_hour", "machine", "load_avg_1min", "interrupted")


def scope_label(spec: Spec) -> str:
    """What part of a spec a narrowed sweep covered, e.g. 'generated_102_medium maps 0; 5 methods; 25 seeds'."""
    sites = ", ".join(f"{site.name} maps {' '.join('-' if k is None else str(k) for k in site.map_seeds)}" for site in spec.sites)
    return f"{sites}; {len(spec.methods)} methods; {len(spec.seeds)} seeds"


def accumulate_timing(previous: dict | None, timing: dict, resumes: bool) -> dict:
    """timing.json of a sweep: its own fields, plus `pieces`, every sweep whose runs the spec's results
    hold, with their sum (`pieces_sweep_s`, `pieces_runs_done`). A sweep that resumes (it was narrowed
    to part of the spec, or kept finished runs) adds itself to the previous file's pieces (an older
    file without pieces counts as one); a sweep of the whole spec from scratch starts them afresh."""
    def piece(t: dict) -> dict:
        return {k: t.get(k) for k in PIECE_FIELDS}

    pieces: list[dict] = []
    if resumes and previous:
        pieces = list(previous.get("pieces") or [piece(previous)])
    pieces.append(piece(timing))
    return {**timing, "pieces": pieces,
            "pieces_sweep_s": round(sum(p.get("sweep_s") or 0.0 for p in pieces), 1),
            "pieces_runs_done": sum(p.get("runs_done") or 0 for p in pieces)}


def measured_rate(timing: dict) -> float | None:
    """Runs per core-hour of a timing.json: this engine's field, or an older file's
    runs_done / (runs_s x jobs)."""
    if timing.get("runs_per_core_hour"):
        return float(timing["runs_per_core_hour"])
    if timing.get("runs_done") and timing.get("runs_s") and timing.get("jobs"):
        return timing["runs_done"] / (timing["runs_s"] / 3600.0 * timing["jobs"])
    return None


def projected_core_hours(todo_sites, task_s: dict, fallback_s_per_run: float | None) -> float | None:
    """Core-hours of the runs still to do, each named by its site: a run at its site's mean task
    time so far (`task_s`: site -> task seconds of its finished runs; a site's missions differ in
    length), at `fallback_s_per_run` where its site has none yet; None if that is needed and None."""
    total = 0.0
    for site in todo_sites:
        walls = task_s.get(site)
        per_run = sum(walls) / len(walls) if walls else fallback_s_per_run
        if per_run is None:
            return None
        total += per_run
    return total / 3600.0


def task_seconds_by_site(summaries) -> dict[str, list[float]]:
    """site -> `task_wall_s` of each run summary that records one."""
    out: dict[str, list[float]] = {}
    for s in summaries:
        if s.get("task_wall_s") is not None:
            out.setdefault(str(s.get("scenario")), []).append(float(s["task_wall_s"]))
    return out


def collect(spec: Spec) -> tuple[list[dict], list[RunJob]]:
    """(rows of the planned runs whose run directory holds a final summary, planned runs
    without one): the whole spec's table from summaries written by several narrowed or
    interrupted sweeps, in plan order. Final: a terminal outcome, or a failure the sweep
    recorded (`FAILED`, a row that says why); an interrupted or unfinished run is missing."""
    rows, missing = [], []
    for job in spec.runs():
        summary = runner.read_summary(job.run_dir)
        if summary is not None and summary.get("outcome") in TERMINAL + FAILED:
            rows.append(row_from_summary(summary))
        else:
            missing.append(job)
    return rows, missing


def write_outputs(spec: Spec, rows: list[dict]) -> None:
    spec.out.mkdir(parents=True, exist_ok=True)
    write_csv(rows, spec.out / "runs.csv")
    write_tables(spec, rows)


def write_tables(spec: Spec, rows: list[dict]) -> None:
    """table.json (aggregate + comparisons) and table.md from runs.csv's rows."""
    out = spec.out
    table = aggregate(rows)
    comparisons = compare_table(rows)
    (out / "table.json").write_text(json.dumps({"spec": spec.name, "table": table, "comparisons": comparisons},
                                               indent=1, default=_json_default) + "\n")
    (out / "table.md").write_text(markdown_table(table, comparisons))


def _json_default(value):
    return str(value)


def _write_if_not_terminal(path: Path, summary: dict) -> None:
    """A failed task's summary, unless the run did write a terminal one (kept)."""
    try:
        if json.loads(path.read_text()).get("outcome") in TERMINAL:
            return
    except (FileNotFoundError, json.JSONDecodeError):
        pass
    path.parent.mkdir(parents=True, exist_ok=True)
    runner._write_json(path, summary)
