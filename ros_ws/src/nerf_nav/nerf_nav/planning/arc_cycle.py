"""The arc selector's per-frame cycle (the core behind nodes/arc_selector_node.py).

One sensor frame (a stamp) is answered with one command. `ArcCycle` keeps the inputs
of recent frames by stamp key (any hashable frame id): the rover pose, the /plan and
(global layer) the global costmap of that frame, plus the goal; it decides when a
frame is ready, which inputs answer it, and what the command is:

* ready: a goal and this frame's pose are there; in lockstep also this frame's plan
  and (global layer) global map. A frame that is not ready waits (at most
  `MAX_PENDING` frames; the oldest is answered with what is there when more come, and
  any frame is answered after a wall-clock wait the caller chooses).
* the answer: the pose of the frame (else the latest pose); no pose or no goal: stop;
  within goal_tolerance_m of the goal: stop; else the local costmap's lethal cells
  (with the lethal cells it remembers from recent frames, `lethal_memory.LethalMemory`,
  when `lethal_memory_frames` > 0) grown by the footprint (local inflation), the local goal from the frame's plan (else
  the latest plan), and the frame's global map (else the latest, else the prior) with
  its halo added near the rover only (`inflation.inflate_near`, the arcs reach at
  most v * horizon) go to `arcs.ArcSelector`. A NerfNavError on the way stops the rover.
* each frame is answered once: the newest answered frame asked again (its local
  costmap sent again) gets the same command again, and the selector's state (the
  rotate-in-place recovery) does not advance twice for one frame. An older answered
  frame asked again means time went back (a replay restarted): answered anew, with the
  lethal memory cleared.
* a global map that comes before the goal is the prior: the launcher sends the goal
  after the prior is published, and the prior shares t = 0 with frame 0's update, so
  it is kept apart and frame 0 waits for its update (determinism).

Plain numpy, no ROS: the node converts messages and logs what `FrameCommand` says.
"""
from __future__ import annotations

import dataclasses
from collections import OrderedDict
from typing import Callable, Hashable

import numpy as np

from nerf_nav.errors import NerfNavError
from nerf_nav.planning.arcs import ArcSelector, ArcSelectorConfig, goal_reached, local_goal_from_path
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.inflation import InflationConfig, inflate, inflate_near
from nerf_nav.planning.lethal_memory import LethalMemory
from nerf_nav.stamps import REPEAT, RecentStamps

MAX_PENDING = 20  #: frames waiting for their inputs (a burst of probes must not push a frame out)
MAX_PLANS = 20  #: recent /plan kept by stamp
MAX_GLOBAL_MAPS = 10  #: recent global costmaps kept by stamp
MAX_POSES = 20  #: recent poses kept by stamp
MAX_ANSWERED = 20  #: recent commands kept by stamp (the newest, asked again, gets the same answer)


@dataclasses.dataclass(frozen=True)
class FrameCommand:
    """The answer to one frame: a velocity and what to log about it.

    log: why the rover does what it does, for the caller's log: '' (driving on the chosen
    arc), 'no_input' (no pose or goal: stop), 'reached' (goal reached: stop), 'failed'
    (the selection raised: stop), 'blocked' (no admissible arc), 'backup' (no admissible arc:
    reversing), 'rotate' (turning in place).
    """

    v_m_s: float = 0.0
    omega_rad_s: float = 0.0
    log: str = ""
    message: str = ""


