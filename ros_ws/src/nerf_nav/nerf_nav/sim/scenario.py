"""Scenario files of the simulator (docs/method.md section 8: the paper's lunar experiment).

A scenario is one YAML file under ``ros_ws/src/nerf_nav/config/scenarios/``: the
terrain seed, the global region, start and goal, rock fields, background rocks,
craters and the sun. A new scenario is a new YAML, never a code change. The
schema is documented in ``docs/sim.md``; every key is optional except ``name``,
``region``, ``start`` and ``goal``.

Two seeds:
  * ``terrain_seed`` fixes the large-scale relief and the craters (the *site*).
  * ``seed`` (the run seed; ``load_scenario(path, seed=...)`` overrides it) fixes
    the details: rock placement inside the fields, fine relief, sensor noise.
    Changing it never moves the fields, the start or the goal (the *intent*).

Map frame: x east, y north, z up, metres (REP-103).
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import yaml

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import ConfigError, ScenarioError


@dataclasses.dataclass(frozen=True)
class Region:
    """Axis-aligned rectangle in map metres (x east, y north)."""

    x_min: float = doc_field(0.0, "west edge [m]")
    y_min: float = doc_field(0.0, "south edge [m]")
    x_max: float = doc_field(600.0, "east edge [m]")
    y_max: float = doc_field(300.0, "north edge [m]")

    def __post_init__(self) -> None:
        require(self.x_max > self.x_min, "Region", "x_max", self.x_max, "must exceed x_min")
        require(self.y_max > self.y_min, "Region", "y_max", self.y_max, "must exceed y_min")

    @property
    def width_m(self) -> float:
        return self.x_max - self.x_min

    @property
    def height_m(self) -> float:
        return self.y_max - self.y_min

    @property
    def center(self) -> tuple[float, float]:
        return (0.5 * (self.x_min + self.x_max), 0.5 * (self.y_min + self.y_max))

    def as_tuple(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) [m]."""
        return (self.x_min, self.y_min, self.x_max, self.y_max)

    def contains(self, x: float, y: float) -> bool:
        return self.x_min <= x <= self.x_max and self.y_min <= y <= self.y_max


@dataclasses.dataclass(frozen=True)
class Pose2D:
    """Planar pose in map."""

    x: float = doc_field(0.0, "east [m]")
    y: float = doc_field(0.0, "north [m]")
    yaw_rad: float = doc_field(0.0, "heading, counter-clockwise from +x (east) [rad]")


@dataclasses.dataclass(frozen=True)
class RockField:
    """A patch of rocks: a polygon or an ellipse, a density and a diameter range."""

    name: str = doc_field("field", "label of the field (for plots and logs)")
    polygon: tuple[tuple[float, float], ...] = doc_field((), "vertices (x, y) [m] in map; empty if ellipse")
    ellipse: tuple[float, float, float, float, float] | None = doc_field(
        None, "(cx [m], cy [m], semi-axis a [m], semi-axis b [m], angle [rad] of a from +x); None if polygon")
    density_per_m2: float = doc_field(0.3, "mean number of rocks per square metre [1/m^2]")
    diameter_m: tuple[float, float] = doc_field((0.2, 0.4), "min and max rock diameter [m] (log-uniform)")

    def __post_init__(self) -> None:
        has_poly = len(self.polygon) > 0
        require(has_poly != (self.ellipse is not None), "RockField", "polygon/ellipse",
                (self.polygon, self.ellipse), "give exactly one of polygon or ellipse")
        if has_poly:
            require(len(self.polygon) >= 3, "RockField", "polygon", self.polygon, "needs >= 3 vertices")
        else:
            require(len(self.ellipse) == 5 and self.ellipse[2] > 0 and self.ellipse[3] > 0,
                    "RockField", "ellipse", self.ellipse, "needs (cx, cy, a>0, b>0, angle_rad)")
        require(self.density_per_m2 >= 0, "RockField", "density_per_m2", self.density_per_m2, "must be >= 0")
        require(len(self.diameter_m) == 2 and 0 < self.diameter_m[0] <= self.diameter_m[1],
                "RockField", "diameter_m", self.diameter_m, "needs 0 < min <= max")

    def outline(self, n: int = 64) -> list[tuple[float, float]]:
        """Closed outline as vertices (x, y) [m] (the polygon or n ellipse points)."""
        if self.polygon:
            return [tuple(p) for p in self.polygon]
        cx, cy, a, b, ang = self.ellipse  # type: ignore[misc]
        ca, sa = math.cos(ang), math.sin(ang)
        pts = []
        for k in range(n):
            t = 2 * math.pi * k / n
            u, v = a * math.cos(t), b * math.sin(t)
            pts.append((cx + ca * u - sa * v, cy + sa * u + ca * v))
        return pts


