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
    """Like the launcher's wait_until, but a timeout is a test failure (AssertionError)."""
    try:
        _wait_until(predicate, timeout_s, spin, what)
    except TimeoutError as exc:
        raise AssertionError(str(exc)) from None


def poll_until(predicate, timeout_s: float, spin=None) -> bool:
    """Spin until predicate() is true: True, or False after timeout_s (for retry loops)."""
    try:
        _wait_until(predicate, timeout_s, spin)
    except TimeoutError:
        return False
    return True


def wait_matched(node, publishers, subscriptions=(), timeout_s: float = 120.0, graph=None,
                 what: str = "every test endpoint to be matched") -> None:
    """Wait until each of `node`'s publishers is matched with every subscription the graph has
    on its topic, and each subscription with every publisher (at least one each), so nothing the
    test sends or expects is lost to discovery; fails early when a child of `graph` died."""
    def matched() -> bool:
        if graph is not None:
            graph.assert_alive()
        for pub in publishers:
            wanted = len(node.get_subscriptions_info_by_topic(pub.topic_name))
            if pub.get_subscription_count() < max(1, wanted):
                return False
        for sub in subscriptions:
            wanted = len(node.get_publishers_info_by_topic(sub.topic_name))
            if sub.get_publisher_count() < max(1, wanted):
                return False
        return True
    wait_until(matched, timeout_s, node.spin, what)
