"""Kinematic rover: unicycle on the terrain with a footprint/clearance rock model.

Motion: v [m/s] and omega [rad/s], clamped to the limits, integrated exactly along
the arc over each step. Height = ground height at the centre; pitch/roll from the
ground under the footprint (REP-103: roll about x forward, pitch about y left, so
positive pitch = nose down; R = Rz(yaw) Ry(pitch) Rx(roll)).

Rocks: the footprint is a disk of ``footprint_radius_m``. A rock whose (bounding
circle) footprint overlaps it is "in contact".
  * a rock protruding more than ``clearance_m`` stops the rover before it enters:
    ``stuck`` (latched) and one collision event;
  * a lower rock is passed over; each rock newly entering the footprint counts one
    collision event and adds ``rock_contact_cost`` to the true cost (events, not ticks).
  * ``field_collisions`` counts the events with rocks of a rock field; the rest are
    background rocks (scattered everywhere, small), which every route meets.
True cost = integral of C*(x, y) over the driven path length [cost*m] + contact costs.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Callable

import numpy as np

from nerf_nav.config_utils import doc_field, require
from nerf_nav.sim.geometry import pose_matrix, rotation_rpy  # noqa: F401 - their home; re-exported
from nerf_nav.sim.world import World

CostFn = Callable[[float, float], float]


@dataclasses.dataclass(frozen=True)
class RoverConfig:
    """Limits and footprint of the kinematic rover."""

    max_speed_m_s: float = doc_field(3.5, "forward speed limit [m/s] (paper arcs: 3.5)")
    min_speed_m_s: float = doc_field(-1.0, "reverse speed limit [m/s] (<= 0)")
    max_yaw_rate_rad_s: float = doc_field(0.5, "turn-rate limit [rad/s] (paper arcs: +-0.3)")
    clearance_m: float = doc_field(0.12, "rocks protruding more than this block the rover [m]")
    footprint_radius_m: float = doc_field(0.6, "radius of the rover footprint disk [m]")
    attitude_baseline_m: float = doc_field(0.6, "half-distance between terrain samples for pitch/roll [m]")
    rock_contact_cost: float = doc_field(1.0, "true cost added per passable-rock contact event [cost*m]")

    def __post_init__(self) -> None:
        require(self.max_speed_m_s > 0, "RoverConfig", "max_speed_m_s", self.max_speed_m_s, "must be > 0")
        require(self.min_speed_m_s <= 0, "RoverConfig", "min_speed_m_s", self.min_speed_m_s, "must be <= 0")
        require(self.max_yaw_rate_rad_s > 0, "RoverConfig", "max_yaw_rate_rad_s", self.max_yaw_rate_rad_s,
                "must be > 0")
        require(self.clearance_m > 0, "RoverConfig", "clearance_m", self.clearance_m, "must be > 0")
        require(self.footprint_radius_m > 0, "RoverConfig", "footprint_radius_m", self.footprint_radius_m,
                "must be > 0")
        require(self.attitude_baseline_m > 0, "RoverConfig", "attitude_baseline_m", self.attitude_baseline_m,
                "must be > 0")
        require(self.rock_contact_cost >= 0, "RoverConfig", "rock_contact_cost", self.rock_contact_cost, "must be >= 0")


@dataclasses.dataclass(frozen=True)
class RoverPose:
    """base_link pose in map: position [m] and REP-103 Euler angles [rad]."""

    x: float
    y: float
    z: float
    yaw: float
    pitch: float
    roll: float

    def as_tuple(self) -> tuple[float, float, float, float, float, float]:
        return (self.x, self.y, self.z, self.yaw, self.pitch, self.roll)

    def matrix(self) -> np.ndarray:
        """4x4 base_link-to-map transform."""
        return pose_matrix(self.x, self.y, self.z, self.yaw, self.pitch, self.roll)


def wrap_angle(a: float) -> float:
    """Angle in [-pi, pi) [rad]."""
    return (a + math.pi) % (2 * math.pi) - math.pi


class Rover:
    """Kinematic unicycle on ``world`` (see module docstring)."""

    def __init__(self, world: World, config: RoverConfig, x: float, y: float, yaw_rad: float,
                 cost_fn: CostFn | None = None) -> None:
        self.world = world
        self.config = config
        self._cost_fn = cost_fn
        self.x = float(x)
        self.y = float(y)
        self.yaw = wrap_angle(float(yaw_rad))
        self.v = 0.0  # current (clamped, actually driven) speed [m/s]
        self.omega = 0.0  # current yaw rate [rad/s]
        self.distance_m = 0.0
        self.true_cost = 0.0
        self.collisions = 0
        self.field_collisions = 0  # of those, with rocks of a rock field (not background rocks)
        self.stuck = False
        self.stuck_reason = ""
        self.contact_ids: frozenset[int] = frozenset()
        self.collision_events: list[tuple[float, float, int, bool]] = []  # (x, y, rock id, hazard)
        self.z, self.pitch, self.roll = self._attitude(self.x, self.y, self.yaw)
        self.contact_ids = frozenset(int(i) for i in self._contacts(self.x, self.y))

    # ------------------------------------------------------------ helpers
    def _attitude(self, x: float, y: float, yaw: float) -> tuple[float, float, float]:
        a = self.config.attitude_baseline_m
        c, s = math.cos(yaw), math.sin(yaw)
        px = np.array([x, x + a * c, x - a * c, x - a * s, x + a * s])
        py = np.array([y, y + a * s, y - a * s, y + a * c, y - a * c])
        z = self.world.ground_height_at(px, py)
        pitch = -math.atan2(z[1] - z[2], 2 * a)  # nose-up slope => negative pitch (REP-103)
        roll = math.atan2(z[3] - z[4], 2 * a)  # left side higher => positive roll (REP-103)
        return float(z[0]), pitch, roll

    def _contacts(self, x: float, y: float) -> np.ndarray:
        return self.world.rock_index.in_disk(x, y, self.config.footprint_radius_m)

    def pose(self) -> RoverPose:
        return RoverPose(self.x, self.y, self.z, self.yaw, self.pitch, self.roll)

    def cost_at(self, x: float, y: float) -> float:
        """C* (no lethal term) at a point [cost per m]; 0 without a cost function."""
        return float(self._cost_fn(x, y)) if self._cost_fn is not None else 0.0

    # ------------------------------------------------------------ motion
    def step(self, v_m_s: float, omega_rad_s: float, dt_s: float) -> float:
        """Drive ``dt_s`` seconds with the clamped command; returns the path length driven [m].

        A stuck rover does not move (v = omega = 0).
        """
        cfg = self.config
        if not dt_s > 0:
            return 0.0
        if self.stuck:
            self.v = self.omega = 0.0
            return 0.0
        v = min(max(float(v_m_s), cfg.min_speed_m_s), cfg.max_speed_m_s)
        w = min(max(float(omega_rad_s), -cfg.max_yaw_rate_rad_s), cfg.max_yaw_rate_rad_s)
        if not (math.isfinite(v) and math.isfinite(w)):
            v = w = 0.0
        yaw0 = self.yaw
        dyaw = w * dt_s
        if abs(dyaw) < 1e-9:
            nx = self.x + v * dt_s * math.cos(yaw0)
            ny = self.y + v * dt_s * math.sin(yaw0)
        else:
            rad = v / w
            nx = self.x + rad * (math.sin(yaw0 + dyaw) - math.sin(yaw0))
            ny = self.y - rad * (math.cos(yaw0 + dyaw) - math.cos(yaw0))
        ids = self._contacts(nx, ny)
        new = [int(i) for i in ids if int(i) not in self.contact_ids]
        heights = self.world.rocks.height
        hazards = [i for i in new if heights[i] > cfg.clearance_m]
        if hazards:
            rid = hazards[0]
            self.stuck = True
            self.collisions += 1
            self.field_collisions += int(self.world.rocks.field[rid] >= 0)
            self.collision_events.append((self.x, self.y, rid, True))
            self.stuck_reason = (f"blocked by rock {rid} (protrudes {heights[rid]:.2f} m > clearance "
                                 f"{cfg.clearance_m:.2f} m) at ({self.world.rocks.x[rid]:.1f}, "
                                 f"{self.world.rocks.y[rid]:.1f})")
            self.v = self.omega = 0.0
            return 0.0
        for rid in new:
            self.collisions += 1
            self.field_collisions += int(self.world.rocks.field[rid] >= 0)
            self.true_cost += cfg.rock_contact_cost
            self.collision_events.append((nx, ny, rid, False))
        self.contact_ids = frozenset(int(i) for i in ids)
        ds = abs(v) * dt_s
        mx, my = 0.5 * (self.x + nx), 0.5 * (self.y + ny)
        self.true_cost += self.cost_at(mx, my) * ds
        self.distance_m += ds
        self.x, self.y = nx, ny
        self.yaw = wrap_angle(yaw0 + dyaw)
        self.z, self.pitch, self.roll = self._attitude(self.x, self.y, self.yaw)
        self.v, self.omega = v, w
        return ds
