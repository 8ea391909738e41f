"""Fixtures of the simulator-core tests: the tiny scenario and world, a flat test region (no ROS)."""
from __future__ import annotations

import pytest

from nerf_nav.sim.scenario import Region, load_scenario
from nerf_nav.sim.world import World


@pytest.fixture(scope="session")
def tiny_scenario():
    return load_scenario("tiny")


@pytest.fixture(scope="session")
def tiny_world(tiny_scenario):
    return World.from_scenario(tiny_scenario)


@pytest.fixture(scope="session")
def flat_region():
    return Region(x_min=-50.0, y_min=-50.0, x_max=50.0, y_max=50.0)
