"""Constant-curvature arc selection on the local costmap (docs/method.md section 5, AutoNav).

Candidate arcs: speed v [m/s] and turn rate omega_k = linspace(-omega_max, omega_max,
n_arcs) [rad/s], sampled every dt_s for arc_horizon_s. The closed form of the unicycle
x' = v cos(yaw), y' = v sin(yaw), yaw' = omega from (x0, y0, yaw0) is

    omega != 0: x(t) = x0 + v/omega (sin(yaw0 + omega t) - sin(yaw0))
                y(t) = y0 - v/omega (cos(yaw0 + omega t) - cos(yaw0))
    omega == 0: x(t) = x0 + v t cos(yaw0),  y(t) = y0 + v t sin(yaw0)

Score of arc k (lower is better):

    J_k = w_steer |omega_k| + w_trav * sum_{t>0} c(p_k(t)) * v dt + w_goal * ||p_k(T) - g||

with c the local cost [cost units] at each sample (nearest cell), so the traversability
term is a path integral [cost units * m] independent of dt, and the goal term in metres.
Admissibility: an arc with any sample whose cost >= lethal_cost is rejected. Unknown
samples (NaN cells or outside the local grid) follow ``unknown_policy``:
'allow' (cost 0), 'cost' (cost unknown_cost), 'reject' (the arc is rejected when more
than max_unknown_fraction of its samples are unknown; the rest cost unknown_cost).
Global layer (``global_layer='max'``, Nav2's static layer under its obstacle layer):
when the global costmap is given, every sample's cost is max(local or unknown cost,
global cost), so hazards the global map knows (KRR-spread cluster cost, the oracle's
rocks) shape the arc choice where the stereo map misses them (its hazard recall is
low; docs/planning.md); with the never-updated prior of the 'none' baseline
(cost ~0) this changes nothing. A global sample >= lethal_cost also makes the arc
inadmissible. The caller passes the global map with the halo it wants
(`planning.inflation` with radius 0: lethal cells stay the cells the map marks, so
a rover that brushed past one is not walled in by its inflated disk).
Cost-regulated speed (Nav2's Regulated Pure Pursuit): when the peak sample cost on
the first slow_distance_m of the chosen arc exceeds slow_cost, v and omega are both
scaled by 1 - (1 - min_speed_ratio) * (peak - slow_cost) / (lethal_cost - slow_cost),
so the rover drives the same (scored) arc, slower. Why: a stereo frame comes every
replan period (2 s, 7 m at 3.5 m/s) and 0.12-0.24 m rocks show as lethal only within
a few metres (docs/planning.md), so at full speed the rover is inside a rock field
before the frame that would have stopped it; near high cost it now takes more frames
per metre.
Sensor-limited speed (never out-drive the sensor): the command holds for one sensor
period (sensor_period_s) before the next frame can change it, so the rover must not
drive further in that period than it has seen clear. Along the chosen arc, the seen-clear
distance d_clear is the arc length before the first sample that is unknown in the local
costmap (beyond blind_zone_m, the stereo pair's blind near field, which the previous
frame saw) or costs >= slow_cost (local or global layer); then
    v <= max(min_speed_ratio v_m_s, (d_clear - stop_margin_m) / sensor_period_s)
and omega scales with v (same arc). With sensor_period_s = 0 (the default: its
closed-loop effect is not shown yet, docs/planning.md) it is off.
When the local goal is more than rotate_in_place_rad off the heading, the rover turns
in place toward it (v = 0, omega = +-omega_max; Nav2's rotation shim) instead of
driving an 11.7 m-radius loop after a re-plan that reversed the route.
When no arc is admissible the rover stops (v = 0) and, with no_arc_action='turn',
turns in place at omega_max: toward the local goal when its bearing exceeds
turn_in_place_tol_rad, else toward the side with fewer lethal arcs, and it keeps
that direction until an arc is admissible (re-choosing it every frame turned the
rover back and forth in front of the hazard until the sim-time budget ran out).
For recovery_drive_frames frames after such a turn the rotate-in-place shim is off,
so the rover drives clear before it turns back toward the goal. With 'stop' it just
stops. Back-up recovery (Nav2's BackUp behaviour; backup_distance_m > 0, off by default):
a blocked episode first reverses straight back, at most backup_speed_m_s and never
further per sensor period than what is left, until the rover is backup_distance_m from
where the episode began, and only then turns. Behind the rover lies the track it just
drove (the stereo pair sees only ahead, so the local map does not cover it); the
straight-back path is checked against the global costmap instead, and a lethal cell
there, or a frame in which the rover did not move back, ends the back-up. It is done once
per episode; an admissible arc ends the episode. Why: a rover that has driven a few metres
into a rock field sees lethal cells on every forward arc, and turning in place there
never frees one. Slower arcs (slow_arc_tiers > 0, off by default; DWB's velocity
samples reduced to a ladder): when no arc of the fan is admissible at v_m_s, the same
turn rates are tried at v_m_s * slow_arc_ratio^i for i = 1..slow_arc_tiers, over the
same horizon, so each tier's arcs are shorter and turn tighter; the first tier with an
admissible arc is driven (at its speed, with the same speed regulation). Why: the fan's
arcs are v_m_s * arc_horizon_s (17.5 m) long, so among a rock field's lethal marks every
one of them meets a mark within its length, although the rover could drive the first few
metres between them; it then turned in place until its time ran out. Only when every
tier is blocked do the back-up and the turn follow. ``ArcChoice.reason`` says what was
done. The selector holds the recovery state between frames; ``reset()`` clears it.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import InputError
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.inflation import InflationConfig

_UNKNOWN_POLICIES = ("reject", "allow", "cost")
_GLOBAL_LAYERS = ("max", "none")
#: back-up: a frame that moved the rover less than this did not move it (stuck), and a back-up
#: this close to its distance is over [m]
BACKUP_TOLERANCE_M = 0.05

#: Halo of the global costmap for arc scoring: lethal cells stay as marked (no growth:
#: a rover that brushed past one is not walled in by its disk), an extra cost falls
#: from 2 at the cell to 0 at 3 m.
GLOBAL_LAYER_INFLATION = InflationConfig(radius_m=0.0, decay_radius_m=3.0, decay_cost=2.0)

#: Footprint of the local (stereo) costmap for arc scoring: the arcs are checked at the
#: rover's centre, so a lethal cell grows into its 4-neighbours (centres 1 m away; the
#: 0.6 m footprint reaches a rock near the shared edge). No decay, no halo.
LOCAL_LAYER_INFLATION = InflationConfig(radius_m=1.0, decay_radius_m=0.0, decay_cost=0.0, halo_slope_per_m=0.0,
                                        halo_radius_m=0.0)


@dataclasses.dataclass(frozen=True)
class ArcSelectorConfig:
    """Parameters of the arc selector (docs/method.md section 5)."""

    v_m_s: float = doc_field(3.5, "forward speed of every candidate arc [m/s] (paper: 3.5)")
    omega_max_rad_s: float = doc_field(0.3, "largest turn rate of the arc fan [rad/s] (paper: 0.3)")
    n_arcs: int = doc_field(15, "number of arcs, omega evenly spaced in [-omega_max, omega_max] [count]; odd keeps a straight arc")
    arc_horizon_s: float = doc_field(5.0, "duration of each arc [s]")
    dt_s: float = doc_field(0.1, "sample step along an arc [s]")
    w_steer: float = doc_field(1.0, "weight of |omega| [cost per rad/s]")
    w_trav: float = doc_field(1.0, "weight of the cost integral along the arc [per cost unit * m]")
    w_goal: float = doc_field(1.0, "weight of the arc-end to local-goal distance [per m]")
    lethal_cost: float = doc_field(10.0, "a sample with cost >= this makes the arc inadmissible [cost units]")
    unknown_policy: str = doc_field("cost", "unknown samples: 'reject' (too many -> inadmissible), 'allow' (cost 0), 'cost' (unknown_cost)")
    unknown_cost: float = doc_field(2.0, "cost of an unknown sample under 'cost'/'reject' [cost units] (~ rock-free sim terrain, 1.8)")
    max_unknown_fraction: float = doc_field(0.5, "'reject': an arc with more unknown samples than this fraction is inadmissible [fraction]")
    no_arc_action: str = doc_field("turn", "when no arc is admissible: 'turn' in place toward the goal, or 'stop'")
    turn_in_place_tol_rad: float = doc_field(0.1, "'turn': within this goal bearing the rover turns toward the "
                                                  "freer side instead of the goal [rad]")
    recovery_drive_frames: int = doc_field(3, "after a blocked turn, frames on admissible arcs before the "
                                              "rotate-in-place shim may turn back toward the goal [count]")
    backup_distance_m: float = doc_field(0.0, "when no arc is admissible, first reverse straight back this far "
                                              "(Nav2 BackUp) before turning; 0: off [m]")
    backup_speed_m_s: float = doc_field(1.0, "reverse speed of the back-up recovery [m/s]")
    slow_arc_tiers: int = doc_field(0, "when no arc is admissible at v_m_s, try the fan at v_m_s * slow_arc_ratio^i, "
                                       "i = 1..this, before any recovery (shorter, tighter arcs); 0: off [count]")
    slow_arc_ratio: float = doc_field(0.5, "speed ratio between successive slow-arc tiers [fraction]")
    global_layer: str = doc_field("max", "'max': sample cost = max(local, global costmap) (Nav2 static layer); "
                                         "'none': the local costmap alone (the paper)")
    rotate_in_place_rad: float = doc_field(1.2, "local goal bearing beyond which the rover turns in place toward it "
                                                "instead of driving an arc [rad]; 0 disables")
    slow_cost: float = doc_field(5.0, "peak cost on the chosen arc's first slow_distance_m above which v and omega "
                                      "are scaled down (same arc, slower); >= lethal_cost disables [cost units]")
    slow_distance_m: float = doc_field(10.0, "the part of the chosen arc whose peak cost regulates the speed [m]")
    min_speed_ratio: float = doc_field(0.3, "speed scale as the peak cost reaches lethal_cost [fraction]")
    sensor_period_s: float = doc_field(0.0, "time one command holds before the next sensor frame; caps v at the "
                                            "seen-clear distance per period (0: off) [s]")
    stop_margin_m: float = doc_field(2.0, "distance kept short of the first unseen or costly sample [m]")
    unknown_ends_clear: bool = doc_field(True, "an unknown local sample (beyond blind_zone_m) ends the seen-clear "
                                               "distance; False: only samples >= slow_cost do [-]")
    blind_zone_m: float = doc_field(3.0, "arc length within which unknown local samples count as seen (the stereo "
                                         "near-field blind zone, covered by the previous frame) [m]")
    lookahead_m: float = doc_field(15.0, "distance along the global path of the local goal [m]")
    lethal_memory_frames: int = doc_field(0, "frames a lethal cell stereo saw within lethal_memory_range_m stays "
                                             "lethal for the arcs (planning/lethal_memory.py); 0: off [count]")
    lethal_memory_range_m: float = doc_field(6.0, "only lethal cells this near the rover are remembered [m]")
    lethal_memory_clear_m: float = doc_field(1.0, "a remembered cell seen below lethal from this much nearer than "
                                                  "its nearest lethal view is forgotten at once [m]")
    goal_tolerance_m: float = doc_field(10.0, "the mission goal counts as reached within this distance [m] (paper: 10)")

    def __post_init__(self) -> None:
        n = type(self).__name__
        for f in ("v_m_s", "arc_horizon_s", "dt_s", "lethal_cost", "lookahead_m", "goal_tolerance_m", "slow_cost",
                  "slow_distance_m", "backup_speed_m_s"):
            v = getattr(self, f)
            require(isinstance(v, (int, float)) and math.isfinite(v) and v > 0, n, f, v, "must be finite and > 0")
        for f in ("omega_max_rad_s", "w_steer", "w_trav", "w_goal", "unknown_cost", "turn_in_place_tol_rad",
                  "rotate_in_place_rad", "sensor_period_s", "stop_margin_m", "blind_zone_m", "backup_distance_m",
                  "lethal_memory_range_m", "lethal_memory_clear_m"):
            v = getattr(self, f)
            require(isinstance(v, (int, float)) and math.isfinite(v) and v >= 0, n, f, v, "must be finite and >= 0")
        require(isinstance(self.min_speed_ratio, (int, float)) and 0.0 < self.min_speed_ratio <= 1.0, n,
                "min_speed_ratio", self.min_speed_ratio, "must be in (0, 1]")
        require(isinstance(self.n_arcs, int) and self.n_arcs >= 1, n, "n_arcs", self.n_arcs, "must be an int >= 1")
        require(self.dt_s <= self.arc_horizon_s, n, "dt_s", self.dt_s, "must be <= arc_horizon_s")
        require(self.unknown_policy in _UNKNOWN_POLICIES, n, "unknown_policy", self.unknown_policy,
                f"one of {_UNKNOWN_POLICIES}")
        require(0.0 <= self.max_unknown_fraction <= 1.0, n, "max_unknown_fraction", self.max_unknown_fraction, "in [0, 1]")
        require(self.global_layer in _GLOBAL_LAYERS, n, "global_layer", self.global_layer, f"one of {_GLOBAL_LAYERS}")
        require(isinstance(self.recovery_drive_frames, int) and self.recovery_drive_frames >= 0, n,
                "recovery_drive_frames", self.recovery_drive_frames, "must be an int >= 0")
        require(self.no_arc_action in ("turn", "stop"), n, "no_arc_action", self.no_arc_action, "'turn' or 'stop'")
        require(isinstance(self.lethal_memory_frames, int) and self.lethal_memory_frames >= 0, n,
                "lethal_memory_frames", self.lethal_memory_frames, "must be an int >= 0")
        require(isinstance(self.slow_arc_tiers, int) and self.slow_arc_tiers >= 0, n, "slow_arc_tiers",
                self.slow_arc_tiers, "must be an int >= 0")
        require(isinstance(self.slow_arc_ratio, (int, float)) and 0.0 < self.slow_arc_ratio < 1.0, n,
                "slow_arc_ratio", self.slow_arc_ratio, "must be in (0, 1)")


@dataclasses.dataclass(frozen=True)
class ArcChoice:
    """Result of one arc selection.

    Attributes:
        v_m_s: commanded forward speed [m/s] (0 when no arc is admissible).
        omega_rad_s: commanded turn rate [rad/s].
        index: chosen arc index, or -1 when none is admissible.
        omegas_rad_s: (K,) turn rate of every candidate [rad/s].
        scores: (K,) total score J_k (inf where inadmissible).
        trav_costs: (K,) traversability integral [cost units * m].
        goal_dists_m: (K,) arc end to local goal [m].
        admissible: (K,) bool.
        arcs_xy: (K, T, 2) arc polylines in the costmap frame (map) [m], t = dt..horizon.
        reason: '' when an arc was chosen at full speed; otherwise why not and what was done.
        mode: 'arc' (an arc was chosen), 'slow' (an arc of a slower tier: none was admissible
            at v_m_s), 'rotate' (turning in place toward a local goal behind), 'blocked' (no
            admissible arc), 'backup' (no admissible arc: reversing).
        speed_scale: the cost-regulated scale of v and omega of the chosen arc [fraction].
    """

    v_m_s: float
    omega_rad_s: float
    index: int
    omegas_rad_s: np.ndarray
    scores: np.ndarray
    trav_costs: np.ndarray
    goal_dists_m: np.ndarray
    admissible: np.ndarray
    arcs_xy: np.ndarray
    reason: str = ""
    mode: str = "arc"
    speed_scale: float = 1.0


@dataclasses.dataclass(frozen=True)
class _Fan:
    """One speed's fan of arcs, scored (the arrays of ArcChoice, before a choice)."""

    arcs: np.ndarray
    cost: np.ndarray
    unknown: np.ndarray
    lethal: np.ndarray
    admissible: np.ndarray
    trav: np.ndarray
    dist: np.ndarray
    scores: np.ndarray


