"""Functional core, ROS shell: the planning nodes wire one core each and never reach into the simulator."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

NODES_DIR = Path(__file__).resolve().parents[3] / "ros_ws" / "src" / "nerf_nav" / "nerf_nav" / "nodes"
PLANNING_NODES = ("arc_selector_node", "costmap_updater_node", "global_planner_node", "stereo_costmap_node")


def imported_modules(path: Path) -> set[str]:
    """Every module a file imports, at module level or inside a function."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
    return out


@pytest.mark.parametrize("name", PLANNING_NODES)
def test_planning_nodes_import_nothing_from_the_simulator(name):
    modules = imported_modules(NODES_DIR / f"{name}.py")
    assert not {m for m in modules if m == "nerf_nav.sim" or m.startswith("nerf_nav.sim.")}
