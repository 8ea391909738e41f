"""What a test says about a run's node exits: every node exited 0, except a node the launcher
named in teardown_hangs (hung in its DDS teardown with its messages delivered, see
nerf_nav.nodes.shutdown); anything else is shown with the node's log tail."""
from __future__ import annotations

from pathlib import Path


def unclean_exits(summary: dict, log_dir: Path | None = None, n_lines: int = 40) -> str:
    """'' when every node exited cleanly, else each offender's exit code and log tail
    (log_dir: the run's logs/, by default beside its bag)."""
    if log_dir is None and summary.get("bag"):
        log_dir = Path(summary["bag"]).parent / "logs"
    hung = set(summary.get("teardown_hangs") or ())
    bad = {name: code for name, code in summary["exit_codes"].items() if code != 0 and name not in hung}
    if summary["exit_codes"] and not bad and not summary["exit_failures"]:
        return ""
    parts = [f"run {summary.get('run')}: exit codes {summary['exit_codes']}, exit_failures "
             f"{summary['exit_failures']}, teardown_hangs {sorted(hung)}"]
    for name in bad:
        path = log_dir / f"{name}.log" if log_dir is not None else None
        tail = "\n".join(path.read_text(errors="replace").splitlines()[-n_lines:]) if path and path.exists() else \
            "(no log)"
        parts.append(f"--- {name} (exit {bad[name]}), last {n_lines} log lines:\n{tail}")
    return "\n".join(parts)
