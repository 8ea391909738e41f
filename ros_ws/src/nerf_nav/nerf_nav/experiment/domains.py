"""ROS_DOMAIN_ID leases for concurrent runs on one host (no rclpy).

Every worker owns a range of `span` domain ids, `base + span * index` on (its index:
LocalCluster's worker name, or the `-<i>` of `dask worker --nworkers`), and a run
holds an exclusive `flock` on its id while its graph lives, in a lock directory shared
by every process of the host. So two concurrent runs on a host never share a domain,
even when workers' indices collide (two sweeps, a restarted worker): a run takes the
first free id of its worker's range, then of the whole pool. Graphs use localhost
discovery, so hosts do not see each other and the same id on two hosts is fine.
The node tests use domains 1..100; the pool starts above them.
"""
from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
from pathlib import Path

DEFAULT_BASE = 110
DEFAULT_SPAN = 4
#: The largest ROS_DOMAIN_ID a DDS participant can use on Linux (RTPS port arithmetic).
MAX_DOMAIN_ID = 232


def lock_dir() -> Path:
    path = Path(os.environ.get("NERF_NAV_DOMAIN_LOCKS", Path(tempfile.gettempdir()) / "nerf_nav_ros_domains"))
    path.mkdir(parents=True, exist_ok=True)
    return path


def candidates(base: int, span: int, index: int, max_id: int = MAX_DOMAIN_ID) -> list[int]:
    """The worker's own range first, then the rest of the pool base..max_id."""
    if not 0 <= base <= max_id or span < 1:
        raise ValueError(f"domain pool {base}..{max_id} with span {span}")
    pool = list(range(base, max_id + 1))
    n_ranges = max(1, len(pool) // span)
    start = (index % n_ranges) * span
    own = pool[start:start + span]
    return own + [d for d in pool if d not in own]


@contextlib.contextmanager
def lease(base: int = DEFAULT_BASE, span: int = DEFAULT_SPAN, index: int = 0):
    """Hold a domain id exclusively on this host; yields the id."""
    directory = lock_dir()
    for domain_id in candidates(base, span, index):
        f = open(directory / f"{domain_id}.lock", "w")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.close()
            continue
        try:
            yield domain_id
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)
            f.close()
        return
    raise RuntimeError(f"no free ROS domain id in {base}..{MAX_DOMAIN_ID} on this host")
