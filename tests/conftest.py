"""Shared pytest fixtures: isolated ROS graphs and an in-test rclpy node."""
from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from support.ros_graph import RosGraph, next_domain_id  # noqa: E402

REPO_ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def ros_graph(tmp_path):
    """An isolated graph: fresh ROS_DOMAIN_ID, localhost discovery; children ended by pid."""
    graph = RosGraph(domain_id=next_domain_id(), log_dir=tmp_path)
    try:
        yield graph
    finally:
        graph.stop_all()


@pytest.fixture
def test_node(ros_graph):
    """An rclpy node of the test process, joined to `ros_graph`'s domain (own context)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_graph.domain_id)
    node = rclpy.create_node(f"pytest_{os.getpid()}", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)

    def spin(timeout_s: float = 0.05) -> None:
        executor.spin_once(timeout_sec=timeout_s)

    node.spin = spin  # type: ignore[attr-defined]
    try:
        yield node
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT
