"""The simulator node's run loop (the core behind nodes/sim_node.py): start, lockstep
handshake, real-time stepping, the end of a run, and what the status says.

Lockstep: a frame goes out, the loop waits for the command whose stamp is that frame's
(`awaiting`), applies it, advances period_s of sim time and sends the next frame. A
command that does not come within timeout_s (wall) is counted (`command_timeouts`) and
the rover is held still for that period. Real time: every tick advances the latest
command by the wall time since the last tick (at most 0.5 s) and a frame goes out every
period_s of sim time. A goal that is rejected (not finite, outside the region) or
proven unreachable ends the run with REJECTED_GOAL; every terminal status is repeated
once a second for late listeners.

Perceived cost (the cost of the path on the rover's own local costmap) is integrated
on the local costmap of the frame being answered. The arc selector answers a frame only
after that frame's local costmap was published, but the two reach the simulator on
separate topics: a command that comes first is held (`observed` applies it) for at
most HOLD_FOR_PERCEPTION_S (wall), so the metric does not depend on which message the
executor took first.

Each method returns a `Step`: what the node publishes next (in the order clock, frame,
status) and what it logs. Wall times are the caller's (time.monotonic()); no ROS here.
"""
from __future__ import annotations

import dataclasses
from typing import Hashable

from nerf_nav.errors import InputError, NerfNavError
from nerf_nav.sim.simulation import Simulation

#: RoverStatus.state of a run ended by a goal that was not finite or outside the map, or
#: that the planner proved unreachable.
REJECTED_GOAL = "rejected_goal"
TERMINAL_STATES = ("goal_reached", "stuck", "timeout", REJECTED_GOAL)
REPEAT_STATUS_S = 1.0  #: the terminal status is repeated this often (wall) [s]
MAX_REAL_TIME_STEP_S = 0.5  #: real time: at most this much sim time per tick [s]
HOLD_FOR_PERCEPTION_S = 2.0  #: a command waits at most this long (wall) for its frame's local costmap [s]
START_GATE_S = 30.0  #: frame 0 waits at most this long (wall) for its subscribers to be matched [s]


@dataclasses.dataclass(frozen=True)
class Step:
    """What the node does next: publish the clock, a sensor frame (with its own clock and
    status), the status; `logs`: (level 'info' | 'warning' | 'error', message) to log first;
    `rejected_command`: why a lockstep command was refused (the node counts it)."""

    clock: bool = False
    frame: bool = False
    status: bool = False
    logs: tuple[tuple[str, str], ...] = ()
    rejected_command: str = ""


