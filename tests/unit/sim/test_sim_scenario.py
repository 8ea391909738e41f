"""Scenario YAMLs: shipped files, the paper's geometry, and clear errors."""
import math

import numpy as np
import pytest
import yaml

from nerf_nav.errors import ScenarioError
from nerf_nav.sim.scenario import load_scenario, scenarios_dir
from nerf_nav.sim.terrain import in_rock_field


def _segment_crosses_field(sc) -> bool:
    t = np.linspace(0, 1, 2001)
    x = sc.start.x + t * (sc.goal[0] - sc.start.x)
    y = sc.start.y + t * (sc.goal[1] - sc.start.y)
    return any(bool(np.any(in_rock_field(f, x, y))) for f in sc.rock_fields)


def test_scenario_shipped_files_load():
    names = sorted(p.stem for p in scenarios_dir().glob("*.yaml"))
    assert {"small_rocks", "medium_rocks", "tiny"} <= set(names)
    for n in names:
        sc = load_scenario(n)
        assert sc.name == n


def test_scenario_paper_pair_same_mission_different_rocks():
    small, medium = load_scenario("small_rocks"), load_scenario("medium_rocks")
    assert (small.start, small.goal) == (medium.start, medium.goal)
    assert abs(small.start_goal_distance_m - 345.0) < 5.0
    assert small.goal_tolerance_m == 10.0
    assert small.rock_fields[0].diameter_m == (0.1, 0.2)
    assert medium.rock_fields[0].diameter_m == (0.2, 0.4)
    assert small.region.width_m >= 600 and small.region.height_m >= 300
    assert _segment_crosses_field(small) and _segment_crosses_field(medium)


def test_scenario_tiny_is_small_and_blocked():
    sc = load_scenario("tiny")
    assert sc.region.width_m * sc.region.height_m <= 130 * 90
    assert abs(sc.start_goal_distance_m - 70.0) < 5.0
    assert _segment_crosses_field(sc)


def test_scenario_seed_override_changes_only_seed():
    a, b = load_scenario("tiny"), load_scenario("tiny", seed=7)
    assert b.seed == 7 and a.seed == 0
    assert (a.start, a.goal, a.rock_fields, a.terrain_seed) == (b.start, b.goal, b.rock_fields, b.terrain_seed)


def _write(tmp_path, data) -> str:
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(data))
    return str(p)


def _base() -> dict:
    return yaml.safe_load((scenarios_dir() / "tiny.yaml").read_text())


def test_scenario_missing_file_names_it(tmp_path):
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario(tmp_path / "nope.yaml")


@pytest.mark.parametrize("mutate, pattern", [
    (lambda d: d.update(bogus=1), "unknown keys.*bogus"),
    (lambda d: d.pop("goal"), "missing required key 'goal'"),
    (lambda d: d["region"].update(x_max=-5.0), "x_max"),
    (lambda d: d["terrain"].update(resolutoin_m=0.1), "terrain.*unknown keys"),
    (lambda d: d["rock_fields"][0].update(diameter_m=[0.5, 0.1]), "diameter_m"),
    (lambda d: d.update(goal={"x": 1000.0, "y": 0.0}), "goal"),
    (lambda d: d["sun"].update(elevation_deg=-3), "elevation_deg"),
])
def test_scenario_bad_content_raises_scenario_error(tmp_path, mutate, pattern):
    data = _base()
    mutate(data)
    with pytest.raises(ScenarioError, match=pattern):
        load_scenario(_write(tmp_path, data))


def test_scenario_bad_yaml_raises(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("name: [unclosed\n")
    with pytest.raises(ScenarioError, match="YAML"):
        load_scenario(p)


def test_scenario_ellipse_field(tmp_path):
    data = _base()
    data["rock_fields"] = [{"name": "e", "ellipse": [60, 40, 10, 5, math.pi / 2], "density_per_m2": 0.1,
                            "diameter_m": [0.2, 0.3]}]
    sc = load_scenario(_write(tmp_path, data))
    f = sc.rock_fields[0]
    # rotated by 90 deg: the 10 m semi-axis points north
    assert in_rock_field(f, np.array([60.0]), np.array([49.0]))[0]
    assert not in_rock_field(f, np.array([69.0]), np.array([40.0]))[0]
