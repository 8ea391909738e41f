"""The NeRF map file a run needs, built with scripts/build_map.py when it is missing.

One home for "ensure the map": scripts/launch.py (a missing default map) and the
experiment runner (a sweep's seeded maps, built under a lock by one worker) both
call `ensure_map`. No rclpy and no torch here (the build runs in a subprocess).
"""
from __future__ import annotations

import fcntl
import subprocess
import sys
from pathlib import Path

from nerf_nav.errors import NerfNavError
from nerf_nav.paths import REPO_ROOT

BUILD_SCRIPT = REPO_ROOT / "scripts" / "build_map.py"


class MapBuildError(NerfNavError):
    """scripts/build_map.py failed, or exited 0 without writing the map."""

    def __init__(self, cmd: list[str], code: int, log_path: Path | None = None):
        self.cmd, self.code, self.log_path = list(cmd), code, log_path
        super().__init__(f"building the map failed (exit {code}): {' '.join(cmd)}")

    def log_tail(self, n_lines: int = 15) -> str:
        if self.log_path is None or not self.log_path.exists():
            return ""
        return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-n_lines:])


def default_map_path(scenario_name: str) -> Path:
    """data/maps/<scenario>.nerfmap of this checkout."""
    return REPO_ROOT / "data" / "maps" / f"{scenario_name}.nerfmap"


def default_preset(scenario_name: str) -> str:
    """build_map.py preset of a scenario's default map: 'tiny' for the tiny scenarios."""
    return "tiny" if scenario_name.startswith("tiny") else "default"


def build_map_command(scenario_file: Path, out: Path, preset: str, *, capture_dir: Path | None = None,
                      quiet: bool = False, seed: int | None = None, threads: int | None = None,
                      steps: int | None = None, detail_fraction: float = 0.0,
                      python: str | None = None) -> list[str]:
    """The scripts/build_map.py command line that builds `out` from `scenario_file`."""
    cmd = [python or sys.executable, str(BUILD_SCRIPT), "--scenario", str(scenario_file), "--out", str(out),
           "--preset", preset]
    if capture_dir is not None:
        cmd += ["--capture-dir", str(capture_dir)]
    if quiet:
        cmd.append("--quiet")
    if seed is not None:
        cmd += ["--seed", str(seed)]
    if threads:
        cmd += ["--threads", str(threads)]
    if steps:
        cmd += ["--steps", str(steps)]
    if detail_fraction:
        cmd += ["--detail-fraction", repr(float(detail_fraction))]
    return cmd


class file_lock:
    """An exclusive flock on `path` (created with its folder) for the with-block."""

    def __init__(self, path: Path):
        self.path = Path(path)

    def __enter__(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.f = open(self.path, "w")  # noqa: SIM115 - closed in __exit__
        fcntl.flock(self.f, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        fcntl.flock(self.f, fcntl.LOCK_UN)
        self.f.close()


def ensure_map(map_path: Path, command: list[str], *, log_path: Path | None = None, env: dict | None = None,
               lock: bool = False) -> bool:
    """Run `command` (a build_map.py command writing `map_path`) unless the map exists.

    Output goes to `log_path` when given (else to this process's stdout/stderr); with
    `lock`, the check and the build hold `<map>.lock`, so of concurrent callers one
    builds and the others wait for its map. Returns whether this call built the map;
    MapBuildError when the build exits non-zero or leaves no map file.
    """
    map_path = Path(map_path)
    if not lock:
        return _build_if_missing(map_path, command, log_path, env)
    with file_lock(map_path.with_name(map_path.name + ".lock")):
        return _build_if_missing(map_path, command, log_path, env)


def _build_if_missing(map_path: Path, command: list[str], log_path: Path | None, env: dict | None) -> bool:
    if map_path.exists():
        return False
    map_path.parent.mkdir(parents=True, exist_ok=True)
    if log_path is None:
        code = subprocess.run(command, env=env).returncode
    else:
        with open(log_path, "w") as log:
            code = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT, env=env).returncode
    if code != 0 or not map_path.exists():
        raise MapBuildError(command, code, log_path)
    return True
