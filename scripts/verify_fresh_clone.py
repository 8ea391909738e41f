#!/usr/bin/env python3
"""The README's promise, measured: the two commands from fresh clones of HEAD.

  scripts/verify_fresh_clone.py [--test-runs 3] [--load] [--demo] [--out docs/results/fresh_clone.json]

Each test run clones the repository (`git clone . <tmp>/c`, so only committed work
counts) and runs `scripts/test.sh` in it, one run after the other; with --load a CPU
busy loop (`python -c 'while 1: pass'`) runs beside each, ended by pid. With --demo a
further fresh clone runs `scripts/demo.sh` beside the first test run (its map build and
mission are load too). The result file records the commit, each run's pytest counts and
times, and the demo's outcome; `scripts/write_results.py` puts it into README.md.
Exit status 0 only if every run was green and the demo reached its goal.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SUMMARY = re.compile(r"=+ (.*?) in ([\d.]+)s")


def git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True, check=True).stdout.strip()


def clone(commit: str) -> Path:
    """A fresh clone of the repository, checked out at `commit` (every run tests the same one)."""
    dest = Path(tempfile.mkdtemp(prefix="nerf_nav_fresh_")) / "c"
    subprocess.run(["git", "clone", "-q", str(REPO), str(dest)], check=True)
    subprocess.run(["git", "-C", str(dest), "checkout", "-q", commit], check=True)
    return dest


def pytest_counts(text: str) -> dict:
    """{passed, failed, errors, skipped, pytest_s} from pytest's last summary line."""
    lines = [m for m in SUMMARY.finditer(text)]
    if not lines:
        return {"passed": 0, "failed": 0, "errors": 0, "skipped": 0, "pytest_s": None}
    words, seconds = lines[-1].group(1), float(lines[-1].group(2))
    count = {k: int(n) for n, k in re.findall(r"(\d+) (passed|failed|errors?|skipped)", words)}
    return {"passed": count.get("passed", 0), "failed": count.get("failed", 0),
            "errors": count.get("errors", count.get("error", 0)), "skipped": count.get("skipped", 0),
            "pytest_s": seconds}


def start(cmd: list[str], cwd: Path, log: Path) -> subprocess.Popen:
    return subprocess.Popen(cmd, cwd=cwd, stdout=log.open("wb"), stderr=subprocess.STDOUT, start_new_session=True)


def end(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def failed_tests(text: str) -> list[str]:
    return sorted(set(re.findall(r"^(?:FAILED|ERROR) (\S+)", text, re.M)))


def demo_result(clone_dir: Path, rc: int, seconds: float) -> dict:
    summaries = sorted(clone_dir.glob("runs/**/summary.json"), key=lambda p: p.stat().st_mtime)
    out = {"rc": rc, "total_s": round(seconds)}
    if summaries:
        s = json.loads(summaries[-1].read_text())
        out.update({k: s.get(k) for k in ("outcome", "true_cost", "collisions", "distance_m", "time_s",
                                          "wall_s", "map_hash", "scenario", "method")})
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--test-runs", type=int, default=1)
    ap.add_argument("--load", action="store_true", help="a CPU busy loop beside each test run")
    ap.add_argument("--demo", action="store_true",
                    help="scripts/demo.sh in a fresh clone beside the first test run (alone with --test-runs 0)")
    ap.add_argument("--timeout-s", type=float, default=3600.0, help="per command")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "results" / "fresh_clone.json")
    args = ap.parse_args(argv)
    if git("status", "--porcelain", "--untracked-files=no"):
        print("[verify] the working tree has uncommitted changes; only the commit is cloned", flush=True)
    commit = git("rev-parse", "--short", "HEAD")
    result = {"commit": commit, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
              "cpus": os.cpu_count(), "load": "python -c 'while 1: pass'" if args.load else None,
              "test_runs": [], "demo": None}
    demo = None
    ok = True
    if args.demo:  # beside the first test run (alone with --test-runs 0)
        demo_dir = clone(commit)
        demo = (demo_dir, start(["bash", "scripts/demo.sh"], demo_dir, demo_dir.parent / "demo.log"), time.monotonic())
        print(f"[verify] demo started in {demo_dir}", flush=True)
    for k in range(args.test_runs):
        where = clone(commit)
        log = where.parent / "test.log"
        hog = subprocess.Popen([sys.executable, "-c", "while 1: pass"], start_new_session=True) if args.load else None
        t0 = time.monotonic()
        proc = start(["bash", "scripts/test.sh"], where, log)
        try:
            rc = proc.wait(timeout=args.timeout_s)
        except subprocess.TimeoutExpired:
            end(proc)
            rc = 124
        finally:
            if hog is not None:
                end(hog)
        text = log.read_text(errors="replace")
        run = {"run": k + 1, "rc": rc, "total_s": round(time.monotonic() - t0), **pytest_counts(text),
               "failures": failed_tests(text), "log": str(log)}
        ok &= rc == 0
        result["test_runs"].append(run)
        print(f"[verify] test run {k + 1}: rc {rc}, {run['passed']} passed, {run['failed']} failed, "
              f"{run['errors']} errors, {run['total_s']} s {run['failures']}", flush=True)
    if demo is not None:
        demo_dir, proc, t0 = demo
        try:
            rc = proc.wait(timeout=max(60.0, args.timeout_s - (time.monotonic() - t0)))
        except subprocess.TimeoutExpired:
            end(proc)
            rc = 124
        result["demo"] = demo_result(demo_dir, rc, time.monotonic() - t0)
        ok &= rc == 0 and result["demo"].get("outcome") == "reached"
        print(f"[verify] demo: {result['demo']}", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"[verify] wrote {args.out}", flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
