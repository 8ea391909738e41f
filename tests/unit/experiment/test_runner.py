"""A run task's process hygiene: the launcher dies with its worker, a retry stops a
previous attempt's launcher, a missing or changed map refuses the run."""
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from nerf_nav.experiment import runner
from nerf_nav.experiment.spec import RunJob

FAKE_LAUNCH = textwrap.dedent("""
    import signal, sys, time
    from pathlib import Path
    def stop(*_):
        Path(sys.argv[1], "stopped").write_text("SIGINT")
        sys.exit(130)
    signal.signal(signal.SIGINT, stop)
    Path(sys.argv[1], "started").write_text("1")
    time.sleep(60)
""")


def _wait_for(path: Path, timeout_s: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists():
            return True
        time.sleep(0.05)
    return False


def test_launcher_gets_sigint_when_its_worker_is_killed(tmp_path):
    script = tmp_path / "launch.py"
    script.write_text(FAKE_LAUNCH)
    worker = textwrap.dedent(f"""
        import subprocess, sys, time
        from nerf_nav.experiment import runner
        subprocess.Popen([sys.executable, {str(script)!r}, {str(tmp_path)!r}], preexec_fn=runner._die_with_parent)
        time.sleep(60)
    """)
    parent = subprocess.Popen([sys.executable, "-c", worker])
    try:
        assert _wait_for(tmp_path / "started")
        os.kill(parent.pid, signal.SIGKILL)  # the worker dies, as under the OOM killer
        parent.wait()
        assert _wait_for(tmp_path / "stopped"), "the launcher outlived its worker"
    finally:
        if parent.poll() is None:
            parent.kill()


def test_retry_stops_a_previous_attempts_launcher(tmp_path):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    script = tmp_path / "launch.py"
    script.write_text(FAKE_LAUNCH)
    orphan = subprocess.Popen([sys.executable, str(script), str(run_dir)])
    try:
        assert _wait_for(run_dir / "started")
        (run_dir / "launch.pid").write_text(f"{orphan.pid}\n")
        runner._stop_previous_attempt(run_dir)
        assert orphan.wait(timeout=5) == 130 and (run_dir / "stopped").read_text() == "SIGINT"
        assert not (run_dir / "launch.pid").exists()
    finally:
        if orphan.poll() is None:
            orphan.kill()
    # a pid file naming some other process (pid reused) is only removed
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        (run_dir / "launch.pid").write_text(f"{other.pid}\n")
        runner._stop_previous_attempt(run_dir)
        assert other.poll() is None and not (run_dir / "launch.pid").exists()
    finally:
        other.kill()
        other.wait()


def test_run_refuses_a_missing_or_changed_map(tmp_path):
    map_file = tmp_path / "site.nerfmap"
    map_file.write_bytes(b"map bytes")
    job = RunJob(site="site", set="report", method="none", seed=0, map_seed=None, map_key="site", map_path=map_file,
                 scenario_file=tmp_path / "site.yaml", run_dir=tmp_path / "runs" / "site_none_s0")
    info = {"map_hash": "abc", "file_sha256": runner.file_sha256(map_file)}
    map_file.write_bytes(b"another map")  # rebuilt after the sweep read its hash
    (job.run_dir / "bag").mkdir(parents=True)  # an interrupted attempt's bag ...
    (job.run_dir / "bag" / "metadata.yaml").write_text("partial")
    summary = runner.run_one(job, info)
    assert not (job.run_dir / "bag").exists()  # ... is cleared: the recorder refuses an existing directory
    assert summary["outcome"] == "failed" and "missing or changed" in summary["message"]
    assert json.loads((job.run_dir / "summary.json").read_text())["outcome"] == "failed"
    assert summary["params_sha256"] is None and summary["timeout_s"] == job.timeout_s  # what a resume compares
    assert not runner.finished_here(job.run_dir)
    assert summary["attempts"] == 1 and runner.run_one(job, info)["attempts"] == 2
