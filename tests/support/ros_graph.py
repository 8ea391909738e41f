"""Start node processes in an isolated ROS 2 graph and always end them by pid.

Every integration test gets its own ROS_DOMAIN_ID (so parallel or leftover graphs
never cross-talk), localhost-only discovery, a log file per child, deadlines on
every wait, and a teardown that signals each child's process group by pid:
SIGINT (clean rclpy shutdown), then SIGTERM, then SIGKILL.
"""
from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

# Domain ids 0..101 are safe with the default DDS port mapping; leave 0 (the
# default a developer's own graph uses) and spread by pid so two pytest
# processes on one machine rarely collide.
_DOMAIN_IDS = itertools.cycle(range(1, 101))
for _ in range(os.getpid() % 100):
    next(_DOMAIN_IDS)


def next_domain_id() -> int:
    """A domain id for a new isolated graph (cycles 1..100)."""
    return next(_DOMAIN_IDS)


def graph_env(domain_id: int, extra: dict[str, str] | None = None) -> dict[str, str]:
    """Environment for a child of an isolated graph."""
    env = dict(os.environ)
    env.pop("ROS_LOCALHOST_ONLY", None)  # deprecated; it would override the range
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    # Seven nodes share two cores: one BLAS/torch thread per child.
    env.setdefault("OMP_NUM_THREADS", "1")
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    env.setdefault("MKL_NUM_THREADS", "1")
    if extra:
        env.update(extra)
    return env


@dataclass
class Child:
    """A started child process and its log file."""

    name: str
    proc: subprocess.Popen
    log_path: Path

    def log_tail(self, n_lines: int = 40) -> str:
        try:
            lines = self.log_path.read_text(errors="replace").splitlines()
        except FileNotFoundError:
            return "<no log>"
        return "\n".join(lines[-n_lines:])


@dataclass
class RosGraph:
    """An isolated graph: a domain id, a log folder and the children started in it."""

    domain_id: int
    log_dir: Path
    children: list[Child] = field(default_factory=list)

    @property
    def env(self) -> dict[str, str]:
        return graph_env(self.domain_id)

    def start(self, name: str, argv: list[str], extra_env: dict[str, str] | None = None) -> Child:
        """Start `argv` as a child in its own process group, logging to log_dir/name.log."""
        log_path = self.log_dir / f"{name}.log"
        log_file = open(log_path, "wb")  # noqa: SIM115 - owned by the child until teardown
        proc = subprocess.Popen(
            argv,
            env=graph_env(self.domain_id, extra_env),
            stdout=log_file,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,  # own process group: teardown reaches grandchildren
        )
        log_file.close()
        child = Child(name, proc, log_path)
        self.children.append(child)
        return child

    def start_python(self, name: str, args: list[str], extra_env: dict[str, str] | None = None) -> Child:
        """Start `python args...` with this interpreter."""
        return self.start(name, [sys.executable, *args], extra_env)

    def assert_alive(self) -> None:
        """Fail with the child's log if any child has exited."""
        for child in self.children:
            if child.proc.poll() is not None:
                raise AssertionError(
                    f"child {child.name} exited with {child.proc.returncode}:\n{child.log_tail()}"
                )

    def stop(self, child: Child, grace_s: float = 5.0) -> int | None:
        """End one child by pid: SIGINT, then SIGTERM, then SIGKILL; returns its exit code."""
        return stop_process(child.proc, grace_s)

    def stop_all(self) -> None:
        for child in reversed(self.children):
            stop_process(child.proc)


def _signal_group(proc: subprocess.Popen, sig: int) -> None:
    try:
        os.killpg(proc.pid, sig)  # the child leads its own group (start_new_session)
    except (ProcessLookupError, PermissionError):
        try:
            proc.send_signal(sig)
        except ProcessLookupError:
            pass


def stop_process(proc: subprocess.Popen, grace_s: float = 5.0) -> int | None:
    """SIGINT, wait grace_s; SIGTERM, wait; SIGKILL. Always reaps the child."""
    for sig, wait_s in ((signal.SIGINT, grace_s), (signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
        if proc.poll() is not None:
            break
        _signal_group(proc, sig)
        try:
            proc.wait(timeout=wait_s)
        except subprocess.TimeoutExpired:
            continue
    # Grandchildren left in the group die with it.
    _signal_group(proc, signal.SIGKILL) if proc.poll() is None else None
    return proc.poll()


def wait_until(predicate: Callable[[], bool], timeout_s: float, spin: Callable[[float], None] | None = None,
               what: str = "condition") -> None:
    """Spin (or sleep) until predicate() is true; AssertionError after timeout_s."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s:.1f} s waiting for {what}")
        if spin is not None:
            spin(0.05)
        else:
            time.sleep(0.05)