class ArcCycle:
    """Frame-keyed inputs of the arc selector and the command that answers each frame."""

    def __init__(self, config: ArcSelectorConfig, local_inflation: InflationConfig,
                 global_inflation: InflationConfig, lockstep: bool = True) -> None:
        self.config = config
        self.local_inflation = local_inflation
        self.global_inflation = global_inflation
        self.lockstep = bool(lockstep)
        self.selector = ArcSelector(config)
        self.use_global = config.global_layer != "none"
        self.goal_xy: tuple[float, float] | None = None
        self.plan_xy = np.zeros((0, 2))  # the latest plan
        self.plans: OrderedDict[Hashable, np.ndarray] = OrderedDict()  # recent plans by frame
        self.odom: dict[Hashable, tuple[float, float, float]] = {}  # recent poses by frame
        self.global_maps: dict[Hashable, Grid2D] = {}  # raw global costmaps by frame
        self.global_prior: Grid2D | None = None
        # frames waiting for their inputs: (payload, time it came); one per frame, so a
        # costmap of another stamp (a replay, a probe) never displaces a frame's
        self.pending: OrderedDict[Hashable, tuple[object, float]] = OrderedDict()
        self.answered = RecentStamps(MAX_ANSWERED)  # recent answers by frame (nerf_nav.stamps)
        self.memory = LethalMemory(config.lethal_memory_frames, config.lethal_memory_range_m,
                                   config.lethal_memory_clear_m, config.lethal_cost)

    # --- inputs --------------------------------------------------------------------
    def set_goal(self, xy: tuple[float, float]) -> None:
        self.goal_xy = (float(xy[0]), float(xy[1]))

    def clear_goal(self) -> None:
        """No goal any more: every frame is answered with a stop."""
        self.goal_xy = None

    def add_global_map(self, key: Hashable, grid: Grid2D) -> None:
        """A raw global costmap (the halo is added per frame, near the rover only)."""
        if self.goal_xy is None:
            self.global_prior = grid
            return
        self.global_maps[key] = grid
        while len(self.global_maps) > MAX_GLOBAL_MAPS:
            self.global_maps.pop(next(iter(self.global_maps)))

    def add_pose(self, key: Hashable, pose: tuple[float, float, float]) -> None:
        self.odom[key] = pose
        while len(self.odom) > MAX_POSES:
            self.odom.pop(next(iter(self.odom)))

    def add_plan(self, key: Hashable, path_xy: np.ndarray) -> None:
        """Every plan answers one frame's costmap (the planner never plans on the prior)."""
        self.plan_xy = path_xy
        self.plans[key] = path_xy
        while len(self.plans) > MAX_PLANS:
            self.plans.popitem(last=False)

    # --- waiting -------------------------------------------------------------------
    def ready(self, key: Hashable) -> bool:
        """A goal and this frame's pose are here; lockstep: also its plan and (global layer) global map."""
        if self.goal_xy is None or key not in self.odom:
            return False
        return not self.lockstep or (key in self.plans and (not self.use_global or key in self.global_maps))

    def wait(self, key: Hashable, payload: object, now_s: float) -> list:
        """Park a frame that is not ready; returns the payloads to answer now (the oldest beyond MAX_PENDING)."""
        self.pending[key] = (payload, now_s)
        overflow = []
        while len(self.pending) > MAX_PENDING:
            overflow.append(self.pending.popitem(last=False)[1][0])
        return overflow

    def take_ready(self) -> list:
        """The waiting frames whose inputs are all here (removed from the queue), oldest first."""
        return self._take([k for k in self.pending if self.ready(k)])

    def take_overdue(self, now_s: float, wait_s: float) -> list:
        """The waiting frames that came more than wait_s before now_s (removed), oldest first."""
        return self._take([k for k, (_, t) in self.pending.items() if now_s - t > wait_s])

    def _take(self, keys: list) -> list:
        return [self.pending.pop(k)[0] for k in keys]

    def forget(self, key: Hashable) -> None:
        """The frame is being answered: it waits no more."""
        self.pending.pop(key, None)

    # --- the answer ----------------------------------------------------------------
    def command(self, key: Hashable, local: Grid2D | Callable[[], Grid2D]) -> FrameCommand:
        """The command answering frame `key` with its local costmap (or a callable making it,
        called only when the arcs are scored). A frame already answered gets its answer again."""
        handled = key in self.answered
        if self.answered.seen(key) == REPEAT:  # the newest answer, asked again
            return self.answered.result(key)
        if handled:  # an older frame again: time went back, what was seen after it is not known yet
            self.memory.reset()
        out = self._command(key, local)
        self.answered.done(key, out)
        return out

    def _command(self, key: Hashable, local: Grid2D | Callable[[], Grid2D]) -> FrameCommand:
        c = self.config
        pose = self.odom.get(key) or (next(reversed(self.odom.values())) if self.odom else None)
        if pose is None or self.goal_xy is None:
            return FrameCommand(log="no_input", message="no odometry or goal yet: commanding stop")
        if goal_reached(pose, self.goal_xy, c.goal_tolerance_m):
            return FrameCommand(log="reached", message="goal reached: stopping")
        try:
            grid = local() if callable(local) else local
            if self.memory.enabled:
                self.memory.update(grid, pose)
                grid = self.memory.apply(grid)
            grid = inflate(grid, c.lethal_cost, self.local_inflation)
            plan_xy = self.plans.get(key, self.plan_xy)
            local_goal = local_goal_from_path(plan_xy, pose, c.lookahead_m, self.goal_xy)
            choice = self.selector.select(grid, pose, local_goal, self.global_layer(key, pose))
        except NerfNavError as exc:
            return FrameCommand(log="failed", message=f"arc selection failed, stopping: {exc}")
        log = choice.mode if choice.mode in ("blocked", "backup", "rotate", "slow") else ""
        return FrameCommand(float(choice.v_m_s), float(choice.omega_rad_s), log, choice.reason if log else "")

    def global_layer(self, key: Hashable, pose) -> Grid2D | None:
        """The global map of frame `key` (else the latest, else the prior) with its halo near `pose`."""
        if not self.use_global:
            return None
        global_map = self.global_maps.get(key) or (
            next(reversed(self.global_maps.values())) if self.global_maps else self.global_prior)
        if global_map is None:
            return None
        reach_m = self.config.v_m_s * self.config.arc_horizon_s  # the arcs reach at most this far
        return inflate_near(global_map, self.config.lethal_cost, self.global_inflation, pose[:2], reach_m)
