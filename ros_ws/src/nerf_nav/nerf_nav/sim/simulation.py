"""The simulator core that ``sim_node`` wraps: world + rover + stereo rig + renderer.

No rclpy. The node calls, per lockstep cycle (docs/method.md section 8: every 5 s):
    frame = sim.sensor_frame()          # stereo pair + depth + pose at sim time t
    ... planning answers with (v, omega) ...
    sim.apply_command(v, omega)
    sim.advance(replan_period_s)        # integrates in physics_dt_s steps
    status = sim.status()

Determinism: the same scenario (incl. seed), config and command sequence give the
same trajectory, costs and images (image noise comes from an RNG seeded by the
scenario's seeds, drawn once per sensor frame).
"""
from __future__ import annotations

import dataclasses
import logging
import math
from typing import Any, Callable

import numpy as np

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import ConfigError, InputError
from nerf_nav.planning.grid import Grid2D
from nerf_nav.sim.camera import StereoRig, camera_info
from nerf_nav.sim.rover import Rover, RoverConfig
from nerf_nav.sim.scenario import Scenario
from nerf_nav.sim.world import World

_LOG = logging.getLogger(__name__)

PerceivedCostFn = Callable[[float, float], "float | None"]

STATES = ("waiting", "driving", "goal_reached", "stuck", "timeout")


@dataclasses.dataclass(frozen=True)
class SimulationConfig:
    """Everything the simulation core needs besides the scenario."""

    physics_dt_s: float = doc_field(0.05, "integration step of the rover [s]")
    cost_cell_m: float = doc_field(1.0, "cell size of the true-cost grid C* integrated along the path [m]")
    stop_at_goal: bool = doc_field(True, "freeze the rover once within goal_tolerance_m of the goal")
    max_sim_time_s: float = doc_field(900.0, "sim-time budget; state 'timeout' after it [s] (0 = none); 900 s is "
                                      "3x the paper's runs")
    render_depth: bool = doc_field(True, "render the left z-depth image with each sensor frame")
    shadow_map_size: int = doc_field(1024, "side of the sun shadow map [texels]")
    shadow_max_distance_m: float = doc_field(40.0, "shadows are computed up to this distance from the camera [m]")
    rock_max_distance_m: float = doc_field(120.0, "rocks farther from the camera are not drawn [m]")
    stereo: StereoRig = doc_field(StereoRig(), "stereo camera rig (resolution, baseline, mount, noise)")
    rover: RoverConfig = doc_field(RoverConfig(), "rover limits and footprint")

    def __post_init__(self) -> None:
        require(self.physics_dt_s > 0, "SimulationConfig", "physics_dt_s", self.physics_dt_s, "must be > 0")
        require(self.cost_cell_m > 0, "SimulationConfig", "cost_cell_m", self.cost_cell_m, "must be > 0")
        require(self.max_sim_time_s >= 0, "SimulationConfig", "max_sim_time_s", self.max_sim_time_s, "must be >= 0")
        require(self.shadow_map_size >= 64, "SimulationConfig", "shadow_map_size", self.shadow_map_size,
                "must be >= 64")
        require(self.shadow_max_distance_m > 0, "SimulationConfig", "shadow_max_distance_m",
                self.shadow_max_distance_m, "must be > 0")
        require(self.rock_max_distance_m > 0, "SimulationConfig", "rock_max_distance_m", self.rock_max_distance_m,
                "must be > 0")
        require(isinstance(self.stereo, StereoRig), "SimulationConfig", "stereo", self.stereo, "must be a StereoRig")
        require(isinstance(self.rover, RoverConfig), "SimulationConfig", "rover", self.rover, "must be a RoverConfig")

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> "SimulationConfig":
        """Build from a (possibly nested) mapping: top-level fields plus ``stereo: {...}``, ``rover: {...}``.

        Raises:
            ConfigError: unknown keys (typos) or invalid values.
        """
        values = dict(values or {})
        nested = {"stereo": StereoRig, "rover": RoverConfig}
        for key, sub in nested.items():
            if key in values and isinstance(values[key], dict):
                names = {f.name for f in dataclasses.fields(sub)}
                unknown = sorted(set(values[key]) - names)
                if unknown:
                    raise ConfigError(f"{sub.__name__}: unknown keys {unknown}; known: {sorted(names)}")
                values[key] = sub(**values[key])
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise ConfigError(f"SimulationConfig: unknown keys {unknown}; known: {sorted(names)}")
        return cls(**values)


