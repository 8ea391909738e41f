"""ament_python package of nerf-nav: the functional cores and the thin ROS nodes."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "nerf_nav"

# One console script per node (ros2/examples style): `ros2 run nerf_nav <name>`.
NODES = {
    "sim_node": "nerf_nav.nodes.sim_node:main",
    "stereo_costmap": "nerf_nav.nodes.stereo_costmap_node:main",
    "nerf_server": "nerf_nav.nodes.nerf_server_node:main",
    "costmap_updater": "nerf_nav.nodes.costmap_updater_node:main",
    "global_planner": "nerf_nav.nodes.global_planner_node:main",
    "arc_selector": "nerf_nav.nodes.arc_selector_node:main",
    "recorder": "nerf_nav.nodes.recorder_node:main",
}

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/config/scenarios", glob("config/scenarios/*.yaml")),
        (f"share/{PACKAGE}/config/experiments", glob("config/experiments/*.yaml")),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),  # ros2 launch nerf_nav mission.launch.py
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="nerf-nav developers",
    maintainer_email="dev@nerf-nav.invalid",
    description="NeRF-map rover autonomy (Dai, Gupta, Gao) as a ROS 2 Jazzy node graph.",
    license="Apache-2.0",
    entry_points={"console_scripts": [f"{name} = {target}" for name, target in NODES.items()]},
)
