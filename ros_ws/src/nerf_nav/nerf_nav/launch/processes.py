"""Start node processes in an isolated ROS graph, supervise them, end them by pid.

Used by scripts/launch.py and by the integration-test fixture, so both start and
stop children the same way: each child leads its own process group and logs to a
file; stopping sends SIGINT (clean rclpy shutdown, bags closed), then SIGTERM,
then SIGKILL, and always reaps.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path


#: thread-count variables capped for every child (BLAS, OpenMP, torch via NERF_NAV_THREADS)
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NERF_NAV_THREADS")


def graph_env(domain_id: int, extra: dict[str, str] | None = None, threads: int = 1) -> dict[str, str]:
    """Environment of a child in graph `domain_id`: localhost discovery, capped threads."""
    env = dict(os.environ)
    env.pop("ROS_LOCALHOST_ONLY", None)  # deprecated in Jazzy; it would override the range
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    # Seven nodes share two cores: BLAS/torch threads per child.
    for var in THREAD_VARS:
        env.setdefault(var, str(threads))
    if extra:
        env.update(extra)
    return env


def _signal_group(proc: subprocess.Popen, sig: int) -> None:
    try:
        os.killpg(proc.pid, sig)  # the child leads its own group (start_new_session)
    except (ProcessLookupError, PermissionError):
        try:
            proc.send_signal(sig)
        except ProcessLookupError:
            pass


def stop_process(proc: subprocess.Popen, grace_s: float = 5.0) -> int | None:
    """SIGINT and wait grace_s; SIGTERM and wait; SIGKILL. Reaps; returns the exit code."""
    for sig, wait_s in ((signal.SIGINT, grace_s), (signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
        if proc.poll() is not None:
            break
        _signal_group(proc, sig)
        try:
            proc.wait(timeout=wait_s)
        except subprocess.TimeoutExpired:
            continue
    if proc.poll() is None:
        _signal_group(proc, signal.SIGKILL)
        proc.wait(timeout=3.0)
    return proc.returncode


@dataclass
class Child:
    """A started child: its command, process and log file."""

    name: str
    argv: list[str]
    proc: subprocess.Popen
    log_path: Path
    extra_env: dict[str, str] | None = None
    restarts: int = 0

    def log_tail(self, n_lines: int = 30) -> str:
        try:
            lines = self.log_path.read_text(errors="replace").splitlines()
        except FileNotFoundError:
            return "<no log>"
        return "\n".join(lines[-n_lines:])

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None


@dataclass
class ProcessGroup:
    """Children of one isolated graph (one domain id, one log folder)."""

    domain_id: int
    log_dir: Path
    threads: int = 1
    children: list[Child] = field(default_factory=list)

    @property
    def env(self) -> dict[str, str]:
        return graph_env(self.domain_id, threads=self.threads)

    def _spawn(self, name: str, argv: list[str], extra_env: dict[str, str] | None, mode: str) -> subprocess.Popen:
        self.log_dir.mkdir(parents=True, exist_ok=True)
        with open(self.log_dir / f"{name}.log", mode) as log_file:
            return subprocess.Popen(argv, env=graph_env(self.domain_id, extra_env, self.threads),
                                    stdout=log_file, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                    start_new_session=True)

    def start(self, name: str, argv: list[str], extra_env: dict[str, str] | None = None) -> Child:
        """Start `argv` in its own process group, logging to log_dir/<name>.log."""
        proc = self._spawn(name, argv, extra_env, "wb")
        child = Child(name, list(argv), proc, self.log_dir / f"{name}.log", extra_env)
        self.children.append(child)
        return child

    def start_python(self, name: str, args: list[str], extra_env: dict[str, str] | None = None) -> Child:
        """Start `python args...` with this interpreter."""
        return self.start(name, [sys.executable, *args], extra_env)

    def restart(self, child: Child) -> None:
        """Respawn a dead child with the same command (log appended)."""
        child.proc = self._spawn(child.name, child.argv, child.extra_env, "ab")
        child.restarts += 1

    def dead(self) -> list[Child]:
        return [c for c in self.children if not c.alive]

    def assert_alive(self) -> None:
        """AssertionError with the log tail of the first child that exited."""
        for child in self.dead():
            raise AssertionError(f"child {child.name} exited with {child.proc.returncode}:\n{child.log_tail()}")

    def stop(self, child: Child, grace_s: float = 5.0) -> int | None:
        return stop_process(child.proc, grace_s)

    def cpu_seconds(self) -> dict[str, float]:
        """CPU time [s] (user + system, every thread) each running child has used so far, by name.
        A child that has exited, or whose process cannot be read, is left out; a respawned child
        counts its current process only."""
        import psutil

        out = {}
        for child in self.children:
            if not child.alive:
                continue
            try:
                t = psutil.Process(child.proc.pid).cpu_times()
            except psutil.Error:
                continue
            out[child.name] = round(t.user + t.system, 3)
        return out

    def stop_all(self, grace_s: float = 5.0, last: tuple[str, ...] = ("recorder",)) -> dict[str, int | None]:
        """Stop every child: first all but those named in `last` (SIGINT together, each
        waited for up to grace_s), then those in `last`, so a recorder still takes every
        message the others sent, the last status included. Returns {name: exit code}."""
        first = [c for c in self.children if c.name not in last]
        final = [c for c in self.children if c.name in last]
        codes = {}
        for batch in (first, final):
            for child in batch:
                if child.alive:
                    _signal_group(child.proc, signal.SIGINT)
            deadline = time.monotonic() + grace_s
            for child in batch:
                remaining = max(0.5, deadline - time.monotonic())
                try:
                    child.proc.wait(timeout=remaining)
                except subprocess.TimeoutExpired:
                    pass
                codes[child.name] = stop_process(child.proc, grace_s=0.5)
        return codes


def failed_exits(codes: dict[str, int | None]) -> dict[str, int | None]:
    """The children of `codes` ({name: exit code}) that did not exit 0."""
    return {name: code for name, code in codes.items() if code != 0}


def wait_until(predicate, timeout_s: float, spin=None, what: str = "condition") -> None:
    """Spin (or sleep) until predicate() is true; TimeoutError after timeout_s."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out after {timeout_s:.1f} s waiting for {what}")
        if spin is not None:
            spin(0.05)
        else:
            time.sleep(0.05)
