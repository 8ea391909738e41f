"""Shipped scenarios and their simulated worlds, loaded once per test session."""
from __future__ import annotations

import functools

from nerf_nav.paths import scenario_path
from nerf_nav.sim.scenario import Scenario, load_scenario
from nerf_nav.sim.world import World


@functools.lru_cache(maxsize=None)
def scenario_and_world(name: str) -> tuple[Scenario, World]:
    """(scenario, world) of a shipped scenario file name, e.g. "small_rocks.yaml"."""
    sc = load_scenario(scenario_path(name))
    return sc, World.from_scenario(sc)