@dataclasses.dataclass(frozen=True)
class StereoFrame:
    """One sensor frame: rectified stereo pair, left depth and the pose they were taken at."""

    stamp_s: float  # sim time [s]
    frame_index: int  # 0, 1, ...
    left_rgb: np.ndarray  # (H, W, 3) uint8, with sensor noise
    right_rgb: np.ndarray  # (H, W, 3) uint8, with sensor noise
    left_depth: np.ndarray | None  # (H, W) float32 true z-depth of the left camera [m], +inf = sky
    pose: tuple[float, float, float, float, float, float]  # base_link in map: x, y, z [m], yaw, pitch, roll [rad]
    map_to_base: np.ndarray  # (4, 4) base_link-to-map transform
    base_to_left: np.ndarray  # (4, 4) left camera (OpenCV optical) -> base_link transform
    base_to_right: np.ndarray  # (4, 4) right camera (OpenCV optical) -> base_link transform
    left_info: dict  # camera_info(rig, 'left')
    right_info: dict  # camera_info(rig, 'right')


@dataclasses.dataclass(frozen=True)
class SimStatus:
    """State of the rover and of the run (mirrors nerf_nav_msgs/RoverStatus)."""

    sim_time_s: float
    pose: tuple[float, float, float, float, float, float]  # x, y, z [m], yaw, pitch, roll [rad]
    speed_m_s: float
    yaw_rate_rad_s: float
    distance_m: float
    true_cost: float  # [cost*m]
    perceived_cost: float  # [cost*m]
    collisions: int
    field_collisions: int  # of those, with rocks of a rock field
    stuck: bool
    goal_reached: bool
    distance_to_goal_m: float
    state: str  # one of STATES
    message: str
    frames: int
    commands: int


