"""The CI version of the paper's experiment (issue 8): one seed, the small tiny
sites, through scripts/run_experiment.py and the real graph (1 s cycles, see
tiny_cycle.yaml). Asserts the medium-rocks result: the baseline gets stuck where
NeRF replanning reaches the goal. The small-rocks result (lower true cost than the
baseline) is NOT asserted: the full experiment shows it is not reliably achieved
yet (README, "The experiment"); here we only check that both runs finish and that
replanning did re-plan."""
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
           "--map-preset", "tiny", "--timeout-s", "600",
           "--params", str(repo_root / "tests" / "system" / "tiny_cycle.yaml")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    rows = {(r["scenario"], r["method"]): r for r in read_csv(out / "runs.csv")}
    assert len(rows) == 4
    medium_base, medium_ours = rows[("tiny", "none")], rows[("tiny", "krr_nerf")]
    assert medium_base["stuck"] == 1 and medium_base["reached"] == 0
    assert medium_ours["reached"] == 1 and medium_ours["stuck"] == 0
    small_base, small_ours = rows[("tiny_small_rocks", "none")], rows[("tiny_small_rocks", "krr_nerf")]
    assert small_base["reached"] == 1 and small_base["replans"] == 0  # passable field, fixed plan
    assert small_ours["reached"] == 1 and small_ours["replans"] >= 1
    table = (out / "table.md").read_text()
    assert "| tiny | krr_nerf | 1 | 100% | 0% |" in table
