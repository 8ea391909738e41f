"""Headless lunar simulator core: terrain, rocks, cameras, renderer, rover.

No rclpy anywhere in this package; ``nerf_nav.nodes.sim_node`` wraps ``Simulation``.
Modules: scenario (YAML), terrain (re-exports heightfield, craters, rocks, rock_index,
sun_horizon), world (queries and ground truth), geometry (pose helpers), camera (pinhole,
stereo rig, CameraInfo), renderer (moderngl/EGL), aerial (NeRF capture,
transforms.json), rover (kinematics, rock contacts), simulation (the core object),
lockstep (sim_node's run loop). See docs/sim.md.
"""
from nerf_nav.sim.camera import PinholeCamera, StereoRig, camera_info
from nerf_nav.sim.rover import Rover, RoverConfig, RoverPose
from nerf_nav.sim.scenario import Scenario, load_scenario
from nerf_nav.sim.simulation import SimStatus, Simulation, SimulationConfig, StereoFrame
from nerf_nav.sim.world import GroundTruth, GroundTruthConfig, World

__all__ = ["GroundTruth", "GroundTruthConfig", "PinholeCamera", "Rover", "RoverConfig", "RoverPose", "Scenario",
           "SimStatus", "Simulation", "SimulationConfig", "StereoFrame", "StereoRig", "World", "camera_info",
           "load_scenario"]
