"""The arc selector's per-frame cycle: readiness, fallbacks, inflation policy, the answer."""
from __future__ import annotations

import numpy as np

from nerf_nav.planning.arc_cycle import MAX_GLOBAL_MAPS, MAX_PENDING, MAX_PLANS, MAX_POSES, ArcCycle
from nerf_nav.planning.arcs import GLOBAL_LAYER_INFLATION, LOCAL_LAYER_INFLATION, ArcSelector, ArcSelectorConfig
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.inflation import inflate, inflate_near

LETHAL = 10.0


def local_grid(cost: float = 0.0, rock_at: tuple[int, int] | None = None) -> Grid2D:
    data = np.full((20, 40), cost, np.float32)
    if rock_at is not None:
        data[rock_at] = LETHAL
    return Grid2D(data, 1.0, 30.0, 20.0)


def global_grid(cost: float = 0.0) -> Grid2D:
    data = np.full((60, 120), cost, np.float32)
    data[30, 40] = LETHAL
    return Grid2D(data, 1.0)


def cycle(lockstep: bool = True, **kw) -> ArcCycle:
    return ArcCycle(ArcSelectorConfig(**kw), LOCAL_LAYER_INFLATION, GLOBAL_LAYER_INFLATION, lockstep)


def test_a_frame_is_ready_with_goal_pose_plan_and_global_map_in_lockstep():
    c = cycle()
    c.add_pose(1, (32.0, 30.0, 0.0))
    assert not c.ready(1)  # no goal
    c.add_global_map(0, global_grid())  # before the goal: the prior, no frame's
    assert c.global_prior is not None and not c.global_maps
    c.set_goal((60.0, 30.0))
    assert not c.ready(1)
    c.add_plan(1, np.array([[32.0, 30.0], [60.0, 30.0]]))
    assert not c.ready(1)  # the frame's global map is missing
    c.add_global_map(1, global_grid())
    assert c.ready(1) and not c.ready(2)
    free = cycle(lockstep=False, global_layer="none")
    free.set_goal((60.0, 30.0))
    free.add_pose(1, (32.0, 30.0, 0.0))
    assert free.ready(1)


def test_waiting_frames_are_bounded_and_taken_when_ready_or_overdue():
    c = cycle()
    overflow = [c.wait(k, f"msg{k}", now_s=float(k)) for k in range(MAX_PENDING + 2)]
    assert overflow[:MAX_PENDING] == [[]] * MAX_PENDING and overflow[-2:] == [["msg0"], ["msg1"]]
    c.set_goal((60.0, 30.0))
    c.add_pose(3, (32.0, 30.0, 0.0))
    c.add_plan(3, np.zeros((0, 2)))
    c.add_global_map(3, global_grid())
    assert c.take_ready() == ["msg3"] and 3 not in c.pending
    assert c.take_overdue(now_s=6.5, wait_s=2.0) == ["msg2", "msg4"]
    assert list(c.pending) == list(range(5, MAX_PENDING + 2))
    c.forget(5)
    assert list(c.pending) == list(range(6, MAX_PENDING + 2))


def test_no_input_or_goal_reached_commands_a_stop():
    c = cycle()
    out = c.command(1, local_grid())
    assert (out.v_m_s, out.omega_rad_s, out.log) == (0.0, 0.0, "no_input")
    c.set_goal((33.0, 30.0))
    c.add_pose(2, (32.5, 30.0, 0.0))
    out = c.command(2, lambda: (_ for _ in ()).throw(AssertionError("not converted")))
    assert (out.v_m_s, out.log) == (0.0, "reached")


def test_the_command_is_the_selector_on_the_inflated_local_and_the_haloed_global_map():
    c = cycle()
    pose = (32.0, 30.0, 0.0)
    c.set_goal((100.0, 30.0))
    c.add_pose(7, pose)
    plan = np.array([[32.0, 30.0], [50.0, 35.0], [100.0, 30.0]])
    c.add_plan(7, plan)
    g = global_grid(cost=1.0)
    c.add_global_map(7, g)
    local = local_grid(cost=0.5, rock_at=(12, 8))
    out = c.command(7, local)
    # the same by hand: local footprint inflation, the plan's look-ahead point, global halo near the rover
    cfg = c.config
    reach_m = cfg.v_m_s * cfg.arc_horizon_s
    ref = ArcSelector(cfg).select(inflate(local, LETHAL, LOCAL_LAYER_INFLATION), pose, _lookahead(plan, pose, cfg),
                                  inflate_near(g, LETHAL, GLOBAL_LAYER_INFLATION, pose[:2], reach_m))
    assert (out.v_m_s, out.omega_rad_s) == (float(ref.v_m_s), float(ref.omega_rad_s))


