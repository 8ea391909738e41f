"""The node graph as processes: which module runs each node, with which parameters.

Shared by scripts/launch.py (the whole graph), scripts/replay.py (fresh planning
nodes fed from a bag) and the ROS 2 launch file launch/mission.launch.py (the
whole graph under `ros2 launch`), so all start nodes identically. Each node's
console script (setup.py) has the node's name.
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


def param_files(name: str, params: dict, params_dir: Path, extra_params_file: Path | None = None) -> list[Path]:
    """The parameter files of node `name`, in increasing precedence: config/rover.yaml
    (shared rig and limits), config/<name>.yaml, the user's override file, and this
    run's `params` (written here to params_dir/<name>.yaml). Files that do not exist
    are left out.

    The run's values go into a file under the node's own name rather than `-p`
    because rcl lets a node-name section of a params file win over `-p` (a `/**`
    rule), whatever the order.
    """
    params_dir.mkdir(parents=True, exist_ok=True)
    run_file = params_dir / f"{name}.yaml"
    run_file.write_text(yaml.safe_dump({name: {"ros__parameters": params}}, sort_keys=True))
    return [Path(f) for f in (config_dir() / "rover.yaml", node_params(name), extra_params_file, run_file)
            if f is not None and Path(f).exists()]


def node_argv(name: str, params: dict, params_dir: Path, extra_params_file: Path | None = None) -> list[str]:
    """`python` arguments that run node `name` with its `param_files` (same precedence)."""
    argv = ["-m", MODULES[name], "--ros-args"]
    for params_file in param_files(name, params, params_dir, extra_params_file):
        argv += ["--params-file", str(params_file)]
    return argv


def scenario_site(scenario_file: Path, seed: int | None) -> tuple[list[float], float]:
    """What the launcher tells the nodes of the site, from one read of the scenario: its region
    [x_min, y_min, x_max, y_max] [m] (the updater's region_m) and the sun's elevation [deg] (stereo's
    sun_elevation_deg: a real rover computes it from the ephemeris, its position and the time)."""
    from nerf_nav.sim.scenario import load_scenario

    sc = load_scenario(scenario_file, seed=seed)
    r = sc.region
    return [float(r.x_min), float(r.y_min), float(r.x_max), float(r.y_max)], float(sc.sun.elevation_deg)


def mission_nodes(bag_path: Path | None) -> tuple[str, ...]:
    """The nodes of a mission, in start order (no recorder without a bag)."""
    return tuple(n for n in ALL_NODES if not (n == "recorder" and bag_path is None))


def graph_params(scenario_file: Path, map_path: Path, method: str, lockstep: bool, seed: int | None,
                 bag_path: Path | None, nodes: tuple[str, ...] | None = None) -> dict[str, dict]:
    """Per-node parameters of one run. `nodes`: the nodes started (default the mission's);
    the publishers of frame 0 wait to be matched with those that subscribe (graph_nodes)."""
    seed_param = {} if seed is None else {"seed": seed}
    sim_time = {"use_sim_time": True}
    graph_nodes = {"graph_nodes": ",".join(mission_nodes(bag_path) if nodes is None else nodes)}
    region_m, sun_elevation_deg = scenario_site(scenario_file, seed)
    return {
        # sim_node is the clock source: it runs on the wall clock.
        "sim_node": {"scenario_path": str(scenario_file), "lockstep": lockstep, **seed_param, **graph_nodes},
        "nerf_server": {**sim_time, "map_path": str(map_path)},
        # the global region: the site's (a real rover would be given its map's region)
        "costmap_updater": {**sim_time, "method": method, "region_m": region_m},
        "global_planner": dict(sim_time),
        "arc_selector": {**sim_time, "lockstep": lockstep, **graph_nodes},
        # the light of the mission (the rock classifier's sun term)
        "stereo_costmap": {**sim_time, **graph_nodes,
                           "sun_elevation_deg": sun_elevation_deg},
        "recorder": {"bag_path": str(bag_path)},
    }