class RunLoop:
    """Start, lockstep handshake, real-time stepping and the end of one simulated run."""

    def __init__(self, sim: Simulation, lockstep: bool, period_s: float, timeout_s: float) -> None:
        self.sim = sim
        self.lockstep = bool(lockstep)
        self.period_s = float(period_s)
        self.timeout_s = float(timeout_s)
        self.started = False
        self.rejected_goal: str | None = None  # why the run ended on a rejected goal
        self.awaiting: Hashable | None = None  # stamp key of the frame waiting for its command
        self.sent_wall_s = 0.0  # when the last frame or terminal status went out
        self.command_timeouts = 0
        self.next_frame_s = 0.0
        self.last_wall_s = 0.0
        self.observed_keys: list[Hashable] = []  # the latest frames whose local costmap came (a probe's too)
        self.held: tuple[float, float, float] | None = None  # (v, omega, wall time) of a command held for it
        self.start_pending_s: float | None = None  # wall time a goal came while frame 0's subscribers lagged

    # --- state -----------------------------------------------------------------------
    @property
    def stamp_offset_ns(self) -> int:
        """+1 ns once started, so time 0 before the start (the prior's stamp) is no frame's."""
        return 1 if self.started else 0

    @property
    def state(self) -> str:
        return REJECTED_GOAL if self.rejected_goal is not None else self.sim.status().state

    def state_and_message(self) -> tuple[str, str]:
        """(state, message) of the status: REJECTED_GOAL with its reason, else the simulation's."""
        if self.rejected_goal is not None:
            return REJECTED_GOAL, f"{REJECTED_GOAL}: {self.rejected_goal}"
        st = self.sim.status()
        return st.state, st.message

    # --- inputs ----------------------------------------------------------------------
    def set_goal(self, x: float, y: float, now_s: float, matched: bool = True) -> Step:
        """A valid goal: the run starts (lockstep: with its first frame); a later goal replaces it.
        matched: every subscriber the node sees on its frame topics is matched to its publishers.
        If not, the start waits for it (`tick`), at most START_GATE_S: a reliable volatile
        frame sent before a subscription is matched is lost to it (the recorder lost frames
        0-3 of a run that way, and the bag could not be re-run)."""
        if self.rejected_goal is not None:
            return Step()  # the run has ended
        self.sim.set_goal(x, y)
        if self.started:
            return Step()
        if not matched:
            first = self.start_pending_s is None
            if first:
                self.start_pending_s = now_s
            return Step(logs=(("info", f"goal ({x:.1f}, {y:.1f}): waiting for the frame topics' subscribers "
                                       "to be matched"),) if first else ())
        return self._start(now_s)

    def _start(self, now_s: float, note: str = "") -> Step:
        self.started = True
        self.start_pending_s = None
        self.last_wall_s = now_s
        x, y = self.sim.goal
        logs = (("warning", note),) if note else ()
        return Step(frame=self.lockstep, logs=(*logs, ("info", f"goal ({x:.1f}, {y:.1f}): starting")))

    def end_on_rejected_goal(self, why: str, now_s: float) -> Step:
        """End the run: terminal status REJECTED_GOAL, no frame waits for a command any more."""
        self.rejected_goal = why
        self.awaiting = None
        self.sent_wall_s = now_s
        return Step(clock=True, status=True, logs=(("error", f"run ended: {REJECTED_GOAL}: {why}"),))

    def goal_unreachable(self, reason: str, now_s: float) -> Step:
        """The planner proved the goal unreachable: the run ends (REJECTED_GOAL), if it is on."""
        if not reason.strip():
            raise InputError("/goal_unreachable with an empty reason")
        if self.rejected_goal is None and self.started and self.sim.status().state not in TERMINAL_STATES:
            return self.end_on_rejected_goal(reason.strip(), now_s)
        return Step()

    def command_for(self, key: Hashable, v: float, omega: float, now_s: float = 0.0, hold: bool = False) -> Step:
        """A lockstep command: applied when it answers the frame waiting for one (else ignored:
        an answer to an older frame, after a timeout). hold: local costmaps are published (a
        stereo node runs), so a command that comes before its frame's waits for it."""
        if self.awaiting is None or key != self.awaiting:
            return Step()
        if hold and key not in self.observed_keys:  # its local costmap has not come yet: hold it (module doc)
            self.held = (v, omega, now_s)
            return Step()
        return self.step(v, omega)

    def observed(self, key: Hashable) -> Step:
        """The local costmap of frame `key` came: a command held for it is applied."""
        self.observed_keys = [*self.observed_keys[-9:], key]
        if self.held is not None and key == self.awaiting:
            v, omega, _ = self.held
            return self.step(v, omega)
        return Step()

    def command_rejected(self) -> Step:
        """A lockstep command that could not be read: the waiting frame is answered with a stop."""
        return self.step(0.0, 0.0) if self.awaiting else Step()

    def real_time_command(self, v: float, omega: float) -> None:
        if self.rejected_goal is None:
            self.sim.apply_command(v, omega)

    # --- stepping --------------------------------------------------------------------
    def step(self, v: float, omega: float) -> Step:
        """Lockstep: apply (v, omega) (a bad one: hold still), advance one period, next frame or the end."""
        self.awaiting, self.held = None, None
        if self.rejected_goal is not None:
            return Step()
        rejected = ""
        try:
            self.sim.apply_command(v, omega)
        except NerfNavError as exc:
            rejected = f"command rejected, holding still: {exc}"
            self.sim.apply_command(0.0, 0.0)
        status = self.sim.advance(self.period_s)
        if status.state in ("goal_reached", "stuck", "timeout"):
            return Step(clock=True, status=True, logs=(("info", f"run ended: {status.state}: {status.message}"),),
                        rejected_command=rejected)
        return Step(frame=True, rejected_command=rejected)

    def frame_sent(self, key: Hashable, now_s: float) -> None:
        """A frame went out: it waits for its command."""
        self.awaiting = key
        self.sent_wall_s = now_s

    def tick(self, now_s: float, matched: bool = True) -> Step:
        """The node's timer: a start that waited for its subscribers (`set_goal`), clock before
        the start, repeated terminal status, lockstep timeout, real-time stepping."""
        if self.rejected_goal is None and not self.started:
            if self.start_pending_s is not None:
                if matched:
                    return dataclasses.replace(self._start(now_s), clock=True)
                if now_s - self.start_pending_s > START_GATE_S:
                    return dataclasses.replace(self._start(now_s, f"frame topics' subscribers still not matched "
                                                                  f"after {START_GATE_S:.0f} s: starting anyway "
                                                                  "(a late subscriber misses the first frames)"),
                                               clock=True)
            return Step(clock=True)  # sim-time nodes get a time before the run starts
        if self.state in TERMINAL_STATES:
            if now_s - self.sent_wall_s > REPEAT_STATUS_S:  # the final status, repeated for late listeners
                self.sent_wall_s = now_s
                return Step(status=True)
            return Step()
        if self.lockstep:
            if self.held is not None and now_s - self.held[2] > HOLD_FOR_PERCEPTION_S:
                v, omega, _ = self.held  # its local costmap never came (rejected): the latest one
                step = self.step(v, omega)
                return dataclasses.replace(step, logs=(("warning", "the local costmap of the commanded frame did "
                                                        "not come: perceived cost on the latest one"), *step.logs))
            if self.awaiting is not None and self.held is None and now_s - self.sent_wall_s > self.timeout_s:
                self.command_timeouts += 1
                warning = (f"no /cmd_vel_stamped for frame {self.awaiting} within {self.timeout_s:.0f} s "
                           f"(timeout #{self.command_timeouts}): holding still")
                step = self.step(0.0, 0.0)
                return dataclasses.replace(step, logs=(("warning", warning), *step.logs))
            return Step()
        dt = now_s - self.last_wall_s
        self.last_wall_s = now_s
        self.sim.advance(min(dt, MAX_REAL_TIME_STEP_S))
        frame = self.sim.sim_time_s >= self.next_frame_s
        if frame:
            self.next_frame_s += self.period_s
        return Step(clock=True, frame=frame)