@dataclasses.dataclass(frozen=True)
class BackgroundRocks:
    """Rocks scattered over the whole terrain (outside and inside the fields)."""

    density_per_m2: float = doc_field(0.003, "mean number of rocks per square metre [1/m^2]")
    diameter_m: tuple[float, float] = doc_field((0.05, 0.18), "min and max diameter [m] (log-uniform)")

    def __post_init__(self) -> None:
        require(self.density_per_m2 >= 0, "BackgroundRocks", "density_per_m2", self.density_per_m2, "must be >= 0")
        require(len(self.diameter_m) == 2 and 0 < self.diameter_m[0] <= self.diameter_m[1],
                "BackgroundRocks", "diameter_m", self.diameter_m, "needs 0 < min <= max")


@dataclasses.dataclass(frozen=True)
class TerrainParams:
    """Procedural relief (fractal base + fine detail) and regolith albedo."""

    resolution_m: float = doc_field(0.25, "fine height grid spacing [m] (covers region + fine_margin_m)")
    coarse_resolution_m: float = doc_field(2.0, "coarse height grid spacing [m] (covers region + coarse_margin_m)")
    fine_margin_m: float = doc_field(40.0, "fine grid extends this far beyond the region [m]")
    coarse_margin_m: float = doc_field(600.0, "coarse grid extends this far beyond the region [m] (aerial horizon)")
    relief_rms_m: float = doc_field(2.5, "RMS height of the large-scale fractal relief [m]")
    relief_max_wavelength_m: float = doc_field(400.0, "longest relief wavelength [m]")
    hurst: float = doc_field(0.8, "Hurst exponent of the fractal relief (0..1, higher = smoother)")
    detail_rms_m: float = doc_field(0.03, "RMS height of the fine detail (wavelengths < 8 m) [m]")
    albedo_mean: float = doc_field(0.32, "mean regolith albedo (0..1)")
    albedo_variation: float = doc_field(0.05, "RMS regolith albedo variation (0..1)")
    rock_height_ratio: float = doc_field(0.6, "rock protrusion above ground / rock diameter (hemi-ellipsoid)")

    def __post_init__(self) -> None:
        for name in ("resolution_m", "coarse_resolution_m", "relief_max_wavelength_m"):
            require(getattr(self, name) > 0, "TerrainParams", name, getattr(self, name), "must be > 0")
        require(self.coarse_resolution_m >= self.resolution_m, "TerrainParams", "coarse_resolution_m",
                self.coarse_resolution_m, "must be >= resolution_m")
        for name in ("fine_margin_m", "coarse_margin_m", "relief_rms_m", "detail_rms_m", "albedo_variation"):
            require(getattr(self, name) >= 0, "TerrainParams", name, getattr(self, name), "must be >= 0")
        require(self.fine_margin_m >= 25.0, "TerrainParams", "fine_margin_m", self.fine_margin_m,
                "must be >= 25 m (fine detail tapers to zero over its last 20 m)")
        require(0 < self.hurst <= 1, "TerrainParams", "hurst", self.hurst, "must be in (0, 1]")
        require(0 < self.albedo_mean < 1, "TerrainParams", "albedo_mean", self.albedo_mean, "must be in (0, 1)")
        require(0 < self.rock_height_ratio <= 1, "TerrainParams", "rock_height_ratio", self.rock_height_ratio,
                "must be in (0, 1]")


@dataclasses.dataclass(frozen=True)
class CraterParams:
    """Craters: power-law size-frequency distribution, bowl with a raised rim."""

    density_per_km2: float = doc_field(300.0, "craters with diameter >= min_diameter_m per km^2")
    min_diameter_m: float = doc_field(2.0, "smallest crater diameter [m]")
    max_diameter_m: float = doc_field(60.0, "largest crater diameter [m]")
    sfd_exponent: float = doc_field(2.0, "cumulative SFD N(>D) ~ D^-exponent")
    depth_ratio: float = doc_field(0.12, "bowl depth / diameter")
    rim_height_ratio: float = doc_field(0.03, "rim height above surroundings / diameter")
    keep_out_m: float = doc_field(15.0, "no crater rim within this distance of start and goal [m]")

    def __post_init__(self) -> None:
        require(self.density_per_km2 >= 0, "CraterParams", "density_per_km2", self.density_per_km2, "must be >= 0")
        require(0 < self.min_diameter_m <= self.max_diameter_m, "CraterParams", "min_diameter_m",
                self.min_diameter_m, "needs 0 < min_diameter_m <= max_diameter_m")
        require(self.sfd_exponent > 0, "CraterParams", "sfd_exponent", self.sfd_exponent, "must be > 0")
        require(0 <= self.depth_ratio < 0.5, "CraterParams", "depth_ratio", self.depth_ratio, "must be in [0, 0.5)")
        require(0 <= self.rim_height_ratio < 0.2, "CraterParams", "rim_height_ratio", self.rim_height_ratio,
                "must be in [0, 0.2)")
        require(self.keep_out_m >= 0, "CraterParams", "keep_out_m", self.keep_out_m, "must be >= 0")


