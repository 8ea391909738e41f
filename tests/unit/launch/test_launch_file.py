"""The ROS 2 launch file (ros_ws/src/nerf_nav/launch/mission.launch.py) starts the graph of
nerf_nav.launch.graph: the same nodes, console scripts and parameter files as scripts/launch.py.

Three levels: its source read with ast (everywhere), the file run against stand-ins for
`launch`/`launch_ros` (everywhere), and the real LaunchDescription built and expanded
(only where launch_ros is installed, e.g. the Dockerfile's ros:jazzy-ros-base image).
"""
from __future__ import annotations

import ast
import importlib.util
import sys
import types
from pathlib import Path

import pytest
import yaml

from nerf_nav.launch import graph
from nerf_nav.paths import REPO_ROOT
from support.scripts import load_script

PKG = REPO_ROOT / "ros_ws" / "src" / "nerf_nav"
LAUNCH_FILE = PKG / "launch" / "mission.launch.py"


def _assigned_literal(path: Path, name: str):
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == name for t in node.targets):
            return ast.literal_eval(node.value)
    raise AssertionError(f"{path}: no literal {name} = ...")


def test_launch_file_source_names_every_node_of_the_graph():
    nodes = _assigned_literal(LAUNCH_FILE, "NODES")
    assert tuple(name for name, _exe in nodes) == graph.ALL_NODES
    # each executable is the console script of that node's module (setup.py)
    scripts = _assigned_literal(PKG / "setup.py", "NODES")
    for name, executable in nodes:
        assert scripts[executable] == f"{graph.MODULES[name]}:main", name
    assert set(scripts) == set(graph.MODULES)
    setup_src = (PKG / "setup.py").read_text()
    assert '(f"share/{PACKAGE}/launch", glob("launch/*.launch.py"))' in setup_src


def test_launch_arguments_default_like_scripts_launch_py():
    # scripts/launch.py under its own module name (`launch` is the ROS launch package)
    launch_script = load_script("launch.py", "nerf_nav_launch_script")
    defaults = launch_script.parse_args([])
    args = {name: default for name, default, _doc in _assigned_literal(LAUNCH_FILE, "ARGUMENTS")}
    assert args["scenario"] == defaults.scenario and args["method"] == defaults.method
    assert args["lockstep"] == str(defaults.lockstep).lower() and args["no_record"] == "false"
    assert all(args[k] == "" for k in ("map", "map_preset", "params", "seed", "record", "run_dir"))