def arc_points(v: float, omega, horizon: float, dt: float, x: float, y: float, yaw: float) -> np.ndarray:
    """Closed-form unicycle arc samples at t = dt, 2 dt, ..., horizon.

    Args:
        v: speed [m/s]; omega: turn rate [rad/s], scalar or (K,) array; horizon, dt [s];
        x, y [m], yaw [rad]: start pose.
    Returns:
        (T, 2) for scalar omega, (K, T, 2) for an array [m].
    """
    n = int(round(horizon / dt))
    t = dt * np.arange(1, n + 1)
    om = np.atleast_1d(np.asarray(omega, dtype=np.float64))[:, None]
    small = np.abs(om) < 1e-9
    om_safe = np.where(small, 1.0, om)
    th = yaw + om * t
    xs = np.where(small, x + v * t * math.cos(yaw), x + v / om_safe * (np.sin(th) - math.sin(yaw)))
    ys = np.where(small, y + v * t * math.sin(yaw), y - v / om_safe * (np.cos(th) - math.cos(yaw)))
    out = np.stack([xs, ys], axis=-1)
    return out[0] if np.ndim(omega) == 0 else out


def goal_reached(pose, goal, tol: float) -> bool:
    """True when the planar distance between pose (x, y, ...) and goal (x, y) is <= tol [m]."""
    return math.hypot(float(pose[0]) - float(goal[0]), float(pose[1]) - float(goal[1])) <= tol


