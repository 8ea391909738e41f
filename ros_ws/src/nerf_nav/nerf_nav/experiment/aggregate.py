"""Per-run rows and the aggregate table of an experiment (method.md section 8).

A row is one launcher run (its summary.json, plus the map it ran on and how the
sweep ran it); the table groups rows by (scenario, method) with success/stuck rates
(Wilson 95 % intervals) and mean +- std of the metrics, the way the paper's Table 1
reports them (the paper: mean of 3 runs, no std), and a second table compares every
method with the baselines over the same (site, map, seed) pairs (`stats`).
A run that did not end in a terminal outcome (crashed, killed twice) keeps its row
in runs.csv with that outcome and is counted as failed, not in the rates. A run that
ended because the planner proved the goal unreachable on its map (`rejected_goal`) is a
terminal outcome of the method: in the rates, as not reached and not stuck.
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from nerf_nav.experiment import stats

#: The CSV columns: the run's metrics first, then the map it ran on (hash, training seed,
#: build config as JSON) and how the sweep ran it.
COLUMNS = ("scenario", "method", "seed", "reached", "stuck", "true_cost", "perceived_cost", "collisions",
           "field_collisions", "time_s", "distance_m", "replans", "cycle_p95_ms", "cycle_p50_ms", "outcome", "wall_s",
           "set", "map_seed", "map_hash", "map_train_seed", "map_build", "scenario_file", "domain_id",
           "worker", "attempts", "exit_code", "message")
TERMINAL = ("reached", "stuck", "timeout", "rejected_goal")
#: outcomes of runs that failed for good (worker died twice, launcher crashed, map failed):
#: rows that say why, never results
FAILED = ("failed", "error", "crashed")
METRICS = ("true_cost", "perceived_cost", "collisions", "field_collisions", "time_s", "distance_m", "replans", "cycle_p95_ms")
#: Also averaged over the runs that reached the goal only: a run stuck or timed out early
#: drove less, so its low cost would flatter the all-runs mean.
REACHED_METRICS = ("true_cost", "collisions", "field_collisions", "distance_m")


def row_from_summary(summary: dict, **extra) -> dict:
    """One CSV row from a launcher summary.json (`extra` fills or overrides columns)."""
    row = {c: summary.get(c) for c in COLUMNS}
    row.update({k: v for k, v in extra.items() if k in COLUMNS})
    row["reached"] = int(bool(summary.get("reached")))
    row["stuck"] = int(bool(summary.get("stuck")))
    if isinstance(row.get("map_build"), dict):
        row["map_build"] = json.dumps(row["map_build"], sort_keys=True)
    return row


def write_csv(rows: list[dict], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        for row in sorted(rows, key=lambda r: (r["scenario"], str(r.get("map_seed") or ""), r["method"], r["seed"])):
            writer.writerow({k: _fmt(row.get(k)) for k in COLUMNS})


def read_csv(path: Path) -> list[dict]:
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        for key in ("seed", "reached", "stuck", "collisions", "replans"):
            row[key] = int(float(row[key])) if row.get(key) not in (None, "") else 0
        # a runs.csv from before field collisions were counted: unknown, not 0
        row["field_collisions"] = float(row["field_collisions"]) if row.get("field_collisions") not in (None, "") \
            else math.nan
        for key in ("map_seed", "map_train_seed", "domain_id", "attempts", "exit_code"):
            row[key] = int(float(row[key])) if row.get(key) not in (None, "") else None
        for key in ("true_cost", "perceived_cost", "time_s", "distance_m", "cycle_p95_ms", "cycle_p50_ms", "wall_s"):
            row[key] = float(row[key]) if row.get(key) not in (None, "", "nan") else math.nan
    return rows


def _fmt(value):
    if isinstance(value, float):
        return f"{value:.4f}" if math.isfinite(value) else "nan"
    if isinstance(value, (dict, list)):
        return json.dumps(value, sort_keys=True)
    return value


def terminal(rows: list[dict]) -> list[dict]:
    """The rows of runs that ended as reached, stuck or timeout."""
    return [r for r in rows if r.get("outcome") in TERMINAL]


def aggregate(rows: list[dict]) -> list[dict]:
    """One dict per (scenario, method): n, success_rate (+ Wilson 95 % interval), stuck_rate,
    maps, failed (non-terminal runs, not in n), <metric>_mean / _std."""
    groups: dict[tuple[str, str], list[dict]] = {}
    failed: dict[tuple[str, str], int] = {}
    for row in rows:
        key = (row["scenario"], row["method"])
        if row.get("outcome") in TERMINAL:
            groups.setdefault(key, []).append(row)
        else:
            failed[key] = failed.get(key, 0) + 1
    for key in failed:
        groups.setdefault(key, [])
    table = []
    for (scenario, method), members in sorted(groups.items()):
        n, k = len(members), sum(int(m["reached"]) for m in members)
        low, high = stats.wilson_interval(k, n)
        entry = {"scenario": scenario, "method": method, "set": _set_of(members), "n": n, "reached": k,
                 "success_rate": k / n if n else math.nan, "success_ci_low": low, "success_ci_high": high,
                 "stuck_rate": float(np.mean([m["stuck"] for m in members])) if n else math.nan,
                 "maps": len({str(m.get("map_seed") or "") for m in members}),
                 "map_hashes": sorted({m["map_hash"] for m in members if m.get("map_hash")}),
                 "failed": failed.get((scenario, method), 0)}
        for metric in METRICS:
            values = np.array([_num(m.get(metric)) for m in members], dtype=float)
            values = values[np.isfinite(values)]
            entry[f"{metric}_mean"] = float(values.mean()) if values.size else math.nan
            entry[f"{metric}_std"] = float(values.std(ddof=1)) if values.size > 1 else 0.0
        reached = [m for m in members if m["reached"]]
        for metric in REACHED_METRICS:
            values = np.array([_num(m.get(metric)) for m in reached], dtype=float)
            values = values[np.isfinite(values)]
            entry[f"{metric}_reached_mean"] = float(values.mean()) if values.size else math.nan
            entry[f"{metric}_reached_std"] = float(values.std(ddof=1)) if values.size > 1 else 0.0
        table.append(entry)
    return table


def _num(value) -> float:
    return math.nan if value in (None, "") else float(value)


def _set_of(members: list[dict]) -> str:
    sets = sorted({m.get("set") or "" for m in members} - {""})
    return "/".join(sets)


def comparison_groups(rows: list[dict]) -> dict[str, list[dict]]:
    """Per site, plus every spec set (tune, report) pooled over its sites when it has several."""
    rows = terminal(rows)
    groups: dict[str, list[dict]] = {}
    for row in rows:
        groups.setdefault(row["scenario"], []).append(row)
    by_set: dict[str, list[dict]] = {}
    for row in rows:
        if row.get("set"):
            by_set.setdefault(row["set"], []).append(row)
    for name, members in sorted(by_set.items()):
        if len({r["scenario"] for r in members}) > 1:
            groups[f"all {name} sites"] = members
    return groups


def compare_table(rows: list[dict]) -> list[dict]:
    """Every method vs `none` and vs `krr_position` per group (see `stats.compare`)."""
    return [c.as_dict() for c in stats.comparisons(terminal(rows), groups=comparison_groups(rows))]


def _pct(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{100 * x:.0f}%"


def _diff(d: dict, digits: int, count: bool = False) -> str:
    """A paired difference: mean [interval]; with its pair count when there is no interval
    (fewer than stats.MIN_PAIRS_INTERVAL pairs) or when `count` (a subset of the pairs)."""
    if not math.isfinite(d["mean"]):
        return "n/a"
    if not math.isfinite(d["low"]):
        return f"{d['mean']:+.{digits}f} (n={d['n']})"
    n = f" (n={d['n']})" if count else ""
    return f"{d['mean']:+.{digits}f} [{d['low']:+.{digits}f}, {d['high']:+.{digits}f}]{n}"


def markdown_table(table: list[dict], comparisons: list[dict] | None = None) -> str:
    """The headline table as Markdown (mean +- std over seeds and maps; success with its
    Wilson 95 % interval) and, when given, the paired comparisons."""
    head = ("| scenario | method | n | success | stuck | success 95% CI | maps | failed | true cost | "
            "perceived cost | collisions | field collisions | time [s] | distance [m] | replans | cycle p95 [ms] | "
            "true cost, reached | collisions, reached | field collisions, reached | distance, reached [m] |")
    lines = [head, "|" + "---|" * 20]
    for e in table:
        def ms(metric, digits=1):  # n/a: no run has the value (e.g. "reached" columns when none reached)
            mean, std = e[metric + '_mean'], e[metric + '_std']
            return "n/a" if not math.isfinite(mean) else f"{mean:.{digits}f} ± {std:.{digits}f}"
        ci = "n/a" if not e["n"] else f"{100 * e['success_ci_low']:.0f}-{100 * e['success_ci_high']:.0f}%"
        lines.append(f"| {e['scenario']} | {e['method']} | {e['n']} | {_pct(e['success_rate'])} | "
                     f"{_pct(e['stuck_rate'])} | {ci} | {e['maps']} | {e['failed']} | {ms('true_cost', 2)} | "
                     f"{ms('perceived_cost', 2)} | {ms('collisions')} | {ms('field_collisions')} | {ms('time_s')} | "
                     f"{ms('distance_m')} | {ms('replans')} | {ms('cycle_p95_ms', 0)} | {ms('true_cost_reached', 2)} | "
                     f"{ms('collisions_reached')} | {ms('field_collisions_reached')} | {ms('distance_m_reached')} |")
    if comparisons:
        lines += ["", comparison_markdown(comparisons)]
    return "\n".join(lines) + "\n"


def comparison_markdown(comparisons: list[dict]) -> str:
    """Paired differences (method - baseline) over the same (site, map, seed) pairs."""
    lines = [f"Paired comparisons (method - baseline over the same site, map and seed): reached counts with "
             f"McNemar's exact p; mean differences with {100 * stats.CONFIDENCE:.0f}% paired bootstrap intervals "
             f"(BCa, {stats.N_RESAMPLES} resamples, seeded; with fewer than {stats.MIN_PAIRS_INTERVAL} pairs the "
             f"mean alone, with its count n); \"both reached\" = over the n pairs where both runs reached the goal; "
             f"significant = p < {stats.ALPHA} or an interval "
             f"without 0, per comparison (no correction for the number of comparisons).", "",
             "| group | method | vs | pairs | reached (method / vs) | McNemar p | Δ true cost | Δ distance [m] | "
             "Δ true cost, both reached | significant |", "|" + "---|" * 10]
    for c in comparisons:
        lines.append(f"| {c['group']} | {c['method']} | {c['baseline']} | {c['n_pairs']} | "
                     f"{c['reached_method']} / {c['reached_baseline']} | {c['reached_p']:.3g} | "
                     f"{_diff(c['true_cost'], 2)} | {_diff(c['distance_m'], 1)} | "
                     f"{_diff(c['true_cost_reached'], 2, count=True)} | {', '.join(c['significant']) or '-'} |")
    return "\n".join(lines) + "\n"


def load_rows(runs_dir: Path) -> list[dict]:
    """Rows of every finished run below runs_dir (<run>/summary.json)."""
    rows = []
    for summary_file in sorted(Path(runs_dir).glob("*/summary.json")):
        summary = json.loads(summary_file.read_text())
        if summary.get("outcome") in TERMINAL:
            rows.append(row_from_summary(summary))
    return rows


def wall_time_groups(runs: list[dict]) -> list[dict]:
    """scripts/bench_mission.py's medians: per (site, profile), over the runs that have a wall time, the
    median and maximum wall time, the median frames, wall time per frame and cycle p95, and the outcomes."""
    out = []
    for site, profile in sorted({(r["site"], r["profile"]) for r in runs}):
        members = [r for r in runs if (r["site"], r["profile"]) == (site, profile) and r.get("wall_s") is not None]
        if not members:
            continue
        walls = [r["wall_s"] for r in members]
        out.append({"site": site, "profile": profile, "runs": len(members),
                    "outcomes": sorted(r["outcome"] for r in members),
                    "wall_median_s": float(np.median(walls)), "wall_max_s": float(max(walls)),
                    "frames_median": float(np.median([r["frames"] for r in members])),
                    "wall_per_frame_ms": 1000.0 * float(np.median([r["wall_s"] / max(1, r["frames"])
                                                                   for r in members])),
                    "cycle_p95_ms_median": float(np.median([r["cycle_p95_ms"] for r in members])),
                    "load_1min_before_max": max(r["load_1min_before"] for r in members)})
    return out
