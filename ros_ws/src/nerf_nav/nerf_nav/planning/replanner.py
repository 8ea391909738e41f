"""The global planner's policy, without ROS: when to replan, which path to keep, when a
goal is unreachable (docs/method.md sections 6 and 9).

`Replanner.step(raw_costmap, pose, now_s)` is one global-costmap frame:

* rate limit in sim time: at most `max_rate_hz` replans; between them, and for a
  costmap of an older instant, the current path is kept;
* a replan inflates the raw costmap (`planning.inflation`) and runs A*
  (`planning.astar.plan`) from the rover to the goal;
* hysteresis: the new path replaces the current one only if it is cheaper by
  `replace_margin` than what is left of the current path on the new map
  (`astar.should_replace_path`), so the rover does not flip between near-equal routes;
* a goal is declared unreachable after `unreachable_after_replans` consecutive
  replans that prove it: A* did not reach the goal cell (lethal, or walled off) and
  no passable cell within `goal_tolerance_m` of the goal is connected to the rover's
  cell (`astar.goal_region_reachable`), since the goal counts as reached within that
  tolerance. A lethal goal cell next to passable ground, a lethal start (the rover
  inside a grown obstacle) or a spent search budget proves nothing and does not count;
  such a frame is answered with no path, as before (with the clear-around-the-rover
  recovery on, a lethal start is cleared instead, and the frame counts if the cleared
  map proves the goal cut off). One map update can wall the goal region off for a frame
  or two and open again when the rover sees more, hence several in a row; 0 never
  declares it.
* no progress (off by default, `progress_timeout_s` 0): when the rover stays within
  `progress_radius_m` for `progress_timeout_s` of sim time (`planning.progress`), the
  stretch of the current path from `blocked_start_m` to `blocked_start_m +
  blocked_length_m` ahead of it, grown by `blocked_radius_m`, is lethal for the rest of
  the goal, and the frame replans at once (no rate limit, no hysteresis: the old path
  crosses the block). Cells within the footprint inflation plus one cell of the rover
  stay as the map says. If A* then finds no path, the blocks are dropped (Nav2's clear-
  costmap recovery) and the frame is planned again without them, so a block never
  declares a goal unreachable.
* with `stall_lethal_radius_m` > 0, a firing also marks where the rover stalled: from
  then on, for the rest of the goal, every cell within that distance of a stall point
  whose cost is at least `stall_lethal_cost` is lethal for the planner. Those are the
  cells stereo saw lethal and the global map prices just below lethal
  (`max_observed_cost`); as lethal cells they grow by the footprint, so the gaps between
  them close and the next plan goes around the field, not to the next gap in its edge.
  The test is made at every replan, so cells seen later near the stall count too. The
  blocks and the stall points are dropped together.
* clear around the rover (off by default, `clear_radius_m` 0; Nav2's
  ClearCostmapAroundRobot recovery): a frame with no path that proves nothing is
  reachable, or whose rover stands in a lethal cell, is planned once more with the
  lethal cells within `clear_radius_m` of the rover at `clear_cost`, just passable
  (those within `clear_radius_m` plus the footprint inflation radius, so that lethal
  cells just outside do not grow back over the cleared ones). A
  map whose lethal marks (often false ones from stereo) shut the rover in then gets
  a way out through the fewest of them, the arc selector still refuses what stereo
  sees lethal now, and the frame's failure counts toward an unreachable goal only if
  the cleared map has no path either. The map itself is not changed: every frame that
  needs it clears again, around where the rover is then. A cleared plan that fails
  proves the goal cut off only if the goal region is cut off on the cleared map too;
  one that spends the search budget leaves the uncleared map's proof standing.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from nerf_nav.config_utils import doc_field

from nerf_nav.errors import (
    ConfigError, GoalOccupiedError, NerfNavError, NoPathFoundError, SearchBudgetError, StartOccupiedError,
)
from nerf_nav.planning import astar
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.inflation import InflationConfig, inflate
from nerf_nav.planning.progress import ProgressChecker, blocked_way, near


@dataclass(frozen=True)
class ReplanOutcome:
    """What one frame answers.

    Attributes:
        path: the path to publish (None: no path; the rover heads for the goal directly).
        replanned: A* ran on this frame (False: rate limit, the current path kept).
        changed: the published path differs from the previous one (a new plan).
        failure: why A* found no path on this frame ("" when it found one or did not run).
        unreachable: set once, on the frame the goal is declared unreachable: the reason.
        blocked: on a frame whose no-progress check fired, or whose blocks were dropped: what happened.
        cleared: on a frame planned with the lethal cells around the rover cleared: what happened.
    """

    path: astar.PlanResult | None
    replanned: bool
    changed: bool = False
    failure: str = ""
    unreachable: str = ""
    blocked: str = ""
    cleared: str = ""


@dataclass(frozen=True)
class ReplannerConfig:
    max_rate_hz: float = doc_field(1.0, "at most this many replans per second of sim time [Hz]")
    replace_margin: float = doc_field(0.05, "keep the current path unless the new one is cheaper by this fraction [-]")
    unreachable_after_replans: int = doc_field(
        3, "end the run (REJECTED_GOAL) after this many consecutive replans prove no path; 0 = never [count]")
    goal_tolerance_m: float = doc_field(
        10.0, "the goal counts as reached within this distance: unreachable means no passable cell this close [m]")
    progress_timeout_s: float = doc_field(
        0.0, "no progress: the rover stayed within progress_radius_m this long (sim time) -> the way ahead on the "
        "path is blocked and the planner replans around it; 0 = off [s]")
    progress_radius_m: float = doc_field(5.0, "no progress means staying within this distance of the mark [m]")
    blocked_start_m: float = doc_field(
        4.0, "the blocked stretch of the path starts this far ahead of the rover, along the path [m]")
    blocked_length_m: float = doc_field(8.0, "length of the blocked stretch, along the path [m]")
    blocked_radius_m: float = doc_field(3.0, "cells within this distance of the blocked stretch are lethal [m]")
    stall_lethal_radius_m: float = doc_field(
        0.0, "no progress also makes the cells within this distance of the stall lethal for the planner when their "
        "cost is >= stall_lethal_cost; 0 = off [m]")
    stall_lethal_cost: float = doc_field(
        9.9, "near a stall, cells with at least this cost (stereo's capped lethal cells) are lethal [cost units]")
    clear_radius_m: float = doc_field(
        0.0, "no path: plan the frame again with the lethal cells within this distance of the rover (plus the "
        "footprint inflation radius) at clear_cost before the failure counts (clear-around-robot recovery); "
        "0 = off [m]")
    clear_cost: float = doc_field(
        9.9, "cost of a lethal cell cleared around the rover; below A*'s lethal_cost [cost units]")

    def __post_init__(self):
        if not (math.isfinite(self.max_rate_hz) and self.max_rate_hz > 0):
            raise ConfigError(f"parameter max_rate_hz={self.max_rate_hz!r}: must be a finite number > 0")
        if not (math.isfinite(self.replace_margin) and 0 <= self.replace_margin < 1):
            raise ConfigError(f"parameter replace_margin={self.replace_margin!r}: must be a finite number in [0, 1)")
        if not (math.isfinite(self.goal_tolerance_m) and self.goal_tolerance_m >= 0):
            raise ConfigError(f"parameter goal_tolerance_m={self.goal_tolerance_m!r}: must be a finite number >= 0")
        n = self.unreachable_after_replans
        if isinstance(n, bool) or int(n) != n or n < 0:
            raise ConfigError(f"parameter unreachable_after_replans={n!r}: must be an integer >= 0")
        for f in ("progress_timeout_s", "progress_radius_m", "blocked_start_m", "blocked_length_m",
                  "blocked_radius_m", "stall_lethal_radius_m", "stall_lethal_cost", "clear_radius_m", "clear_cost"):
            v = getattr(self, f)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"parameter {f}={v!r}: must be a finite number >= 0")


class Replanner:
    def __init__(self, config: astar.AStarConfig, inflation: InflationConfig, policy: ReplannerConfig | None = None):
        policy = policy or ReplannerConfig()
        if policy.clear_radius_m > 0 and not policy.clear_cost < config.lethal_cost:
            raise ConfigError(f"parameter clear_cost={policy.clear_cost!r}: must be below lethal_cost "
                              f"{config.lethal_cost!r} (a cleared cell must be passable)")
        self.config = config
        self.inflation = inflation
        self.max_rate_hz = float(policy.max_rate_hz)
        self.replace_margin = float(policy.replace_margin)
        self.unreachable_after_replans = int(policy.unreachable_after_replans)
        self.goal_tolerance_m = float(policy.goal_tolerance_m)
        self.policy = policy
        self.progress = ProgressChecker(policy.progress_radius_m, policy.progress_timeout_s)
        self.blocked: np.ndarray | None = None  # (H, W) cells the no-progress check shut, for this goal
        self.stalls: list[tuple[float, float]] = []  # where the check fired, for this goal (stall_lethal_radius_m)
        self.blocked_events = 0  # how many times it fired (all goals)
        self.clear_events = 0  # frames planned with the lethal cells around the rover cleared (all goals)
        self.goal_xy: tuple[float, float] | None = None
        self.current: astar.PlanResult | None = None
        self.costmap: Grid2D | None = None  # the inflated map of the latest replan
        self.last_plan_time_s = -math.inf
        self.replans = 0  # how many times the path changed
        self.proven_failures = 0  # consecutive replans that proved there is no path
        self.unreachable = ""  # the reason, once declared

    def set_goal(self, goal_xy: tuple[float, float]) -> None:
        """A new goal: the next frame always replans."""
        self.goal_xy = (float(goal_xy[0]), float(goal_xy[1]))
        self.current = None
        self.last_plan_time_s = -math.inf
        self.proven_failures, self.unreachable = 0, ""
        self.progress.reset()
        self._drop_blocks()

    def clear_goal(self) -> None:
        self.goal_xy, self.current = None, None
        self.proven_failures, self.unreachable = 0, ""
        self.progress.reset()
        self._drop_blocks()

    def step(self, raw_costmap: Grid2D, pose_xy, now_s: float) -> ReplanOutcome:
        """One frame's answer (a goal must be set)."""
        if self.goal_xy is None:
            raise ConfigError("Replanner.step before set_goal")
        note = self._check_progress(raw_costmap, pose_xy, now_s)
        # Rate limit in sim time; a costmap of the same instant as the last plan always replans.
        if (not note and self.current is not None
                and 0.0 < now_s - self.last_plan_time_s < 1.0 / self.max_rate_hz):
            return ReplanOutcome(self.current, replanned=False)
        self.last_plan_time_s = now_s
        cleared = ""
        try:
            new = self._plan(raw_costmap, pose_xy)
        except NerfNavError as exc:
            new = None
            if self.blocked is not None or self.stalls:
                # the blocks walled the rover in: drop them and plan this frame without them
                self._drop_blocks()
                note = (note + "; " if note else "") + f"no path with the blocked way ({type(exc).__name__}): blocks dropped"
                try:
                    new = self._plan(raw_costmap, pose_xy)
                except NerfNavError as exc2:
                    exc = exc2
            if new is None:
                new, exc, cleared = self._plan_cleared(raw_costmap, pose_xy, exc)
            if new is None:
                return dataclasses.replace(self._failed(exc, pose_xy), blocked=note, cleared=cleared)
        self.proven_failures = 0
        if self.current is not None and not note:  # a cleared frame compares on the cleared map
            remaining = self.remaining_cells(self.current.cells, pose_xy)
            old_cost = astar.path_cost(self.costmap, remaining, self.config)
            if not astar.should_replace_path(old_cost, new.cost, self.replace_margin):
                return ReplanOutcome(self.current, replanned=True, cleared=cleared)
        changed = self.current is None or not np.array_equal(new.cells, self.current.cells)
        self.replans += int(changed)
        self.current = new
        return ReplanOutcome(new, replanned=True, changed=changed, blocked=note, cleared=cleared)

    def _plan_cleared(self, raw_costmap: Grid2D, pose_xy, exc: NerfNavError):
        """(path or None, the frame's last error, what was done): the clear-around-the-rover
        recovery of a frame with no path, when it proves the goal region cut off or the rover
        stands in a lethal cell (a spent search budget, or a lethal goal cell next to passable
        ground, is no reason to drive over lethal cells)."""
        r = self.policy.clear_radius_m
        if r <= 0 or not (isinstance(exc, StartOccupiedError) or self._proves(exc, pose_xy)):
            return None, exc, ""
        reach = r + self.inflation.radius_m  # lethal cells just outside would grow back over the cleared ones
        lethal = (raw_costmap.data >= self.config.lethal_cost) & near(raw_costmap, pose_xy, reach)
        n = int(lethal.sum())
        if n == 0:
            return None, exc, ""
        data = raw_costmap.data.copy()
        data[lethal] = self.policy.clear_cost
        what = f"no path ({type(exc).__name__}): the {n} lethal cells within {reach:g} m of the rover cleared to " \
               f"{self.policy.clear_cost:g}"
        plain = self.costmap
        try:
            new = self._plan(raw_costmap.with_data(data), pose_xy)
        except NerfNavError as exc2:
            what += f"; no path then either ({type(exc2).__name__})"
            if self._proves(exc2, pose_xy):
                return None, exc2, what  # cut off on the cleared map too: that counts
            self.costmap = plain  # inconclusive (a spent budget): the uncleared map's failure stands
            return None, exc, what
        self.clear_events += 1
        return new, exc, what + f" (clear #{self.clear_events})"

    def _drop_blocks(self) -> None:
        self.blocked = None
        self.stalls = []

    def _shut(self, raw_costmap: Grid2D) -> np.ndarray | None:
        """(H, W) bool: the cells the no-progress check made lethal, on this map (None: none)."""
        shut = self.blocked.copy() if self.blocked is not None and self.blocked.shape == raw_costmap.shape else None
        if self.policy.stall_lethal_radius_m > 0:
            for xy in self.stalls:
                around = self._capped_near(raw_costmap, xy)
                shut = around if shut is None else shut | around
        return shut

    def _capped_near(self, raw_costmap: Grid2D, xy) -> np.ndarray:
        """(H, W) bool: the cells within stall_lethal_radius_m of xy with cost >= stall_lethal_cost (NaN is not)."""
        return (raw_costmap.data >= self.policy.stall_lethal_cost) & near(raw_costmap, xy,
                                                                         self.policy.stall_lethal_radius_m)

    def _plan(self, raw_costmap: Grid2D, pose_xy) -> astar.PlanResult:
        """A* on the inflated map, with the blocked way lethal (not near the rover)."""
        shut = self._shut(raw_costmap)
        if shut is not None:
            keep = near(raw_costmap, pose_xy, self.inflation.radius_m + raw_costmap.resolution_m)
            data = raw_costmap.data.copy()
            data[shut & ~keep] = self.config.lethal_cost
            raw_costmap = raw_costmap.with_data(data)
        # inflation (footprint, decay band, cone halo: ~40 ms on 600 x 300) only for a replan
        self.costmap = inflate(raw_costmap, self.config.lethal_cost, self.inflation)
        return astar.plan(self.costmap, pose_xy, self.goal_xy, self.config)

    def _check_progress(self, raw_costmap: Grid2D, pose_xy, now_s: float) -> str:
        """No progress for progress_timeout_s: block the way ahead on the current path; '' otherwise."""
        p = self.policy
        if p.progress_timeout_s <= 0 or not self.progress.stalled(pose_xy, now_s) or self.current is None \
                or self.costmap is None or self.costmap.shape != raw_costmap.shape:
            return ""
        way = blocked_way(raw_costmap, self.remaining_cells(self.current.cells, pose_xy), p.blocked_start_m,
                          p.blocked_length_m, p.blocked_radius_m)
        stall = ""
        if p.stall_lethal_radius_m > 0:
            self.stalls.append((float(pose_xy[0]), float(pose_xy[1])))
            n_high = int(self._capped_near(raw_costmap, pose_xy).sum())
            stall = (f"; the {n_high} cells >= {p.stall_lethal_cost:g} within {p.stall_lethal_radius_m:g} m of it "
                     f"lethal now ({len(self.stalls)} stall points)")
        elif not way.any():
            return ""
        if way.any():
            self.blocked = way if self.blocked is None or self.blocked.shape != way.shape else self.blocked | way
        self.blocked_events += 1
        return (f"no progress: within {p.progress_radius_m:g} m for {p.progress_timeout_s:g} s at "
                f"({pose_xy[0]:.1f}, {pose_xy[1]:.1f}); {int(way.sum())} cells of the path ahead blocked"
                f"{stall} (block #{self.blocked_events})")

    def _proves(self, exc: NerfNavError, pose_xy) -> bool:
        """Whether a failed plan on self.costmap proves the goal unreachable from the rover."""
        return (isinstance(exc, (GoalOccupiedError, NoPathFoundError)) and not isinstance(exc, SearchBudgetError)
                and not astar.goal_region_reachable(self.costmap, pose_xy, self.goal_xy, self.goal_tolerance_m,
                                                    self.config))

    def _failed(self, exc: NerfNavError, pose_xy) -> ReplanOutcome:
        failure = f"{type(exc).__name__}: {exc}"
        proof = self._proves(exc, pose_xy)
        self.proven_failures = self.proven_failures + 1 if proof else 0
        declare = (proof and not self.unreachable and self.unreachable_after_replans > 0
                   and self.proven_failures >= self.unreachable_after_replans)
        if declare:
            self.unreachable = (f"goal ({self.goal_xy[0]:.2f}, {self.goal_xy[1]:.2f}) unreachable: no passable cell "
                                f"within {self.goal_tolerance_m:g} m of it connected to the rover in "
                                f"{self.proven_failures} consecutive replans ({failure})")
        # This frame is answered with no path (the rover heads for the goal directly); the current
        # path is kept for the rate-limited frames and the next replan's hysteresis.
        return ReplanOutcome(None, replanned=True, failure=failure, unreachable=self.unreachable if declare else "")

    def remaining_cells(self, cells: np.ndarray, pose_xy) -> np.ndarray:
        """The current path from the cell nearest to the rover on."""
        i, j, inside = self.costmap.world_to_cell(np.asarray(pose_xy))
        if not inside:
            return cells
        k = int(np.argmin(np.abs(cells[:, 0] - i) + np.abs(cells[:, 1] - j)))
        return cells[k:]
