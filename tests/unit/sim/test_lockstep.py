"""The simulator node's run loop: start, lockstep handshake, timeouts, real time, the end."""
from __future__ import annotations

import dataclasses
import math

import pytest

from nerf_nav.errors import InputError
from nerf_nav.sim.lockstep import REJECTED_GOAL, RunLoop, Step


@dataclasses.dataclass
class Status:
    state: str = "waiting"
    message: str = "no command yet"


class FakeSim:
    """Stands in for sim.simulation.Simulation: records commands, ends after `end_after_s`."""

    def __init__(self, end_after_s: float = math.inf):
        self.sim_time_s = 0.0
        self.commands: list[tuple[float, float]] = []
        self.goal = None
        self.end_after_s = end_after_s
        self._status = Status()

    def set_goal(self, x, y):
        if not (math.isfinite(x) and math.isfinite(y)):
            raise InputError("goal not finite")
        self.goal = (x, y)

    def apply_command(self, v, omega):
        if not math.isfinite(v):
            raise InputError(f"v={v} not finite")
        self.commands.append((v, omega))

    def advance(self, dt):
        self.sim_time_s += dt
        self._status = Status("goal_reached", "at the goal") if self.sim_time_s >= self.end_after_s \
            else Status("driving", "")
        return self._status

    def status(self):
        return self._status


def test_lockstep_start_handshake_and_the_end_of_the_run():
    sim = FakeSim(end_after_s=4.0)
    loop = RunLoop(sim, lockstep=True, period_s=2.0, timeout_s=60.0)
    assert loop.tick(0.0) == Step(clock=True) and loop.stamp_offset_ns == 0  # before the start: the clock
    step = loop.set_goal(95.0, 40.0, 1.0)
    assert step.frame and step.logs == (("info", "goal (95.0, 40.0): starting"),) and loop.stamp_offset_ns == 1
    assert loop.set_goal(90.0, 40.0, 1.5) == Step() and sim.goal == (90.0, 40.0)  # a new goal: no new start
    loop.frame_sent((2, 1), 2.0)
    assert loop.command_for((0, 1), 1.0, 0.1) == Step() and sim.commands == []  # an older frame's answer
    assert loop.command_for((2, 1), 1.0, 0.1) == Step(frame=True) and loop.awaiting is None
    loop.frame_sent((4, 1), 3.0)
    step = loop.command_for((4, 1), 1.0, 0.0)
    assert step.clock and step.status and not step.frame and "run ended: goal_reached" in step.logs[0][1]
    assert loop.tick(3.5) == Step() and loop.tick(4.1) == Step(status=True)  # repeated once a second
    assert loop.tick(4.5) == Step()


def test_the_first_frame_waits_until_its_subscribers_are_matched():
    loop = RunLoop(FakeSim(), lockstep=True, period_s=2.0, timeout_s=60.0)
    step = loop.set_goal(95.0, 40.0, 1.0, matched=False)
    assert not step.frame and not loop.started and "waiting" in step.logs[0][1]
    assert loop.set_goal(95.0, 40.0, 1.5, matched=False) == Step()  # said once
    assert loop.tick(2.0, matched=False) == Step(clock=True) and loop.stamp_offset_ns == 0
    step = loop.tick(2.5, matched=True)
    assert step.frame and step.clock and loop.started and step.logs == (("info", "goal (95.0, 40.0): starting"),)
    assert loop.tick(3.0, matched=True) == Step()  # started once


def test_a_start_gate_that_never_opens_starts_after_its_deadline_with_a_warning():
    from nerf_nav.sim.lockstep import START_GATE_S

    loop = RunLoop(FakeSim(), lockstep=True, period_s=2.0, timeout_s=60.0)
    loop.set_goal(95.0, 40.0, 1.0, matched=False)
    assert loop.tick(1.0 + START_GATE_S - 0.1, matched=False) == Step(clock=True)
    step = loop.tick(1.0 + START_GATE_S + 0.1, matched=False)
    assert step.frame and loop.started and step.logs[0][0] == "warning" and "not matched" in step.logs[0][1]


