"""scripts/bench_planning.py --out writes the tables and figures the docs are generated from
(a smoke test of the CLI on the KRR bench only; no timing is asserted)."""
import json
import sys

from nerf_nav.eval import report
from nerf_nav.paths import REPO_ROOT


def test_bench_planning_out_feeds_the_generated_sections(tmp_path, capsys):
    sys.path.insert(0, str(REPO_ROOT / "scripts"))
    try:
        import bench_planning
    finally:
        sys.path.remove(str(REPO_ROOT / "scripts"))
    out = tmp_path / "docs" / "results" / "bench_planning.json"
    assert bench_planning.main(["--quick", "--skip", "stereo", "astar", "clusters", "--out", str(out)]) == 0
    data = json.loads(out.read_text())
    assert set(data["tables"]) == {"krr"} and data["figures"]["krr_update_ms"] > 0
    assert "--skip stereo astar clusters" in data["command"] and len(data["load_avg_1min"]) == 2
    section = report.render("bench_planning_krr", tmp_path)
    assert "| 2000 | 49950 | 100 |" in section and "## " not in section
    summary = report.render("bench_planning_summary", tmp_path)
    assert "KRR update" in summary and "n/a" in summary  # the skipped benches are said to be missing
    assert "no `astar` table" in report.render("bench_planning_astar", tmp_path)
