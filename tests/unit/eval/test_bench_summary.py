"""scripts/bench.py lists the perception benchmarks it does not run, with their result files."""
import sys

from nerf_nav.paths import REPO_ROOT


def _bench():
    sys.path.insert(0, str(REPO_ROOT / "scripts"))
    try:
        import bench
    finally:
        sys.path.remove(str(REPO_ROOT / "scripts"))
    return bench


def test_perception_benches_are_listed_with_their_result_files(tmp_path):
    bench = _bench()
    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "results" / "lethal_rule.json").write_text("{}")
    lines = bench.perception_benches(tmp_path)
    assert [line.split()[0] for line in lines] == ["bench_perception.py", "bench_fusion.py", "bench_lethal_rule.py",
                                                  "bench_rock_model.py"]
    assert lines[2].endswith("(present)") and "missing: run the script" in lines[0]
    for script, _ in bench.PERCEPTION_BENCHES:  # every listed script exists
        assert (REPO_ROOT / "scripts" / script).is_file()
