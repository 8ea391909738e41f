"""What one experiment task does on a worker (no rclpy in this process).

* `ensure_map(job)`: build a site's NeRF map with scripts/build_map.py if it is missing
  (seeded, a fixed torch thread count; `nerf_nav.launch.maps.ensure_map`, the one the
  launcher uses too), then `map_info` of the file;
* `run_one(job, info)`: one `scripts/launch.py` run in lockstep, in a ROS domain leased
  for this host (`domains.lease`) with localhost discovery, writing its run directory
  (summary.json + launch.log); the summary gets the map's hash, training seed and build
  config and how the sweep ran it.
A run task runs launch.py with a parent-death signal (SIGINT: it stops its graph and
closes its bag), so a killed worker leaves no graph behind, and a retry first stops a
previous attempt's launcher that is still running on this host.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

from nerf_nav.experiment import domains
from nerf_nav.experiment.aggregate import TERMINAL
from nerf_nav.experiment.spec import MapJob, RunJob
from nerf_nav.launch import maps
from nerf_nav.paths import REPO_ROOT

#: Added to --timeout-s for the graph's start-up and shutdown before a run is killed.
RUN_MARGIN_S = 300.0


def read_summary(run_dir: Path) -> dict | None:
    """A run directory's summary.json; None when missing or half-written (a run killed while
    writing it: do it again)."""
    try:
        return json.loads((run_dir / "summary.json").read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None


def finished_here(run_dir: Path, map_hash: str | None = None) -> bool:
    """A run this checkout finished: a terminal summary plus its (uncommitted) launch log,
    on the map `map_hash` when given (a rebuilt map re-runs its runs)."""
    data = read_summary(run_dir) if (run_dir / "launch.log").exists() else None
    if data is None or data.get("outcome") not in TERMINAL:
        return False
    return map_hash is None or data.get("map_hash") == map_hash


def committed_run_matches(run_dir: Path, map_hash: str, params_sha256: str | None, timeout_s: float) -> bool:
    """A terminal summary (committed or not; no launch log needed) of this very run: same map
    hash, same parameter override file (sha256; None: no override) and same time limit. What
    `--resume-committed` keeps, so a sweep spread over sessions or hosts resumes from the
    summaries committed along the way. Summaries written before these fields existed match
    nothing here."""
    data = read_summary(run_dir)
    if data is None or data.get("outcome") not in TERMINAL or "params_sha256" not in data or "timeout_s" not in data:
        return False
    return (data.get("map_hash") == map_hash and data.get("params_sha256") == params_sha256
            and float(data["timeout_s"]) == float(timeout_s))


def params_sha256(path: Path | None) -> str | None:
    """sha256 of a parameter override file (None without one)."""
    return None if path is None else file_sha256(path)


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def map_info(path: Path) -> dict:
    """Hash, training seed and build config of a map file (loads it: torch)."""
    from nerf_nav.nerf.map import NerfMap

    nmap = NerfMap.load(path, device="cpu")
    meta = nmap.metadata
    train_config = meta.get("train_config") or {}
    metrics_file = path.with_suffix(".metrics.json")
    # the map file's own build record (maps built before it existed: the training config)
    build = dict(meta.get("build") or {"train_config": train_config})
    build.update(capture_hash=meta.get("capture_hash"), scenario_seed=meta.get("seed"))
    if metrics_file.exists():
        metrics = json.loads(metrics_file.read_text())
        build.update({k: metrics.get(k) for k in ("preset", "train_steps", "train_s", "cpu", "torch")})
    train_seed = meta.get("train_seed", train_config.get("seed"))
    return {"map_path": str(path), "map_hash": nmap.map_hash, "map_train_seed": train_seed,
            "map_build": build, "file_sha256": file_sha256(path)}


def ensure_scenario(scenario_file: Path, generate: tuple | None) -> Path:
    """A generated site's YAML, made by scripts/make_scenario.py when this host lacks it."""
    if scenario_file.exists() or generate is None:
        return scenario_file
    seed, rocks = generate
    with maps.file_lock(scenario_file.with_suffix(".lock")):
        if not scenario_file.exists():
            cmd = [sys.executable, str(REPO_ROOT / "scripts" / "make_scenario.py"), "--seed", str(seed),
                   "--rocks", rocks, "--out", str(scenario_file)]
            subprocess.run(cmd, check=True, capture_output=True, text=True)
    return scenario_file


def build_map_command(job: MapJob) -> list[str]:
    return maps.build_map_command(job.scenario_file, job.path, job.preset, capture_dir=job.capture_dir, quiet=True,
                                  seed=job.map_seed, threads=job.threads, steps=job.steps,
                                  detail_fraction=job.detail_fraction)


def ensure_map(job: MapJob) -> dict:
    """The map of `job`, built here if missing (`nerf_nav.launch.maps.ensure_map`, under the
    map's lock); its `map_info` plus the build's wall time."""
    ensure_scenario(job.scenario_file, job.generate)
    t0 = time.monotonic()
    log_path = job.path.with_name(job.path.stem + ".build.log")
    try:
        built = maps.ensure_map(job.path, build_map_command(job), log_path=log_path, env=_thread_env(job.threads),
                                lock=True)
    except maps.MapBuildError as exc:
        raise RuntimeError(f"map build failed for {job.key} (exit {exc.code}, log {log_path}):\n"
                           f"{exc.log_tail(15)}") from None
    info = map_info(job.path)
    info.update(built=built, build_s=round(time.monotonic() - t0, 1), host=socket.gethostname())
    return info