def _load_launch_file(monkeypatch, with_stand_ins: bool):
    if with_stand_ins:
        class Node:
            def __init__(self, **kw):
                self.kw = kw

        class LaunchConfiguration:
            def __init__(self, name):
                self.name = name

            def perform(self, context):
                return context[self.name]

        stubs = {"launch": types.ModuleType("launch"), "launch.actions": types.ModuleType("launch.actions"),
                 "launch.substitutions": types.ModuleType("launch.substitutions"),
                 "launch_ros": types.ModuleType("launch_ros"), "launch_ros.actions": types.ModuleType("launch_ros.actions")}
        stubs["launch"].LaunchDescription = list
        stubs["launch.actions"].DeclareLaunchArgument = lambda name, default_value, description: (name, default_value)
        stubs["launch.actions"].OpaqueFunction = lambda function: function
        stubs["launch.substitutions"].LaunchConfiguration = LaunchConfiguration
        stubs["launch_ros.actions"].Node = Node
        for name, module in stubs.items():
            monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location("nerf_nav_mission_launch", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _expected_files(tmp_path, map_path, bag):
    """What scripts/launch.py would pass each node (graph.param_files of graph_params)."""
    from nerf_nav.paths import scenario_path

    per_node = graph.graph_params(scenario_path("tiny.yaml"), map_path, "naive", False, 3, bag)
    out = {}
    for name in graph.ALL_NODES:
        out[name] = [str(p) for p in graph.param_files(name, per_node[name], tmp_path / "expected", None)]
    return out, per_node


def test_launch_file_starts_the_graph_with_its_parameters(tmp_path, monkeypatch):
    module = _load_launch_file(monkeypatch, with_stand_ins=True)
    entities = module.generate_launch_description()
    context = {name: default for name, default in entities[:-1]}
    map_path = tmp_path / "tiny.nerfmap"
    map_path.write_text("stand-in")  # exists: nothing is built
    context.update(map=str(map_path), run_dir=str(tmp_path / "run"), record=str(tmp_path / "bag"), seed="3",
                   method="naive", lockstep="false")
    nodes = entities[-1](context)
    assert [n.kw["name"] for n in nodes] == list(graph.ALL_NODES)
    expected, per_node = _expected_files(tmp_path, map_path, tmp_path / "bag")
    for n in nodes:
        name = n.kw["name"]
        assert n.kw["package"] == "nerf_nav" and n.kw["executable"] == name
        files = [str(p) for p in n.kw["parameters"]]
        # the same files in the same order; the run's own file in <run_dir>/params
        assert files[:-1] == expected[name][:-1]
        assert files[-1] == str(tmp_path / "run" / "params" / f"{name}.yaml")
        assert yaml.safe_load(Path(files[-1]).read_text()) == {name: {"ros__parameters": per_node[name]}}
        assert n.kw["additional_env"]["PYTHONUNBUFFERED"] == "1"
    # no bag: no recorder
    context.update(no_record="true")
    assert [n.kw["name"] for n in entities[-1](context)] == [n for n in graph.ALL_NODES if n != "recorder"]


def test_launch_description_with_launch_ros(tmp_path):
    pytest.importorskip("launch_ros", reason="launch_ros is not installed (it comes with full ROS 2 installs, "
                                             "e.g. the Dockerfile's ros:jazzy-ros-base image), not with the wheels")
    from launch import LaunchContext
    from launch.actions import DeclareLaunchArgument, OpaqueFunction
    from launch_ros.actions import Node

    spec = importlib.util.spec_from_file_location("nerf_nav_mission_launch", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    context = LaunchContext()
    map_path = tmp_path / "tiny.nerfmap"
    map_path.write_text("stand-in")
    context.launch_configurations.update(map=str(map_path), run_dir=str(tmp_path / "run"),
                                         record=str(tmp_path / "bag"), seed="3", method="naive", lockstep="false")
    nodes = []
    for entity in description.entities:
        if isinstance(entity, DeclareLaunchArgument):
            entity.execute(context)  # the defaults of the arguments not given
        elif isinstance(entity, OpaqueFunction):
            nodes += entity.execute(context)
    assert all(isinstance(n, Node) for n in nodes)
    expected, _ = _expected_files(tmp_path, map_path, tmp_path / "bag")
    assert [n.node_executable for n in nodes] == list(graph.ALL_NODES)
    for n in nodes:
        assert n.node_package == "nerf_nav"
        n._perform_substitutions(context)  # expands the name and the parameter arguments
        name = n._Node__expanded_node_name
        assert name == n.node_executable
        files = [arg for arg, is_file in n._Node__expanded_parameter_arguments if is_file]
        assert files[:-1] == expected[name][:-1]
        assert files[-1] == str(tmp_path / "run" / "params" / f"{name}.yaml")


def test_the_stereo_node_is_given_the_missions_sun():
    from nerf_nav.paths import scenario_path
    from nerf_nav.sim.scenario import load_scenario

    per_node = graph.graph_params(scenario_path("tiny.yaml"), scenario_path("tiny.yaml"), "naive", True, 0, None)
    sun = load_scenario(scenario_path("tiny.yaml"), seed=0).sun.elevation_deg
    assert per_node["stereo_costmap"]["sun_elevation_deg"] == pytest.approx(sun) and sun > 0