@dataclasses.dataclass(frozen=True)
class Sun:
    """Directional light. Azimuth clockwise from north (astronomy), elevation above horizon."""

    azimuth_deg: float = doc_field(120.0, "sun azimuth, clockwise from north (+y) [deg]")
    elevation_deg: float = doc_field(12.0, "sun elevation above the horizon [deg] (low sun: long shadows)")
    irradiance: float = doc_field(3.2, "sun irradiance scale (exposure; 1 = albedo 1 lit head-on maps to white)")
    ambient: float = doc_field(0.04, "ambient (earthshine/multiple scattering) light, fraction of irradiance")

    def __post_init__(self) -> None:
        require(0 < self.elevation_deg <= 90, "Sun", "elevation_deg", self.elevation_deg, "must be in (0, 90]")
        require(self.irradiance > 0, "Sun", "irradiance", self.irradiance, "must be > 0")
        require(0 <= self.ambient <= 1, "Sun", "ambient", self.ambient, "must be in [0, 1]")

    def direction(self) -> tuple[float, float, float]:
        """Unit vector from the ground towards the sun in map (x east, y north, z up)."""
        az, el = math.radians(self.azimuth_deg), math.radians(self.elevation_deg)
        return (math.sin(az) * math.cos(el), math.cos(az) * math.cos(el), math.sin(el))


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One experiment site and mission (see module docstring for the two seeds)."""

    name: str = doc_field("scenario", "scenario name (file stem by convention)")
    region: Region = doc_field(Region(), "global region in map [m] (bbox of start/goal + buffer)")
    start: Pose2D = doc_field(Pose2D(), "rover start pose in map [m, rad]")
    goal: tuple[float, float] = doc_field((0.0, 0.0), "goal (x, y) in map [m]")
    goal_tolerance_m: float = doc_field(10.0, "goal counts as reached within this distance [m] (paper: 10)")
    terrain_seed: int = doc_field(0, "seed of the site: large-scale relief and craters")
    seed: int = doc_field(0, "run seed: rock placement, fine relief, sensor noise")
    description: str = doc_field("", "free text")
    terrain: TerrainParams = doc_field(TerrainParams(), "relief and albedo parameters")
    craters: CraterParams = doc_field(CraterParams(), "crater population")
    rock_fields: tuple[RockField, ...] = doc_field((), "rock fields (the hazards of the experiment)")
    background_rocks: BackgroundRocks = doc_field(BackgroundRocks(), "rocks scattered everywhere")
    rock_keep_out_m: float = doc_field(3.0, "no rock within this distance of the start [m]")
    sun: Sun = doc_field(Sun(), "directional light")
    source_path: str = doc_field("", "file the scenario was loaded from ('' if built in code)")

    def __post_init__(self) -> None:
        require(self.goal_tolerance_m > 0, "Scenario", "goal_tolerance_m", self.goal_tolerance_m, "must be > 0")
        require(len(self.goal) == 2, "Scenario", "goal", self.goal, "needs (x, y)")
        require(self.region.contains(self.start.x, self.start.y), "Scenario", "start", self.start,
                f"must lie inside the region {self.region.as_tuple()}")
        require(self.region.contains(*self.goal), "Scenario", "goal", self.goal,
                f"must lie inside the region {self.region.as_tuple()}")
        require(self.rock_keep_out_m >= 0, "Scenario", "rock_keep_out_m", self.rock_keep_out_m, "must be >= 0")

    @property
    def start_goal_distance_m(self) -> float:
        return math.hypot(self.goal[0] - self.start.x, self.goal[1] - self.start.y)

    def with_seed(self, seed: int) -> "Scenario":
        """The same site and intent with another run seed."""
        return dataclasses.replace(self, seed=int(seed))


# ---------------------------------------------------------------- loading
_TOP_KEYS = {"name", "description", "region", "start", "goal", "goal_tolerance_m", "terrain_seed", "seed",
             "terrain", "craters", "rock_fields", "background_rocks", "rock_keep_out_m", "sun"}


def _build(cls: type, values: Any, where: str, tuple_fields: tuple[str, ...] = ()) -> Any:
    if not isinstance(values, dict):
        raise ScenarioError(f"{where}: expected a mapping, got {type(values).__name__} {values!r}")
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - names)
    if unknown:
        raise ScenarioError(f"{where}: unknown keys {unknown}; known: {sorted(names)}")
    kwargs = dict(values)
    for key in tuple_fields:
        if key in kwargs and kwargs[key] is not None:
            v = kwargs[key]
            if key == "polygon":
                kwargs[key] = tuple(tuple(float(c) for c in p) for p in v)
            else:
                kwargs[key] = tuple(float(c) for c in v)
    try:
        return cls(**kwargs)
    except ConfigError as exc:
        raise ScenarioError(f"{where}: {exc}") from exc
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{where}: bad value ({exc})") from exc


def scenario_from_dict(data: Any, source: str = "<dict>", seed: int | None = None) -> Scenario:
    """Build a Scenario from a parsed YAML mapping.

    Raises:
        ScenarioError: missing/unknown keys or invalid values (message names the key).
    """
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: top level must be a mapping, got {type(data).__name__}")
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise ScenarioError(f"{source}: unknown keys {unknown}; known: {sorted(_TOP_KEYS)}")
    for key in ("name", "region", "start", "goal"):
        if key not in data:
            raise ScenarioError(f"{source}: missing required key '{key}'")
    try:
        goal = data["goal"]
        if isinstance(goal, dict):
            extra = sorted(set(goal) - {"x", "y"})
            if extra or "x" not in goal or "y" not in goal:
                raise ScenarioError(f"{source}: goal needs exactly keys x, y (got {sorted(goal)})")
            goal_xy = (float(goal["x"]), float(goal["y"]))
        else:
            goal_xy = tuple(float(v) for v in goal)
        fields = tuple(_build(RockField, f, f"{source}: rock_fields[{i}]", ("polygon", "ellipse", "diameter_m"))
                       for i, f in enumerate(data.get("rock_fields") or []))
        kwargs = dict(
            name=str(data["name"]),
            description=str(data.get("description", "")),
            region=_build(Region, data["region"], f"{source}: region"),
            start=_build(Pose2D, data["start"], f"{source}: start"),
            goal=goal_xy,
            goal_tolerance_m=float(data.get("goal_tolerance_m", 10.0)),
            terrain_seed=int(data.get("terrain_seed", 0)),
            seed=int(data.get("seed", 0) if seed is None else seed),
            terrain=_build(TerrainParams, data.get("terrain", {}), f"{source}: terrain"),
            craters=_build(CraterParams, data.get("craters", {}), f"{source}: craters"),
            rock_fields=fields,
            background_rocks=_build(BackgroundRocks, data.get("background_rocks", {}),
                                    f"{source}: background_rocks", ("diameter_m",)),
            rock_keep_out_m=float(data.get("rock_keep_out_m", 3.0)),
            sun=_build(Sun, data.get("sun", {}), f"{source}: sun"),
            source_path=source,
        )
        return Scenario(**kwargs)
    except ScenarioError:
        raise
    except ConfigError as exc:
        raise ScenarioError(f"{source}: {exc}") from exc
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{source}: bad value ({exc})") from exc


def scenarios_dir() -> Path:
    """Directory of the shipped scenario YAMLs (source tree or installed share/)."""
    here = Path(__file__).resolve()
    src = here.parents[2] / "config" / "scenarios"  # ros_ws/src/nerf_nav/config/scenarios
    if src.is_dir():
        return src
    try:
        from ament_index_python.packages import get_package_share_directory  # optional, no rclpy

        return Path(get_package_share_directory("nerf_nav")) / "config" / "scenarios"
    except Exception:  # pragma: no cover - only outside a workspace
        return src


def load_scenario(path: str | Path, seed: int | None = None) -> Scenario:
    """Load a scenario YAML.

    Args:
        path: a YAML file, or the bare name of a shipped scenario ("small_rocks").
        seed: run seed overriding the file's ``seed`` (rock placement, fine relief,
            sensor noise); None keeps the file's value (default 0).

    Raises:
        ScenarioError: missing file, bad YAML, missing/unknown keys, invalid values.
    """
    p = Path(path)
    if not p.suffix and not p.exists():
        p = scenarios_dir() / f"{p.name}.yaml"
    if not p.is_file():
        raise ScenarioError(f"scenario file not found: {path} (looked at {p}); shipped: "
                            f"{sorted(q.stem for q in scenarios_dir().glob('*.yaml'))}")
    try:
        data = yaml.safe_load(p.read_text())
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{p}: not valid YAML ({exc})") from exc
    return scenario_from_dict(data, source=str(p), seed=seed)
