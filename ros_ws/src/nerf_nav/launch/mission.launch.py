"""The mission graph under `ros2 launch` (full ROS 2 Jazzy installs):

  ros2 launch nerf_nav mission.launch.py scenario:=small_rocks.yaml [method:=krr_nerf]
      [map:=FILE] [map_preset:=PRESET] [params:=FILE] [lockstep:=true|false] [seed:=N]
      [record:=BAG_DIR | no_record:=true] [run_dir:=DIR]

Starts the nodes of scripts/launch.py (`nerf_nav.launch.graph.ALL_NODES`, in that
order), each through its console script, with the same parameter files in the same
precedence: config/rover.yaml, config/<node>.yaml, the `params` override file, and the
run's own values (scenario, map, method, lockstep, seed, bag; `graph.graph_params`)
written to <run_dir>/params/<node>.yaml. The run is set up by the same code as
scripts/launch.py (`nerf_nav.launch.mission.prepare_run`: the map is built if missing,
runs/<run-name> and bags/<run-name> by default).

The ROS domain and discovery range come from the environment (scripts/launch.py sets
them per run). What scripts/launch.py adds on top is not here: its monitor (readiness, the goal,
summary.json) and its supervision policies. The nodes wait for a goal; send the
scenario's goal latched on /goal_pose once the first /global_costmap is out, e.g.
  ros2 topic pub --once --qos-durability transient_local /goal_pose geometry_msgs/msg/PoseStamped \
      "{header: {frame_id: map}, pose: {position: {x: X, y: Y}}}"
"""
import os
from pathlib import Path

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = "nerf_nav"

#: The graph's nodes in start order with their console scripts (setup.py); must equal
#: nerf_nav.launch.graph.ALL_NODES (checked below and by the tests).
NODES = (
    ("recorder", "recorder"),
    ("nerf_server", "nerf_server"),
    ("costmap_updater", "costmap_updater"),
    ("global_planner", "global_planner"),
    ("arc_selector", "arc_selector"),
    ("stereo_costmap", "stereo_costmap"),
    ("sim_node", "sim_node"),
)

#: (name, default, description); the defaults are those of scripts/launch.py ('' = unset)
ARGUMENTS = (
    ("scenario", "tiny.yaml", "scenario YAML (path or name in config/scenarios)"),
    ("method", "krr_nerf", "global costmap update method"),
    ("map", "", "NeRF map file (default data/maps/<scenario>.nerfmap; built if missing)"),
    ("map_preset", "", "build_map.py preset when the map is built"),
    ("params", "", "extra ROS 2 parameter YAML applied to every node (overrides)"),
    ("lockstep", "true", "sim waits for the command answering each frame"),
    ("seed", "", "scenario seed override"),
    ("record", "", "bag directory to create (default bags/<run-name>)"),
    ("no_record", "false", "do not record a bag (no recorder node)"),
    ("run_dir", "", "run directory: parameter files (default runs/<run-name>)"),
)


def _flag(text: str) -> bool:
    if text.lower() not in ("true", "false", "1", "0"):
        raise ValueError(f"expected true or false, got {text!r}")
    return text.lower() in ("true", "1")


def _optional_path(text: str):
    return Path(text) if text else None


def launch_nodes(context, *_args, **_kwargs):
    """The Node actions of one run (OpaqueFunction: the arguments are known here)."""
    from nerf_nav.launch import graph, mission
    from nerf_nav.launch.processes import THREAD_VARS

    if tuple(name for name, _ in NODES) != tuple(graph.ALL_NODES):
        raise RuntimeError(f"mission.launch.py NODES {NODES} differ from nerf_nav.launch.graph.ALL_NODES")
    value = {name: LaunchConfiguration(name).perform(context) for name, _default, _doc in ARGUMENTS}
    setup = mission.prepare_run(scenario=value["scenario"], method=value["method"],
                                seed=int(value["seed"]) if value["seed"] else None,
                                lockstep=_flag(value["lockstep"]), map_arg=_optional_path(value["map"]),
                                map_preset=value["map_preset"] or None, run_dir=_optional_path(value["run_dir"]),
                                record=_optional_path(value["record"]), no_record=_flag(value["no_record"]))
    files = mission.node_param_files(setup, _optional_path(value["params"]))
    # thread caps as ProcessGroup sets them (1 each unless set in the environment)
    env = {var: os.environ.get(var, "1") for var in THREAD_VARS}
    env["PYTHONUNBUFFERED"] = "1"
    return [Node(package=PACKAGE, executable=executable, name=name, output="screen",
                 parameters=list(files[name]), additional_env=env)
            for name, executable in NODES if name in setup.names]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=doc) for name, default, doc in ARGUMENTS),
        OpaqueFunction(function=launch_nodes),
    ])
