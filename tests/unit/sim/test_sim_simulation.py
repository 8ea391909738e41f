"""The simulation core: frames, commands, costs, goal/stuck states, determinism."""
import dataclasses
import math

import numpy as np
import pytest

from nerf_nav.errors import ConfigError, InputError
from nerf_nav.sim.camera import StereoRig
from nerf_nav.sim.simulation import Simulation, SimulationConfig

SMALL_RIG = StereoRig(width=96, height=72)


@pytest.fixture(scope="module")
def sim_pair(tiny_scenario, tiny_world):
    cfg = SimulationConfig(stereo=SMALL_RIG)
    return [Simulation(tiny_scenario, cfg, world=tiny_world) for _ in range(2)]


def _script(sim, seconds_each=2.0):
    for v, w in [(2.0, 0.0), (3.0, 0.2), (1.0, -0.3), (3.5, 0.05)]:
        sim.apply_command(v, w)
        sim.advance(seconds_each)
    return sim.status()


def test_simulation_deterministic(tiny_scenario, tiny_world):
    cfg = SimulationConfig(stereo=SMALL_RIG)
    a = Simulation(tiny_scenario, cfg, world=tiny_world)
    b = Simulation(tiny_scenario, cfg, world=tiny_world)
    sa, sb = _script(a), _script(b)
    assert sa == sb
    assert sa.distance_m > 10.0 and sa.sim_time_s == pytest.approx(8.0)
    fa, fb = a.sensor_frame(), b.sensor_frame()
    np.testing.assert_array_equal(fa.left_rgb, fb.left_rgb)  # noise is seeded too
    np.testing.assert_array_equal(fa.right_rgb, fb.right_rgb)
    a.close()
    b.close()


def test_simulation_sensor_frame_contents(sim_pair):
    sim = sim_pair[0]
    f = sim.sensor_frame()
    assert f.left_rgb.shape == (72, 96, 3) and f.right_rgb.dtype == np.uint8
    assert f.left_depth.shape == (72, 96) and f.left_depth.dtype == np.float32
    assert f.stamp_s == sim.sim_time_s and f.frame_index == 0
    np.testing.assert_allclose(f.map_to_base[:3, 3], f.pose[:3])
    np.testing.assert_allclose(f.base_to_left, SMALL_RIG.base_to_camera("left"))
    assert f.right_info["P"][0, 3] == pytest.approx(-f.right_info["K"][0, 0] * SMALL_RIG.baseline_m)
    # the ground straight ahead is seen at the depth the mount geometry predicts (flat-ish start area)
    v_row = int(SMALL_RIG.height * 0.9)
    assert 1.0 < f.left_depth[v_row, 48] < 6.0
    assert sim.sensor_frame().frame_index == 1 and sim.status().frames == 2


def test_simulation_perceived_cost_and_goal(tiny_scenario, tiny_world):
    sc = dataclasses.replace(tiny_scenario, goal=(tiny_scenario.start.x, tiny_scenario.start.y + 20.0))
    sim = Simulation(sc, SimulationConfig(stereo=SMALL_RIG), world=tiny_world)
    calls = []

    def lookup(x, y):
        calls.append((x, y))
        return None if x < sc.start.x else 2.0

    sim.set_perceived_cost_lookup(lookup)
    assert sim.status().state == "waiting"
    sim.apply_command(2.0, 0.0)
    sim.rover.yaw = math.pi / 2  # face the goal (north)
    st = sim.advance(10.0)
    assert st.state == "goal_reached" and st.goal_reached
    assert st.distance_to_goal_m <= sc.goal_tolerance_m
    assert st.perceived_cost == pytest.approx(2.0 * st.distance_m, rel=1e-6)
    assert st.true_cost > 0 and calls
    before = sim.rover.x, sim.rover.y
    sim.advance(3.0)  # frozen at the goal
    assert (sim.rover.x, sim.rover.y) == before


