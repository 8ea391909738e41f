"""The CI version of the paper's experiment (issue 8): the small tiny sites, through
scripts/run_experiment.py and the real graph (1 s cycles, see tiny_cycle.yaml).
Asserts the medium-rocks result over three seeds: the baseline gets stuck in every
one, NeRF replanning reaches the goal in most (measured: 2 of 3; one seed is not
enough, the outcome of a single seed on the 27 m approach flips with small
changes). The small-rocks result (lower true cost than the baseline) is NOT
asserted: the stereo costmap does not separate small rocks (docs/planning.md), so
it is not reliably achieved (README, "The experiment"); here we only check that
both runs finish and that replanning did re-plan."""
from __future__ import annotations

import subprocess
import sys

import pytest

from nerf_nav.experiment.aggregate import read_csv

pytestmark = pytest.mark.system


def test_quick_experiment_reproduces_the_papers_result(tmp_path, repo_root):
    out = tmp_path / "experiment"
    cmd = [sys.executable, str(repo_root / "scripts" / "run_experiment.py"), "--scenarios", "tiny",
           "--methods", "none", "krr_nerf", "--seed-list", "0", "1", "2", "--out", str(out),
           "--map-preset", "tiny", "--timeout-s", "600", "--jobs", "2",
           "--params", str(repo_root / "tests" / "system" / "tiny_cycle.yaml")]
    small = [sys.executable, str(repo_root / "scripts" / "run_experiment.py"), "--scenarios", "tiny_small_rocks",
             "--methods", "none", "krr_nerf", "--seed-list", "0", "--out", str(out), "--map-preset", "tiny",
             "--timeout-s", "600", "--jobs", "2", "--params", str(repo_root / "tests" / "system" / "tiny_cycle.yaml")]
    for c in (cmd, small):
        proc = subprocess.run(c, capture_output=True, text=True, timeout=1800)
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    rows = read_csv(out / "runs.csv")
    assert len(rows) == 8
    medium = {(r["method"], r["seed"]): r for r in rows if r["scenario"] == "tiny"}
    base = [medium[("none", s)] for s in (0, 1, 2)]
    ours = [medium[("krr_nerf", s)] for s in (0, 1, 2)]
    assert all(r["stuck"] == 1 and r["reached"] == 0 for r in base)
    assert sum(r["reached"] for r in ours) >= 2, [r["outcome"] for r in ours]
    rows_small = {r["method"]: r for r in rows if r["scenario"] == "tiny_small_rocks"}
    small_base, small_ours = rows_small["none"], rows_small["krr_nerf"]
    assert small_base["reached"] == 1 and small_base["replans"] == 0  # passable field, fixed plan
    assert small_ours["reached"] == 1 and small_ours["replans"] >= 1
    table = (out / "table.md").read_text()
    assert "| tiny | none | 3 | 0% | 100% |" in table
