"""Per-run rows and the aggregate table of an experiment (method.md section 8).

A row is one launcher run (its summary.json); the table groups rows by
(scenario, method) with success/stuck rates and mean +- std of the metrics, the
way the paper's Table 1 reports them (the paper: mean of 3 runs, no std).
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

#: The CSV columns (issue 8 requires at least these, in this order).
COLUMNS = ("scenario", "method", "seed", "reached", "stuck", "true_cost", "perceived_cost", "collisions",
           "time_s", "distance_m", "replans", "cycle_p95_ms", "cycle_p50_ms", "outcome", "wall_s")
METRICS = ("true_cost", "perceived_cost", "collisions", "time_s", "distance_m", "replans", "cycle_p95_ms")
#: Also averaged over the runs that reached the goal only: a run stuck or timed out early
#: drove less, so its low cost would flatter the all-runs mean.
REACHED_METRICS = ("true_cost", "collisions", "distance_m")


def row_from_summary(summary: dict) -> dict:
    """One CSV row from a launcher summary.json."""
    row = {c: summary.get(c) for c in COLUMNS}
    row["reached"] = int(bool(summary.get("reached")))
    row["stuck"] = int(bool(summary.get("stuck")))
    return row


def write_csv(rows: list[dict], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        for row in sorted(rows, key=lambda r: (r["scenario"], r["method"], r["seed"])):
            writer.writerow({k: _fmt(row.get(k)) for k in COLUMNS})


def read_csv(path: Path) -> list[dict]:
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        for key in ("seed", "reached", "stuck", "collisions", "replans"):
            row[key] = int(float(row[key])) if row.get(key) not in (None, "") else 0
        for key in ("true_cost", "perceived_cost", "time_s", "distance_m", "cycle_p95_ms", "cycle_p50_ms", "wall_s"):
            row[key] = float(row[key]) if row.get(key) not in (None, "", "nan") else math.nan
    return rows


def _fmt(value):
    if isinstance(value, float):
        return f"{value:.4f}" if math.isfinite(value) else "nan"
    return value


def aggregate(rows: list[dict]) -> list[dict]:
    """One dict per (scenario, method): n, success_rate, stuck_rate, <metric>_mean / _std."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for row in rows:
        groups.setdefault((row["scenario"], row["method"]), []).append(row)
    table = []
    for (scenario, method), members in sorted(groups.items()):
        entry = {"scenario": scenario, "method": method, "n": len(members),
                 "success_rate": float(np.mean([m["reached"] for m in members])),
                 "stuck_rate": float(np.mean([m["stuck"] for m in members]))}
        for metric in METRICS:
            values = np.array([float(m[metric]) for m in members], dtype=float)
            values = values[np.isfinite(values)]
            entry[f"{metric}_mean"] = float(values.mean()) if values.size else math.nan
            entry[f"{metric}_std"] = float(values.std(ddof=1)) if values.size > 1 else 0.0
        reached = [m for m in members if m["reached"]]
        for metric in REACHED_METRICS:
            values = np.array([float(m[metric]) for m in reached], dtype=float)
            values = values[np.isfinite(values)]
            entry[f"{metric}_reached_mean"] = float(values.mean()) if values.size else math.nan
            entry[f"{metric}_reached_std"] = float(values.std(ddof=1)) if values.size > 1 else 0.0
        table.append(entry)
    return table


def markdown_table(table: list[dict]) -> str:
    """The headline table as Markdown (mean +- std over seeds)."""
    head = ("| scenario | method | n | success | stuck | true cost | perceived cost | collisions | time [s] | "
            "distance [m] | replans | cycle p95 [ms] | true cost, reached | collisions, reached | "
            "distance, reached [m] |")
    lines = [head, "|" + "---|" * 15]
    for e in table:
        def ms(metric, digits=1):
            return f"{e[metric + '_mean']:.{digits}f} ± {e[metric + '_std']:.{digits}f}"
        lines.append(f"| {e['scenario']} | {e['method']} | {e['n']} | {100 * e['success_rate']:.0f}% | "
                     f"{100 * e['stuck_rate']:.0f}% | {ms('true_cost', 2)} | {ms('perceived_cost', 2)} | "
                     f"{ms('collisions')} | {ms('time_s')} | {ms('distance_m')} | {ms('replans')} | "
                     f"{ms('cycle_p95_ms', 0)} | {ms('true_cost_reached', 2)} | {ms('collisions_reached')} | "
                     f"{ms('distance_m_reached')} |")
    return "\n".join(lines) + "\n"


def load_rows(runs_dir: Path) -> list[dict]:
    """Rows of every finished run below runs_dir (<run>/summary.json)."""
    rows = []
    for summary_file in sorted(Path(runs_dir).glob("*/summary.json")):
        summary = json.loads(summary_file.read_text())
        if summary.get("outcome") in ("reached", "stuck", "timeout"):
            rows.append(row_from_summary(summary))
    return rows
