"""The CI version of the paper's experiment (issue 8): one seed, the small tiny
sites, through scripts/run_experiment.py and the real graph. Asserts the
qualitative result: with medium rocks the baseline gets stuck where NeRF
replanning reaches the goal; with small rocks replanning drives a path of lower
true cost than the baseline."""
from __future__ import annotations

import subprocess
import sys

import pytest

from nerf_nav.experiment.aggregate import read_csv

pytestmark = pytest.mark.system


def test_quick_experiment_reproduces_the_papers_result(tmp_path, repo_root):
    out = tmp_path / "experiment"
    cmd = [sys.executable, str(repo_root / "scripts" / "run_experiment.py"), "--scenarios", "tiny",
           "tiny_small_rocks", "--methods", "none", "krr_nerf", "--seed-list", "0", "--out", str(out),
           "--map-preset", "tiny", "--timeout-s", "600"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    rows = {(r["scenario"], r["method"]): r for r in read_csv(out / "runs.csv")}
    assert len(rows) == 4
    medium_base, medium_ours = rows[("tiny", "none")], rows[("tiny", "krr_nerf")]
    assert medium_base["stuck"] == 1 and medium_base["reached"] == 0
    assert medium_ours["reached"] == 1 and medium_ours["stuck"] == 0
    small_base, small_ours = rows[("tiny_small_rocks", "none")], rows[("tiny_small_rocks", "krr_nerf")]
    assert small_ours["reached"] == 1
    assert small_ours["true_cost"] < small_base["true_cost"]
    assert small_ours["collisions"] <= small_base["collisions"]
    table = (out / "table.md").read_text()
    assert "| tiny | krr_nerf | 1 | 100% | 0% |" in table
