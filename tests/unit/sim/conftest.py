"""Fixtures of the simulator-core tests: small worlds and shared renderers (seeded, no ROS)."""
from __future__ import annotations

import numpy as np
import pytest

from nerf_nav.sim.scenario import Region, load_scenario
from nerf_nav.sim.terrain import RockSet
from nerf_nav.sim.world import World


def make_rocks(xs, ys, heights, radius=0.15, ground=0.0) -> RockSet:
    """Round hemi-ellipsoid rocks at (xs, ys) with given protrusions [m] on flat ground."""
    xs = np.asarray(xs, dtype=float)
    n = xs.size
    r = np.full(n, radius)
    return RockSet(x=xs, y=np.asarray(ys, dtype=float), z_base=np.full(n, ground), r1=r, r2=r.copy(),
                   yaw=np.zeros(n), height=np.asarray(heights, dtype=float), diameter=2 * r, albedo=np.full(n, 0.5),
                   field=np.zeros(n, dtype=np.int32))


@pytest.fixture(scope="session")
def tiny_scenario():
    return load_scenario("tiny")


@pytest.fixture(scope="session")
def tiny_world(tiny_scenario):
    return World.from_scenario(tiny_scenario)


@pytest.fixture(scope="session")
def flat_region():
    return Region(x_min=-50.0, y_min=-50.0, x_max=50.0, y_max=50.0)