def test_a_command_that_comes_before_its_frames_local_costmap_waits_for_it():
    """Perceived cost is integrated on the answered frame's local costmap, whichever of the
    command and the costmap the simulator took first."""
    sim = FakeSim()
    loop = RunLoop(sim, lockstep=True, period_s=2.0, timeout_s=60.0)
    loop.set_goal(95.0, 40.0, 0.0)
    loop.frame_sent((0, 1), 0.0)
    assert loop.command_for((0, 1), 1.0, 0.1, now_s=0.1, hold=True) == Step() and sim.commands == []
    assert loop.observed((0, 1)) == Step(frame=True) and sim.commands == [(1.0, 0.1)]
    loop.frame_sent((2, 1), 1.0)
    assert loop.observed((2, 1)) == Step()  # costmap first: the command goes on at once
    assert loop.command_for((2, 1), 1.0, 0.0, now_s=1.1, hold=True) == Step(frame=True)
    loop.frame_sent((4, 1), 2.0)
    assert loop.command_for((4, 1), 0.5, 0.0, now_s=2.1, hold=True) == Step()
    assert loop.tick(2.5) == Step()  # held ...
    step = loop.tick(4.2)  # ... at most HOLD_FOR_PERCEPTION_S: a costmap that never comes
    assert step.frame and step.logs[0][0] == "warning" and sim.commands[-1] == (0.5, 0.0)
    loop.frame_sent((6, 1), 5.0)
    assert loop.command_for((6, 1), 1.0, 0.0, now_s=5.1) == Step(frame=True)  # no stereo node: no hold


def test_a_missing_or_bad_command_holds_the_rover_still():
    sim = FakeSim()
    loop = RunLoop(sim, lockstep=True, period_s=2.0, timeout_s=10.0)
    loop.set_goal(95.0, 40.0, 0.0)
    loop.frame_sent((0, 1), 0.0)
    assert loop.tick(5.0) == Step()
    step = loop.tick(10.5)
    assert step.frame and step.logs[0][0] == "warning" and loop.command_timeouts == 1 and sim.commands == [(0.0, 0.0)]
    loop.frame_sent((2, 1), 11.0)
    step = loop.command_for((2, 1), math.nan, 0.0)
    assert step.frame and "holding still" in step.rejected_command and sim.commands[-1] == (0.0, 0.0)
    loop.frame_sent((4, 1), 12.0)
    assert loop.command_rejected() == Step(frame=True) and loop.command_rejected() == Step()  # nothing waits


def test_rejected_and_unreachable_goals_end_the_run():
    sim = FakeSim()
    loop = RunLoop(sim, lockstep=False, period_s=2.0, timeout_s=10.0)
    assert loop.goal_unreachable("no path", 0.0) == Step()  # no run yet
    loop.set_goal(95.0, 40.0, 0.0)
    with pytest.raises(InputError, match="empty reason"):
        loop.goal_unreachable("  ", 0.5)
    step = loop.goal_unreachable(" no path ", 1.0)
    assert step.clock and step.status and loop.rejected_goal == "no path"
    assert loop.state_and_message() == (REJECTED_GOAL, "rejected_goal: no path")
    assert loop.set_goal(1.0, 1.0, 2.0) == Step() and loop.goal_unreachable("again", 2.0) == Step()
    loop.real_time_command(1.0, 0.0)
    assert sim.commands == []  # the run has ended


def test_real_time_advances_by_the_wall_clock_and_sends_a_frame_every_period():
    sim = FakeSim()
    loop = RunLoop(sim, lockstep=False, period_s=1.0, timeout_s=10.0)
    assert not loop.set_goal(95.0, 40.0, 0.0).frame  # real time: frames come from the ticks
    frames = [loop.tick(t).frame for t in (0.3, 0.6, 0.9, 1.2, 3.0, 3.5)]
    assert frames == [True, False, False, True, False, True]
    assert sim.sim_time_s == pytest.approx(1.2 + 0.5 + 0.5)  # a long gap advances at most 0.5 s
