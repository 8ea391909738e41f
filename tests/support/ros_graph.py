"""Isolated ROS graphs for tests: a fresh ROS_DOMAIN_ID per test, localhost
discovery, deadlines on waits, children always ended by pid. The process handling
is the launcher's own (`nerf_nav.launch.processes`), so tests exercise it too.
"""
from __future__ import annotations

import itertools
import os

from nerf_nav.launch.processes import ProcessGroup as RosGraph  # noqa: F401  (fixture type)
from nerf_nav.launch.processes import wait_until as _wait_until

# Domain ids 1..100 are safe with the default DDS port mapping; 0 is left to the
# developer's own graph. Offset by pid so two pytest processes rarely collide.
_DOMAIN_IDS = itertools.cycle(range(1, 101))
for _ in range(os.getpid() % 100):
    next(_DOMAIN_IDS)


def next_domain_id() -> int:
    """A domain id for a new isolated graph (cycles 1..100)."""
    return next(_DOMAIN_IDS)


def wait_until(predicate, timeout_s: float, spin=None, what: str = "condition") -> None:
    """Like the launcher's wait_until, but a timeout is a test failure."""
    try:
        _wait_until(predicate, timeout_s, spin, what)
    except TimeoutError as exc:
        raise AssertionError(str(exc)) from None