def local_goal_from_path(path_xy: np.ndarray, pose, lookahead_m: float, final_goal_xy) -> tuple[float, float]:
    """The point ``lookahead_m`` along the path past the path point nearest the rover.

    Returns the final goal when it is within lookahead_m of the rover, when the path
    is empty, or when the path ends before the look-ahead distance.
    """
    g = (float(final_goal_xy[0]), float(final_goal_xy[1]))
    p = np.asarray(path_xy, dtype=np.float64).reshape(-1, 2)
    px, py = float(pose[0]), float(pose[1])
    if p.shape[0] == 0 or math.hypot(g[0] - px, g[1] - py) <= lookahead_m:
        return g
    if not np.all(np.isfinite(p)):
        raise InputError("path_xy holds NaN/inf")
    k0 = int(np.argmin(np.hypot(p[:, 0] - px, p[:, 1] - py)))
    seg = np.diff(p[k0:], axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    if cum[-1] < lookahead_m:
        return g
    k = int(np.searchsorted(cum, lookahead_m))  # cum[k-1] < L <= cum[k]
    k = max(k, 1)
    f = (lookahead_m - cum[k - 1]) / max(seg_len[k - 1], 1e-12)
    q = p[k0 + k - 1] + f * seg[k - 1]
    return float(q[0]), float(q[1])


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class ArcSelector:
    """Scores the arc fan on a map-frame local costmap and picks the cheapest admissible arc."""

    def __init__(self, config: ArcSelectorConfig | None = None) -> None:
        self.config = config or ArcSelectorConfig()
        c = self.config
        self.omegas_rad_s = (np.linspace(-c.omega_max_rad_s, c.omega_max_rad_s, c.n_arcs)
                             if c.n_arcs > 1 else np.zeros(1))
        self.reset()

    def reset(self) -> None:
        """Forget the recovery state (a new mission)."""
        self._recovery_sign: float | None = None  # turn direction held while blocked
        self._recovery_frames_left = 0  # frames before the rotate-in-place shim may act again
        self._backup_from: tuple[float, float] | None = None  # where the blocked episode began (map) [m]
        self._backup_last: tuple[float, float] | None = None  # the pose of the last back-up command
        self._backup_done = False  # the episode's back-up is over (distance reached, stuck or unsafe)

    def select(self, local_costmap: Grid2D, pose, local_goal, global_costmap: Grid2D | None = None) -> ArcChoice:
        """Choose an arc.

        Args:
            local_costmap: Grid2D in map (NaN unknown).
            global_costmap: optional Grid2D in map (NaN unknown = no contribution); used
                when config.global_layer == 'max'.
            pose: (x [m], y [m], yaw [rad]) of the rover in map.
            local_goal: (x, y) in map [m].
        Raises:
            InputError: non-finite pose or goal.
        """
        c = self.config
        x, y, yaw = (float(v) for v in pose[:3])
        gx, gy = float(local_goal[0]), float(local_goal[1])
        if not all(math.isfinite(v) for v in (x, y, yaw, gx, gy)):
            raise InputError(f"pose {pose} / goal {local_goal} must be finite")
        v_fan = c.v_m_s
        fan = self._score_fan(v_fan, local_costmap, global_costmap, x, y, yaw, gx, gy)
        tier = 0
        while not np.any(fan.admissible) and tier < c.slow_arc_tiers:
            tier += 1
            slower = c.v_m_s * c.slow_arc_ratio ** tier
            tried = self._score_fan(slower, local_costmap, global_costmap, x, y, yaw, gx, gy)
            if np.any(tried.admissible):
                v_fan, fan = slower, tried
        arcs, cost, unknown, lethal, admissible = fan.arcs, fan.cost, fan.unknown, fan.lethal, fan.admissible
        trav, dist, scores = fan.trav, fan.dist, fan.scores
        ds = v_fan * c.dt_s
        bearing = _wrap(math.atan2(gy - y, gx - x) - yaw)
        recovering = self._recovery_frames_left > 0
        if np.any(admissible):
            self._recovery_sign = None
            self._recovery_frames_left = max(0, self._recovery_frames_left - 1)
            self._backup_from, self._backup_last, self._backup_done = None, None, False
        if c.rotate_in_place_rad > 0 and abs(bearing) > c.rotate_in_place_rad and not recovering:
            omega = math.copysign(c.omega_max_rad_s, bearing)
            return ArcChoice(0.0, omega, -1, self.omegas_rad_s.copy(), scores, trav, dist, admissible, arcs,
                             f"local goal at bearing {bearing:+.2f} rad: turning in place", "rotate")
        if np.any(admissible):
            k = int(np.argmin(scores))
            near = max(1, int(math.ceil(c.slow_distance_m / ds)))
            peak = float(cost[k, :near].max())
            scale = 1.0
            if peak > c.slow_cost and c.slow_cost < c.lethal_cost:
                f = min(1.0, (peak - c.slow_cost) / (c.lethal_cost - c.slow_cost))
                scale = 1.0 - (1.0 - c.min_speed_ratio) * f
            why = f"peak cost {peak:.1f} ahead: speed x{scale:.2f}" if scale < 1.0 else ""
            if c.sensor_period_s > 0:
                s_arc = ds * np.arange(1, cost.shape[1] + 1)
                bad = cost[k] >= c.slow_cost
                if c.unknown_ends_clear:
                    bad = bad | (unknown[k] & (s_arc > c.blind_zone_m))
                d_clear = float(s_arc[int(np.argmax(bad))] - ds) if bad.any() else float(s_arc[-1])
                v_cap = max(c.min_speed_ratio * c.v_m_s, (d_clear - c.stop_margin_m) / c.sensor_period_s)
                if v_cap < scale * v_fan:
                    scale = v_cap / v_fan
                    why = f"seen clear {d_clear:.1f} m ahead: speed x{scale * v_fan / c.v_m_s:.2f}"
            if tier:
                why = f"no admissible arc at {c.v_m_s:g} m/s: a {v_fan:g} m/s arc" + (f"; {why}" if why else "")
            return ArcChoice(scale * v_fan, scale * float(self.omegas_rad_s[k]), k, self.omegas_rad_s.copy(),
                             scores, trav, dist, admissible, arcs, why, "slow" if tier else "arc",
                             speed_scale=scale * v_fan / c.v_m_s)
        n_leth = int(lethal.sum())
        why = f"no admissible arc ({n_leth}/{len(lethal)} lethal, {len(lethal) - n_leth} too unknown)"
        v_back, backed = self._backup_speed(x, y, yaw, global_costmap)
        if v_back > 0.0:
            self._recovery_frames_left = c.recovery_drive_frames
            return ArcChoice(-v_back, 0.0, -1, self.omegas_rad_s.copy(), scores, trav, dist, admissible, arcs,
                             f"{why}; backing up at {v_back:.2f} m/s ({backed:.1f} of {c.backup_distance_m:g} m)",
                             "backup")
        omega = 0.0
        if c.no_arc_action == "turn":
            if self._recovery_sign is None:
                if abs(bearing) > c.turn_in_place_tol_rad:
                    self._recovery_sign = math.copysign(1.0, bearing)
                else:  # facing the goal: the side whose arcs are less lethal
                    half = len(self.omegas_rad_s) // 2
                    left, right = lethal[half + 1:].sum(), lethal[:half].sum()
                    self._recovery_sign = 1.0 if left <= right else -1.0
            self._recovery_frames_left = c.recovery_drive_frames
            omega = self._recovery_sign * c.omega_max_rad_s
            why += f"; turning in place {'left' if omega > 0 else 'right'} until an arc is free " \
                   f"(goal bearing {bearing:+.2f} rad)"
        else:
            why += "; stopping"
        return ArcChoice(0.0, omega, -1, self.omegas_rad_s.copy(), scores, trav, dist, admissible, arcs, why, "blocked")

    def _score_fan(self, v: float, local_costmap: Grid2D, global_costmap: Grid2D | None, x: float, y: float,
                   yaw: float, gx: float, gy: float) -> _Fan:
        """The fan of arcs at speed v over the horizon from (x, y, yaw), scored against the goal (gx, gy)."""
        c = self.config
        arcs = arc_points(v, self.omegas_rad_s, c.arc_horizon_s, c.dt_s, x, y, yaw)  # (K, T, 2)
        cost = local_costmap.sample(arcs).astype(np.float64)  # (K, T), NaN unknown/outside
        unknown = np.isnan(cost)
        with np.errstate(invalid="ignore"):
            lethal = np.any(cost >= c.lethal_cost, axis=1)
        fill = 0.0 if c.unknown_policy == "allow" else c.unknown_cost
        cost = np.where(unknown, fill, cost)
        if global_costmap is not None and c.global_layer == "max":
            g = np.nan_to_num(global_costmap.sample(arcs).astype(np.float64), nan=0.0)
            lethal |= np.any(g >= c.lethal_cost, axis=1)
            cost = np.maximum(cost, g)
        admissible = ~lethal
        if c.unknown_policy == "reject":
            admissible &= unknown.mean(axis=1) <= c.max_unknown_fraction
        trav = cost.sum(axis=1) * v * c.dt_s
        end = arcs[:, -1, :]
        dist = np.hypot(end[:, 0] - gx, end[:, 1] - gy)
        scores = c.w_steer * np.abs(self.omegas_rad_s) + c.w_trav * trav + c.w_goal * dist
        return _Fan(arcs, cost, unknown, lethal, admissible, trav, dist, np.where(admissible, scores, np.inf))

    def _backup_speed(self, x: float, y: float, yaw: float, global_costmap: Grid2D | None) -> tuple[float, float]:
        """(reverse speed [m/s], distance backed so far [m]) of this blocked frame's back-up; speed 0 once
        the episode's back-up is over."""
        c = self.config
        if c.backup_distance_m <= 0.0 or self._backup_done:
            return 0.0, 0.0
        if self._backup_from is None:
            self._backup_from = (x, y)
        elif (self._backup_last is not None
              and math.hypot(x - self._backup_last[0], y - self._backup_last[1]) < BACKUP_TOLERANCE_M):
            self._backup_done = True  # the last command did not move it back: stuck
            return 0.0, 0.0
        backed = math.hypot(x - self._backup_from[0], y - self._backup_from[1])
        left = c.backup_distance_m - backed
        if left <= BACKUP_TOLERANCE_M:
            self._backup_done = True
            return 0.0, backed
        v = c.backup_speed_m_s if c.sensor_period_s <= 0 else min(c.backup_speed_m_s, left / c.sensor_period_s)
        if global_costmap is not None and c.global_layer == "max":
            s = np.append(np.arange(0.25, left, 0.25), left)  # every 0.25 m of the straight-back path
            g = global_costmap.sample(np.stack([x - s * math.cos(yaw), y - s * math.sin(yaw)], axis=-1))
            with np.errstate(invalid="ignore"):
                if np.any(g >= c.lethal_cost):
                    self._backup_done = True  # the global map knows a hazard behind
                    return 0.0, backed
        self._backup_last = (x, y)
        return v, backed