def test_simulation_stuck_in_medium_field(tiny_scenario, tiny_world):
    sim = Simulation(tiny_scenario, SimulationConfig(stereo=SMALL_RIG), world=tiny_world)
    sim.apply_command(3.5, 0.0)  # straight east into the field between start and goal
    st = sim.advance(40.0)
    assert st.state == "stuck" and st.stuck and st.collisions >= 1
    assert 52.0 - 1.0 < st.pose[0] < 68.0  # stopped at the field
    assert "clearance" in st.message


def test_simulation_config_validation():
    with pytest.raises(ConfigError, match="physics_dt_s"):
        SimulationConfig(physics_dt_s=0.0)
    cfg = SimulationConfig.from_dict({"physics_dt_s": 0.1, "stereo": {"baseline_m": 0.6},
                                      "rover": {"clearance_m": 0.2}})
    assert cfg.stereo.baseline_m == 0.6 and cfg.rover.clearance_m == 0.2
    with pytest.raises(ConfigError, match="unknown"):
        SimulationConfig.from_dict({"stereo": {"baseline": 0.6}})


def test_simulation_rejects_bad_commands(sim_pair):
    with pytest.raises(InputError):
        sim_pair[1].apply_command(float("nan"), 0.0)
    with pytest.raises(InputError):
        sim_pair[1].advance(-1.0)


def test_simulation_stereo_pair_matches_depth_and_baseline(tiny_scenario, tiny_world):
    """Block matching on a rendered pair recovers disparity = fx * B / z with B read from P."""
    import cv2

    sim = Simulation(tiny_scenario, SimulationConfig(), world=tiny_world)
    f = sim.sensor_frame()
    sim.close()
    left = cv2.cvtColor(f.left_rgb, cv2.COLOR_RGB2GRAY)
    right = cv2.cvtColor(f.right_rgb, cv2.COLOR_RGB2GRAY)
    sgbm = cv2.StereoSGBM_create(minDisparity=0, numDisparities=160, blockSize=7, P1=8 * 49, P2=32 * 49,
                                 uniquenessRatio=5, mode=cv2.STEREO_SGBM_MODE_HH)
    disp = sgbm.compute(left, right).astype(np.float32) / 16.0
    fx = f.right_info["P"][0, 0]
    baseline = -f.right_info["P"][0, 3] / fx
    expected = fx * baseline / f.left_depth
    ok = (disp > 0) & np.isfinite(expected)
    assert ok.mean() > 0.3  # enough texture to match
    err = np.abs(disp - expected)[ok]
    assert np.median(err) < 1.0  # [px]; a wrong baseline sign/scale or camera offset breaks this


def test_sim_node_and_rover_yaml_match_config_defaults(repo_root):
    import yaml

    config = repo_root / "ros_ws/src/nerf_nav/config"
    params = yaml.safe_load((config / "sim_node.yaml").read_text())["sim_node"]["ros__parameters"]
    shared = yaml.safe_load((config / "rover.yaml").read_text())["/**"]["ros__parameters"]
    params["stereo"] = {**shared["stereo"], **params["stereo"]}  # what the node gets: rig from rover.yaml
    ours = {k: v for k, v in params.items() if k in {f.name for f in dataclasses.fields(SimulationConfig)}}
    assert SimulationConfig.from_dict(ours) == SimulationConfig()


def test_simulation_timeout_and_exact_time(tiny_scenario, tiny_world):
    sim = Simulation(tiny_scenario, SimulationConfig(stereo=SMALL_RIG, max_sim_time_s=2.0), world=tiny_world)
    sim.apply_command(0.5, 0.0)
    for _ in range(30):
        sim.advance(0.1)  # 0.1 s is not exact in binary: time must still not drift
    assert sim.sim_time_ns == 3_000_000_000
    st = sim.status()
    assert st.state == "timeout" and "budget" in st.message
