"""Start scripts/launch.py for a live-graph test, and find its node processes."""
from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path


def launch(repo_root: Path, out: Path, domain_id: int, *extra: str) -> subprocess.Popen:
    """The tiny mission in `domain_id`, recorded to out/bag, run dir out/run, log out/launch.log."""
    cmd = [sys.executable, str(repo_root / "scripts" / "launch.py"), "--scenario", "tiny.yaml",
           "--run-dir", str(out / "run"), "--record", str(out / "bag"), "--domain-id", str(domain_id),
           "--quiet", *extra]
    log = open(out / "launch.log", "wb")  # noqa: SIM115 - closed with the process
    # SIGINT back to its default in the child (a runner started in the background ignores it)
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def launch_log(out: Path, n_chars: int = 4000) -> str:
    return (out / "launch.log").read_text(errors="replace")[-n_chars:]


def node_params_file(out: Path, params: dict[str, dict]) -> str:
    """A --params override file {node: {name: value}}."""
    import yaml

    path = out / "params.yaml"
    path.write_text(yaml.safe_dump({node: {"ros__parameters": p} for node, p in params.items()}))
    return str(path)
