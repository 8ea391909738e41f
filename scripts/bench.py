#!/usr/bin/env python3
"""All of nerf-nav's benchmarks in one table. Figures, not assertions.

  scripts/bench.py [--quick] [--results docs/results/experiment]

Runs the per-part benchmarks (each also runs on its own):
  scripts/bench_sim.py       renderer: stereo pair + depth per frame, aerial capture
  scripts/bench_planning.py  stereo costmap per frame, KRR update, A* vs grid size with the
                             ratio against a plain heapq A* (the reference implementation)
  scripts/bench_nerf.py      NeRF training step, view render, feature throughput
and prints the planning-cycle latency of the graph (sensor frame -> /cmd_vel_stamped,
p50/p95 per scenario and method) from an experiment's runs.csv.

The perception benchmarks render hundreds of stereo frames on every site and take tens
of minutes each, so they run on their own and write result files (which the docs'
generated sections read); this script lists them and whether their files are there:
  scripts/bench_perception.py   field vs open-ground AUC by range, lethal precision/recall
  scripts/bench_fusion.py       the fused local map's AUC gain over a single frame
  scripts/bench_lethal_rule.py  the fused lethal rule's grid: precision, recall, false marks
"""
from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np

from nerf_nav.experiment.aggregate import read_csv
from nerf_nav.paths import REPO_ROOT


def run(script: str, args: list[str]) -> int:
    print(f"\n=== {script} {' '.join(args)}", flush=True)
    return subprocess.run([sys.executable, str(REPO_ROOT / "scripts" / script), *args]).returncode


def cycle_latency(results: Path) -> None:
    csv_path = results / "runs.csv"
    print(f"\n=== planning cycle latency of the graph (sensor frame -> /cmd_vel_stamped), {csv_path}")
    if not csv_path.exists():
        print("no experiment results: run scripts/run_experiment.py first")
        return
    rows = read_csv(csv_path)
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["method"]), []).append(r)
    print(f"{'scenario':>14} {'method':>13} {'runs':>5} {'p50 [ms]':>9} {'p95 [ms]':>9}")
    for (scenario, method), members in sorted(groups.items()):
        p50 = np.nanmedian([m["cycle_p50_ms"] for m in members])
        p95 = np.nanmedian([m["cycle_p95_ms"] for m in members])
        print(f"{scenario:>14} {method:>13} {len(members):>5} {p50:>9.0f} {p95:>9.0f}")


#: the perception benchmarks (script, its default result file), run on their own (module docstring)
PERCEPTION_BENCHES = (("bench_perception.py", "docs/results/perception.json"),
                      ("bench_fusion.py", "docs/results/perception_fusion.json"),
                      ("bench_lethal_rule.py", "docs/results/lethal_rule.json"),
                      ("bench_rock_model.py", "docs/results/rock_model.json"))


def perception_benches(root: Path = REPO_ROOT) -> list[str]:
    """One line per perception benchmark: its script and whether its result file is committed."""
    return [f"{script:<22} {rel} ({'present' if (root / rel).is_file() else 'missing: run the script'})"
            for script, rel in PERCEPTION_BENCHES]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer frames, no aerial capture, no slow references")
    ap.add_argument("--results", type=Path, default=REPO_ROOT / "docs" / "results" / "experiment")
    args = ap.parse_args(argv)
    codes = [
        run("bench_sim.py", ["--frames", "10", "--aerial", "0"] if args.quick else []),
        run("bench_planning.py", ["--quick"] if args.quick else []),
        run("bench_nerf.py", ["--steps", "3"] if args.quick else []),
    ]
    cycle_latency(args.results)
    print("\n=== perception benchmarks (tens of minutes each; run on their own)")
    print("\n".join(perception_benches()))
    return max(codes)


if __name__ == "__main__":
    sys.exit(main())