def _lookahead(plan, pose, cfg):
    from nerf_nav.planning.arcs import local_goal_from_path

    return local_goal_from_path(plan, pose, cfg.lookahead_m, (100.0, 30.0))


def test_the_global_layer_falls_back_to_the_latest_map_then_the_prior():
    c = cycle()
    prior = global_grid(cost=2.0)
    c.add_global_map(0, prior)
    c.set_goal((100.0, 30.0))
    pose = (32.0, 30.0, 0.0)
    near = c.global_layer(5, pose)
    assert near is not None and near.data[30, 32] == prior.data[30, 32]  # the prior, far from the rock
    assert np.array_equal(near.data, inflate_near(prior, LETHAL, GLOBAL_LAYER_INFLATION, pose[:2], 17.5).data)
    latest = global_grid(cost=3.0)
    c.add_global_map(4, latest)
    assert c.global_layer(5, pose).data[30, 32] == np.float32(3.0)  # no map of frame 5: the latest
    assert cycle(global_layer="none").global_layer(5, pose) is None


def test_a_failing_selection_stops_and_says_why():
    c = cycle(lockstep=False)
    c.set_goal((100.0, 30.0))
    c.add_pose(1, (32.0, 30.0, 0.0))
    c.add_plan(1, np.array([[32.0, 30.0], [np.nan, 30.0], [100.0, 30.0]]))
    out = c.command(1, local_grid())
    assert (out.v_m_s, out.omega_rad_s, out.log) == (0.0, 0.0, "failed") and "NaN" in out.message


def test_poses_plans_and_global_maps_are_bounded():
    c = cycle()
    c.set_goal((100.0, 30.0))
    n = 50
    assert n > max(MAX_POSES, MAX_PLANS, MAX_GLOBAL_MAPS)
    for k in range(n):
        c.add_pose(k, (float(k), 0.0, 0.0))
        c.add_plan(k, np.zeros((0, 2)))
        c.add_global_map(k, global_grid())
    assert list(c.odom) == list(range(n - MAX_POSES, n)) and list(c.plans) == list(range(n - MAX_PLANS, n))
    assert list(c.global_maps) == list(range(n - MAX_GLOBAL_MAPS, n))


def test_a_frame_sent_again_gets_the_same_answer_and_the_selector_runs_once():
    """The selector keeps state (the rotate-in-place recovery): answering one frame twice
    would advance it twice and make the run depend on whether a frame was sent again."""
    c = cycle()
    c.set_goal((60.0, 30.0))
    c.add_pose(1, (32.0, 30.0, 0.0))
    c.add_plan(1, np.array([[32.0, 30.0], [60.0, 30.0]]))
    c.add_global_map(1, global_grid())
    calls = []
    select = c.selector.select
    c.selector.select = lambda *a: calls.append(1) or select(*a)
    first = c.command(1, local_grid())
    again = c.command(1, local_grid(rock_at=(10, 5)))  # whatever the copy holds
    assert again == first and len(calls) == 1
    c.add_pose(2, (33.0, 30.0, 0.0))
    c.command(2, local_grid())
    assert len(calls) == 2  # a new frame is answered anew
    c.command(1, local_grid())
    assert len(calls) == 3  # an older frame again: time went back (a replay restarted), answered anew


def test_a_blocked_frame_backs_up_with_the_reason_when_the_recovery_is_on():
    for backup_m, expect in ((0.0, "blocked"), (3.0, "backup")):
        c = cycle(lockstep=False, backup_distance_m=backup_m, rotate_in_place_rad=0.0)
        c.set_goal((100.0, 30.0))
        c.add_pose(1, (32.0, 30.0, 0.0))
        c.add_plan(1, np.array([[32.0, 30.0], [100.0, 30.0]]))
        out = c.command(1, local_grid(cost=LETHAL))
        assert out.log == expect and "no admissible arc" in out.message
        assert (out.v_m_s < 0.0 and out.omega_rad_s == 0.0) if expect == "backup" else out.v_m_s == 0.0


def test_a_frame_driven_on_a_slow_tier_is_logged_with_its_reason():
    wall = local_grid()
    data = wall.data.copy()
    data[:, 12] = LETHAL  # x = 42 m, 10 m ahead: every 17.5 m arc meets it (grown by the footprint), 8.75 m ones not
    wall = wall.with_data(data)
    for tiers, expect in ((0, "blocked"), (2, "slow")):
        c = cycle(lockstep=False, slow_arc_tiers=tiers, rotate_in_place_rad=0.0)
        c.set_goal((100.0, 30.0))
        c.add_pose(1, (32.0, 30.0, 0.0))
        c.add_plan(1, np.array([[32.0, 30.0], [100.0, 30.0]]))
        out = c.command(1, wall)
        assert out.log == expect and "no admissible arc" in out.message
        assert out.v_m_s == (0.0 if expect == "blocked" else 1.75)
