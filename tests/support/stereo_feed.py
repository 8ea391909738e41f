"""A test node's inputs and output for a stereo_costmap under test: publishers of the
stereo pair, camera infos and odometry, a /local_costmap subscription, and one tiny-site frame."""
from __future__ import annotations

from dataclasses import dataclass

from nav_msgs.msg import OccupancyGrid, Odometry
from sensor_msgs.msg import CameraInfo, Image

from nerf_nav.nodes import qos
from nerf_nav.paths import scenario_path


@dataclass
class StereoFeed:
    grids: list
    grid_sub: object
    pubs: dict
    infos: dict
    odom_pub: object
    frame: object  #: a sensor frame of the tiny site (sim.simulation.StereoFrame)


def stereo_feed(test_node) -> StereoFeed:
    from nerf_nav.sim.scenario import load_scenario
    from nerf_nav.sim.simulation import Simulation

    grids: list = []
    grid_sub = test_node.create_subscription(OccupancyGrid, "/local_costmap", grids.append, qos.LOCAL_COSTMAP)
    pubs = {s: test_node.create_publisher(Image, f"/stereo/{s}/image_rect", qos.SENSOR) for s in ("left", "right")}
    infos = {s: test_node.create_publisher(CameraInfo, f"/stereo/{s}/camera_info", qos.SENSOR)
             for s in ("left", "right")}
    odom_pub = test_node.create_publisher(Odometry, "/odom", qos.RELIABLE)
    sim = Simulation(load_scenario(scenario_path("tiny.yaml")))
    frame = sim.sensor_frame()
    sim.close()
    return StereoFeed(grids, grid_sub, pubs, infos, odom_pub, frame)
