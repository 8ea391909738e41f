"""Rover kinematics and the footprint/clearance rock model."""
import math

import numpy as np
import pytest

from nerf_nav.errors import ConfigError
from nerf_nav.sim.rover import Rover, RoverConfig
from nerf_nav.sim.world import World

from sim_helpers import make_rocks


def _drive(rover, v, w, seconds, dt=0.05):
    for _ in range(int(round(seconds / dt))):
        rover.step(v, w, dt)


def test_rover_stuck_on_medium_rock(flat_region):
    rocks = make_rocks([10.0], [0.0], [0.2], radius=0.15)  # protrudes 0.2 m > 0.12 m clearance
    w = World.from_height_function(flat_region, lambda x, y: 0 * x, rocks=rocks)
    rover = Rover(w, RoverConfig(), 0.0, 0.0, 0.0)
    _drive(rover, 1.0, 0.0, 20.0)
    assert rover.stuck and rover.collisions == 1
    assert "clearance" in rover.stuck_reason
    # stopped just before the footprint touches the rock: 10 - 0.6 - 0.15 = 9.25 m
    assert 9.25 - 0.06 <= rover.x < 9.25
    x_stuck = rover.x
    _drive(rover, 1.0, 0.3, 5.0)  # commands no longer move it, no new events
    assert rover.x == x_stuck and rover.collisions == 1 and rover.v == 0.0


def test_rover_small_rocks_count_events_not_ticks(flat_region):
    xs = [5.0, 8.0, 11.0, 14.0, 17.0]
    rocks = make_rocks(xs, [0.3, -0.2, 0.0, 0.4, -0.5], [0.08] * 5, radius=0.07)
    w = World.from_height_function(flat_region, lambda x, y: 0 * x, rocks=rocks)
    cfg = RoverConfig(rock_contact_cost=2.0)
    rover = Rover(w, cfg, 0.0, 0.0, 0.0)
    _drive(rover, 1.0, 0.0, 25.0, dt=0.01)  # each rock stays in the footprint for ~130 ticks
    assert not rover.stuck
    assert rover.collisions == 5
    assert rover.true_cost == pytest.approx(5 * 2.0)  # flat ground without cost function: only contacts
    assert rover.distance_m == pytest.approx(25.0)


def test_rover_counts_rock_field_contacts_apart_from_background_rocks(flat_region):
    rocks = make_rocks([5.0, 8.0, 11.0], [0.0, 0.0, 0.0], [0.08, 0.08, 0.2], radius=0.07)
    rocks.field[:] = [-1, 0, 1]  # a background rock, then rocks of fields 0 and 1 (the last one blocks)
    w = World.from_height_function(flat_region, lambda x, y: 0 * x, rocks=rocks)
    rover = Rover(w, RoverConfig(), 0.0, 0.0, 0.0)
    _drive(rover, 1.0, 0.0, 15.0)
    assert rover.stuck and rover.collisions == 3 and rover.field_collisions == 2


def test_rover_clamps_and_integrates_arcs(flat_region):
    w = World.from_height_function(flat_region, lambda x, y: 0 * x)
    cfg = RoverConfig(max_speed_m_s=2.0, max_yaw_rate_rad_s=0.5)
    rover = Rover(w, cfg, 0.0, 0.0, 0.0)
    rover.step(10.0, 3.0, 0.1)
    assert (rover.v, rover.omega) == (2.0, 0.5)
    rover = Rover(w, cfg, 0.0, 0.0, 0.0)
    period = 2 * math.pi / 0.5
    _drive(rover, 1.0, 0.5, period, dt=period / 400)  # one full circle of radius 2 m
    assert math.hypot(rover.x, rover.y) < 1e-6
    assert rover.distance_m == pytest.approx(2 * math.pi * 2.0)


def test_rover_attitude_follows_terrain(flat_region):
    w = World.from_height_function(flat_region, lambda x, y: 0.2 * x + 0.1 * y)
    east = Rover(w, RoverConfig(), 0.0, 0.0, 0.0)  # heading uphill in x, left (north) side higher
    assert east.z == pytest.approx(0.0, abs=1e-6)
    assert east.pitch == pytest.approx(-math.atan(0.2), abs=1e-4)  # nose up => negative pitch (REP-103)
    assert east.roll == pytest.approx(math.atan(0.1), abs=1e-4)  # left side up => positive roll
    east.step(1.0, 0.0, 1.0)
    assert east.z == pytest.approx(0.2, abs=1e-4)


def test_rover_true_cost_integrates_cost_field(flat_region):
    w = World.from_height_function(flat_region, lambda x, y: 0 * x)
    rover = Rover(w, RoverConfig(), 0.0, 0.0, 0.0, cost_fn=lambda x, y: 0.5 if x > 5 else 0.1)
    _drive(rover, 1.0, 0.0, 10.0, dt=0.1)
    assert rover.true_cost == pytest.approx(5 * 0.1 + 5 * 0.5, abs=1e-9)


def test_rover_config_rejects_bad_values():
    with pytest.raises(ConfigError, match="clearance_m"):
        RoverConfig(clearance_m=0.0)
    with pytest.raises(ConfigError, match="min_speed_m_s"):
        RoverConfig(min_speed_m_s=1.0)