class Simulation:
    """World, rover, stereo rig and renderer of one run (see module docstring)."""

    def __init__(self, scenario: Scenario, config: SimulationConfig | None = None, world: World | None = None) -> None:
        """Args:
            scenario: site, mission and seeds.
            config: simulation settings (default ``SimulationConfig()``).
            world: a pre-built ``World.from_scenario(scenario)`` to share (optional).
        """
        self.scenario = scenario
        self.config = config or SimulationConfig()
        self.world = world or World.from_scenario(scenario)
        gt = self.world.ground_truth(self.config.cost_cell_m)
        self._cost_gt = gt
        st = scenario.start
        self.rover = Rover(self.world, self.config.rover, st.x, st.y, st.yaw_rad,
                           cost_fn=lambda x, y: float(gt.lookup(gt.passable_cost, np.array(x), np.array(y), 0.0)))
        self.goal = (float(scenario.goal[0]), float(scenario.goal[1]))
        self.goal_tolerance_m = float(scenario.goal_tolerance_m)
        self._time_ns = 0  # sim time kept in integer nanoseconds: no drift, exact ROS stamps
        self.perceived_cost = 0.0
        self.frames = 0
        self.commands = 0
        self._cmd = (0.0, 0.0)
        self._perceived_fn: PerceivedCostFn | None = None
        self._renderer = None
        self._noise_rng = np.random.default_rng([scenario.terrain_seed, scenario.seed, 4])
        self._state = "waiting"
        self._message = "no command yet"
        _LOG.info("simulation %s seed %d: start (%.1f, %.1f), goal (%.1f, %.1f), dt %.3f s, %d rocks",
                  scenario.name, scenario.seed, st.x, st.y, *self.goal, self.config.physics_dt_s, len(self.world.rocks))

    @property
    def sim_time_ns(self) -> int:
        """Simulated time since the start [ns] (exact; use it for message stamps)."""
        return self._time_ns

    @property
    def sim_time_s(self) -> float:
        """Simulated time since the start [s] (a multiple of 1 ns)."""
        return self._time_ns * 1e-9

    # ------------------------------------------------------------ rendering
    @property
    def renderer(self):
        """The lazily created ``TerrainRenderer`` (raises RendererUnavailableError without EGL)."""
        if self._renderer is None:
            from nerf_nav.sim.renderer import TerrainRenderer

            c = self.config
            self._renderer = TerrainRenderer(self.world, shadow_map_size=c.shadow_map_size,
                                             shadow_max_distance_m=c.shadow_max_distance_m,
                                             rock_max_distance_m=c.rock_max_distance_m)
        return self._renderer

    def true_costmap(self) -> Grid2D:
        """The true cost C* over the scenario's region at cost_cell_m cells, as a Grid2D in map
        (the oracle's global costmap; lethal cells at GroundTruthConfig.lethal_cost)."""
        gt = self._cost_gt
        return Grid2D(gt.cost, gt.resolution_m, float(gt.origin_xy[0]), float(gt.origin_xy[1]))

    def sensor_frame(self) -> StereoFrame:
        """Render the stereo pair at the current pose (advances nothing but the frame counter)."""
        rig = self.config.stereo
        pose = self.rover.pose()
        t_map_base = pose.matrix()
        st = self.renderer.render_stereo(t_map_base, rig, with_depth=self.config.render_depth)
        left, right = st.left_rgb, st.right_rgb
        if rig.noise_std_dn > 0:
            left = self._add_noise(left, rig.noise_std_dn)
            right = self._add_noise(right, rig.noise_std_dn)
        frame = StereoFrame(stamp_s=self.sim_time_s, frame_index=self.frames, left_rgb=left, right_rgb=right,
                            left_depth=st.left_depth, pose=pose.as_tuple(), map_to_base=t_map_base,
                            base_to_left=rig.base_to_camera("left"), base_to_right=rig.base_to_camera("right"),
                            left_info=camera_info(rig, "left"), right_info=camera_info(rig, "right"))
        self.frames += 1
        return frame

    def _add_noise(self, img: np.ndarray, std: float) -> np.ndarray:
        noisy = self._noise_rng.standard_normal(img.shape, dtype=np.float32)
        noisy *= std
        noisy += img
        np.rint(noisy, out=noisy)
        np.clip(noisy, 0, 255, out=noisy)
        return noisy.astype(np.uint8)

    # ------------------------------------------------------------ control
    def set_goal(self, x: float, y: float, tolerance_m: float | None = None) -> None:
        """Replace the mission goal (e.g. from /goal_pose) [m]."""
        if not (math.isfinite(x) and math.isfinite(y)):
            raise InputError(f"goal ({x}, {y}) must be finite")
        self.goal = (float(x), float(y))
        if tolerance_m is not None:
            if not tolerance_m > 0:
                raise InputError(f"tolerance_m={tolerance_m!r} must be > 0")
            self.goal_tolerance_m = float(tolerance_m)

    def set_perceived_cost_lookup(self, fn: PerceivedCostFn | None) -> None:
        """fn(x, y) -> local-costmap cost at a map point, or None where unknown; integrated along the path."""
        self._perceived_fn = fn

    def apply_command(self, v_m_s: float, omega_rad_s: float) -> None:
        """Set the velocity command held until the next call (clamped by the rover) [m/s, rad/s]."""
        if not (math.isfinite(v_m_s) and math.isfinite(omega_rad_s)):
            raise InputError(f"command ({v_m_s}, {omega_rad_s}) must be finite")
        self._cmd = (float(v_m_s), float(omega_rad_s))
        self.commands += 1
        if self._state == "waiting":
            self._state, self._message = "driving", ""

    def _terminal(self) -> bool:
        return self._state in ("goal_reached", "stuck", "timeout")

    def advance(self, duration_s: float) -> SimStatus:
        """Integrate the held command for ``duration_s`` of sim time in ``physics_dt_s`` steps."""
        if not duration_s >= 0 or not math.isfinite(duration_s):
            raise InputError(f"duration_s={duration_s!r} must be finite and >= 0")
        dt = self.config.physics_dt_s
        n_full = int(math.floor(duration_s / dt + 1e-9))
        steps = [dt] * n_full
        rest = duration_s - n_full * dt
        if rest > 1e-9:
            steps.append(rest)
        for h in steps:
            self._step(h)
        return self.status()

    def _step(self, dt: float) -> None:
        r = self.rover
        frozen = self._terminal() and (self._state != "goal_reached" or self.config.stop_at_goal)
        v, w = (0.0, 0.0) if frozen else self._cmd
        x0, y0 = r.x, r.y
        ds = r.step(v, w, dt) if not frozen else r.step(0.0, 0.0, dt)
        if ds > 0 and self._perceived_fn is not None:
            c = self._perceived_fn(0.5 * (x0 + r.x), 0.5 * (y0 + r.y))
            if c is not None and math.isfinite(c):
                self.perceived_cost += float(c) * ds
        self._time_ns += int(round(dt * 1e9))
        if self._terminal():
            return
        if r.stuck:
            self._state, self._message = "stuck", r.stuck_reason
        elif self.distance_to_goal() <= self.goal_tolerance_m:
            self._state = "goal_reached"
            self._message = f"within {self.goal_tolerance_m:.1f} m of the goal at t = {self.sim_time_s:.1f} s"
        elif self.config.max_sim_time_s > 0 and self.sim_time_s >= self.config.max_sim_time_s:
            self._state, self._message = "timeout", f"sim-time budget {self.config.max_sim_time_s:.0f} s exhausted"

    # ------------------------------------------------------------ status
    def distance_to_goal(self) -> float:
        return math.hypot(self.goal[0] - self.rover.x, self.goal[1] - self.rover.y)

    def status(self) -> SimStatus:
        r = self.rover
        return SimStatus(sim_time_s=self.sim_time_s, pose=r.pose().as_tuple(), speed_m_s=r.v, yaw_rate_rad_s=r.omega,
                         distance_m=r.distance_m, true_cost=r.true_cost, perceived_cost=self.perceived_cost,
                         collisions=r.collisions, field_collisions=r.field_collisions, stuck=r.stuck, goal_reached=self._state == "goal_reached",
                         distance_to_goal_m=self.distance_to_goal(), state=self._state, message=self._message,
                         frames=self.frames, commands=self.commands)

    def close(self) -> None:
        """Release the GL context."""
        if self._renderer is not None:
            self._renderer.release()
            self._renderer = None