def launch_command(job: RunJob, domain_id: int) -> list[str]:
    cmd = [sys.executable, str(REPO_ROOT / "scripts" / "launch.py"), "--scenario", str(job.scenario_file),
           "--method", job.method, "--seed", str(job.seed), "--map", str(job.map_path),
           "--run-dir", str(job.run_dir), "--domain-id", str(domain_id), "--timeout-s", str(job.timeout_s),
           "--quiet"]
    cmd += ["--record", str(job.run_dir / "bag")] if job.record else ["--no-record"]
    if job.params is not None:
        cmd += ["--params", str(job.params)]
    return cmd


def run_one(job: RunJob, info: dict, domain_base: int = domains.DEFAULT_BASE,
            domain_span: int = domains.DEFAULT_SPAN) -> dict:
    """One launcher run; returns its summary (outcome `crashed` when it wrote none)."""
    ensure_scenario(job.scenario_file, job.generate)
    run_dir = job.run_dir
    run_dir.mkdir(parents=True, exist_ok=True)
    attempts = _count_attempt(run_dir)
    _stop_previous_attempt(run_dir)
    # an earlier attempt's (partial) bag: the recorder refuses a directory that exists
    shutil.rmtree(run_dir / "bag", ignore_errors=True)
    summary_file = run_dir / "summary.json"
    summary_file.unlink(missing_ok=True)  # a committed or stale summary must not stand in for this run
    worker = _worker_name()
    extra = {"set": job.set, "map_seed": job.map_seed, "map_hash": info.get("map_hash"),
             "map_train_seed": info.get("map_train_seed"), "map_build": info.get("map_build"),
             "scenario_file": _repo_relative(job.scenario_file), "worker": worker, "attempts": attempts,
             "host": socket.gethostname(), "params_sha256": params_sha256(job.params), "timeout_s": job.timeout_s}
    if not job.map_path.exists() or file_sha256(job.map_path) != info.get("file_sha256"):
        summary = {"scenario": job.site, "method": job.method, "seed": job.seed, "outcome": "failed",
                   "message": f"map {job.map_path} missing or changed on {socket.gethostname()} "
                              f"(expected sha256 {info.get('file_sha256')})", **extra}
        _write_json(summary_file, summary)
        return summary
    t0 = time.monotonic()
    with domains.lease(domain_base, domain_span, _worker_index(worker)) as domain_id:
        env = dict(os.environ)
        env.pop("ROS_LOCALHOST_ONLY", None)
        env.update(ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
        with open(run_dir / "launch.log", "w") as log:
            proc = subprocess.Popen(launch_command(job, domain_id), stdout=log, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, env=env, preexec_fn=_die_with_parent)
            (run_dir / "launch.pid").write_text(f"{proc.pid}\n")
            try:
                code = proc.wait(timeout=job.timeout_s + RUN_MARGIN_S)
            except subprocess.TimeoutExpired:
                proc.send_signal(signal.SIGINT)
                try:
                    code = proc.wait(timeout=60)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    code = proc.wait()
        (run_dir / "launch.pid").unlink(missing_ok=True)
    summary = json.loads(summary_file.read_text()) if summary_file.exists() else {
        "scenario": job.site, "method": job.method, "seed": job.seed, "outcome": "crashed",
        "message": f"launch.py exited {code} without a summary"}
    for key, value in extra.items():
        if key == "map_hash" and summary.get("map_hash") not in (None, value):
            summary["message"] = (summary.get("message") or "") + f"; launcher reported map {summary['map_hash']}"
        summary[key] = value
    summary.update(exit_code=code, domain_id=domain_id, task_wall_s=round(time.monotonic() - t0, 2))
    _write_json(summary_file, summary)
    return summary


# ------------------------------------------------------------------ helpers
def _thread_env(threads: int | None) -> dict:
    env = dict(os.environ)
    if threads:
        for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
            env[var] = str(threads)
    return env


def _load_libc():
    try:
        import ctypes

        return ctypes.CDLL(None, use_errno=True)
    except OSError:
        return None


#: Loaded here, not in the forked child (no imports between fork and exec).
_LIBC = _load_libc()
_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    """In the child before exec: SIGINT when the worker dies (Linux prctl PR_SET_PDEATHSIG)."""
    if _LIBC is not None and hasattr(_LIBC, "prctl"):
        _LIBC.prctl(_PR_SET_PDEATHSIG, signal.SIGINT)


def _stop_previous_attempt(run_dir: Path) -> None:
    """A launcher of an earlier attempt of this run still running here (its worker was killed)."""
    pid_file = run_dir / "launch.pid"
    try:
        pid = int(pid_file.read_text().strip())
    except (FileNotFoundError, ValueError):
        return
    try:
        cmdline = Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        cmdline = b""
    if b"launch.py" in cmdline and str(run_dir).encode() in cmdline:
        try:
            os.kill(pid, signal.SIGINT)
            for _ in range(300):
                if not _alive(pid):
                    break
                time.sleep(0.1)
            else:
                os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    pid_file.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    """The process exists and is not a zombie."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[-1].split()[0] != "Z"


def _count_attempt(run_dir: Path) -> int:
    path = run_dir / "attempts"
    try:
        n = int(path.read_text().strip()) + 1
    except (FileNotFoundError, ValueError):
        n = 1
    path.write_text(f"{n}\n")
    return n


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().name)
    except (ImportError, ValueError):
        return f"pid{os.getpid()}"


def _worker_index(name: str) -> int:
    """LocalCluster names its workers 0, 1, ...; `dask worker --nworkers` ends names in -<i>."""
    tail = name.rsplit("-", 1)[-1]
    if tail.isdigit():
        return int(tail)
    return int(hashlib.sha256(name.encode()).hexdigest(), 16) % 1000


def _repo_relative(path: Path) -> str:
    try:
        return str(Path(path).resolve().relative_to(REPO_ROOT))
    except ValueError:
        return str(path)


def _write_json(path: Path, data: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, default=str))
    tmp.replace(path)
