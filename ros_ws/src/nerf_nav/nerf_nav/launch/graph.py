"""The node graph as processes: which module runs each node, with which parameters.

Shared by scripts/launch.py (the whole graph) and scripts/replay.py (fresh
planning nodes fed from a bag), so both start nodes identically.
"""
from __future__ import annotations

from pathlib import Path

import yaml

from nerf_nav.paths import config_dir, node_params

MODULES = {
    "sim_node": "nerf_nav.nodes.sim_node",
    "stereo_costmap": "nerf_nav.nodes.stereo_costmap_node",
    "nerf_server": "nerf_nav.nodes.nerf_server_node",
    "costmap_updater": "nerf_nav.nodes.costmap_updater_node",
    "global_planner": "nerf_nav.nodes.global_planner_node",
    "arc_selector": "nerf_nav.nodes.arc_selector_node",
    "recorder": "nerf_nav.nodes.recorder_node",
}

#: Start order: the recorder first (it must see every latched message), the sim last.
ALL_NODES = ("recorder", "nerf_server", "costmap_updater", "global_planner", "arc_selector", "stereo_costmap",
             "sim_node")
#: The planning nodes a sensor replay feeds.
PLANNING_NODES = ("nerf_server", "costmap_updater", "global_planner", "arc_selector", "stereo_costmap")


def node_argv(name: str, params: dict, params_dir: Path, extra_params_file: Path | None = None) -> list[str]:
    """`python` arguments that run node `name` with, in increasing precedence:
    config/rover.yaml (shared rig and limits), config/<name>.yaml, the user's
    override file, and this run's `params` (written to params_dir/<name>.yaml).

    The run's values go into a file under the node's own name rather than `-p`
    because rcl lets a node-name section of a params file win over `-p` (a `/**`
    rule), whatever the order.
    """
    params_dir.mkdir(parents=True, exist_ok=True)
    run_file = params_dir / f"{name}.yaml"
    run_file.write_text(yaml.safe_dump({name: {"ros__parameters": params}}, sort_keys=True))
    argv = ["-m", MODULES[name], "--ros-args"]
    for params_file in (config_dir() / "rover.yaml", node_params(name), extra_params_file, run_file):
        if params_file is not None and Path(params_file).exists():
            argv += ["--params-file", str(params_file)]
    return argv


def graph_params(scenario_file: Path, map_path: Path, method: str, lockstep: bool, seed: int | None,
                 bag_path: Path | None) -> dict[str, dict]:
    """Per-node parameters of one run."""
    seed_param = {} if seed is None else {"seed": seed}
    sim_time = {"use_sim_time": True}
    return {
        # sim_node is the clock source: it runs on the wall clock.
        "sim_node": {"scenario_path": str(scenario_file), "lockstep": lockstep, **seed_param},
        "nerf_server": {**sim_time, "map_path": str(map_path)},
        "costmap_updater": {**sim_time, "method": method, "scenario_path": str(scenario_file), **seed_param},
        "global_planner": dict(sim_time),
        "arc_selector": {**sim_time, "lockstep": lockstep},
        "stereo_costmap": dict(sim_time),
        "recorder": {"bag_path": str(bag_path)},
    }
