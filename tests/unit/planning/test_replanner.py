"""The global planner's policy core: rate limit, hysteresis, unreachable goals."""
from __future__ import annotations

import numpy as np
import pytest

from nerf_nav.errors import ConfigError
from nerf_nav.planning.astar import AStarConfig
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.inflation import InflationConfig
from nerf_nav.planning.replanner import Replanner, ReplannerConfig

LETHAL = 10.0
NO_INFLATION = InflationConfig(radius_m=0.0, decay_radius_m=0.0, decay_cost=0.0, halo_slope_per_m=0.0,
                               halo_radius_m=0.0)


def grid(wall_col: int | None = None, gap_row: int | None = None, h: int = 20, w: int = 30) -> Grid2D:
    data = np.zeros((h, w), np.float32)
    if wall_col is not None:
        data[:, wall_col] = LETHAL
        if gap_row is not None:
            data[gap_row, wall_col] = 0.0
    return Grid2D(data, 1.0)


def core(**kw) -> Replanner:
    return Replanner(AStarConfig(lethal_cost=LETHAL), NO_INFLATION, ReplannerConfig(**kw))


def test_plans_then_keeps_the_path_within_the_rate_limit():
    r = core(max_rate_hz=0.5)
    r.set_goal((25.5, 10.5))
    first = r.step(grid(), (2.5, 10.5), 1.0)
    assert first.replanned and first.changed and first.path is not None and r.replans == 1
    kept = r.step(grid(wall_col=15), (2.5, 10.5), 2.0)  # 1 s later: < 1 / 0.5 Hz
    assert not kept.replanned and kept.path is first.path
    again = r.step(grid(), (2.5, 10.5), 3.0)
    assert again.replanned and again.path is first.path and not again.changed  # same map: same path kept


def test_hysteresis_keeps_a_near_equal_path_and_takes_a_much_cheaper_one():
    r = core(replace_margin=0.05)
    r.set_goal((25.5, 10.5))
    detour = grid(wall_col=15, gap_row=2)
    first = r.step(detour, (2.5, 10.5), 1.0).path
    open_map = grid()
    better = r.step(open_map, (2.5, 10.5), 2.0)
    assert better.changed and better.path.cost < 0.9 * first.cost  # the wall is gone: straight is cheaper
    r.replace_margin = 0.99
    same = r.step(detour, (2.5, 10.5), 3.0)  # the old straight path is now blocked: must be replaced
    assert same.changed and same.path is not better.path


def test_a_goal_walled_off_is_declared_unreachable_after_n_consecutive_replans_once():
    r = core(unreachable_after_replans=3)
    r.set_goal((25.5, 10.5))
    walled = grid(wall_col=15)
    outs = [r.step(walled, (2.5, 10.5), float(t)) for t in range(1, 6)]
    assert all(o.path is None and "NoPathFoundError" in o.failure for o in outs)
    assert [bool(o.unreachable) for o in outs] == [False, False, True, False, False]  # declared once
    assert "unreachable" in outs[2].unreachable and "3 consecutive" in outs[2].unreachable


def test_a_path_in_between_resets_the_count_and_a_lethal_start_proves_nothing():
    r = core(unreachable_after_replans=2)
    r.set_goal((25.5, 10.5))
    walled = grid(wall_col=15)
    assert not r.step(walled, (2.5, 10.5), 1.0).unreachable
    assert r.step(grid(), (2.5, 10.5), 2.0).path is not None  # a path again: count reset
    assert not r.step(walled, (2.5, 10.5), 3.0).unreachable
    start_in_wall = r.step(walled, (15.5, 10.5), 4.0)
    assert "StartOccupiedError" in start_in_wall.failure and not start_in_wall.unreachable
    assert not r.step(walled, (2.5, 10.5), 5.0).unreachable  # the lethal start reset the count
    assert r.step(walled, (2.5, 10.5), 6.0).unreachable


def test_a_lethal_goal_next_to_reachable_ground_does_not_count_and_a_spent_budget_does_not():
    r = core(unreachable_after_replans=1)  # goal_tolerance_m 10: the goal region reaches this side
    r.set_goal((15.5, 10.5))
    out = r.step(grid(wall_col=15), (2.5, 10.5), 1.0)
    assert "GoalOccupiedError" in out.failure and not out.unreachable and out.path is None
    strict = core(unreachable_after_replans=1, goal_tolerance_m=0.0)  # only the goal cell itself counts
    strict.set_goal((15.5, 10.5))
    out = strict.step(grid(wall_col=15), (2.5, 10.5), 1.0)
    assert "GoalOccupiedError" in out.failure and out.unreachable
    budget = Replanner(AStarConfig(lethal_cost=LETHAL, max_expansions=3), NO_INFLATION,
                       ReplannerConfig(unreachable_after_replans=1))
    budget.set_goal((25.5, 10.5))
    out = budget.step(grid(), (2.5, 10.5), 1.0)
    assert "SearchBudgetError" in out.failure and not out.unreachable


def test_zero_never_declares_and_a_new_goal_starts_over():
    r = core(unreachable_after_replans=0)
    r.set_goal((25.5, 10.5))
    assert not any(r.step(grid(wall_col=15), (2.5, 10.5), float(t)).unreachable for t in range(1, 8))
    r = core(unreachable_after_replans=2)
    r.set_goal((25.5, 10.5))
    r.step(grid(wall_col=15), (2.5, 10.5), 1.0)
    r.set_goal((10.5, 10.5))  # reachable on this side of the wall
    assert r.step(grid(wall_col=15), (2.5, 10.5), 2.0).path is not None


@pytest.mark.parametrize("kw, field", [({"max_rate_hz": 0.0}, "max_rate_hz"), ({"max_rate_hz": float("nan")}, "max_rate_hz"),
                                       ({"replace_margin": -0.1}, "replace_margin"), ({"replace_margin": 1.0}, "replace_margin"),
                                       ({"unreachable_after_replans": -1}, "unreachable_after_replans"),
                                       ({"unreachable_after_replans": 1.5}, "unreachable_after_replans"),
                                       ({"unreachable_after_replans": True}, "unreachable_after_replans"),
                                       ({"goal_tolerance_m": -1.0}, "goal_tolerance_m")])
def test_bad_parameters_are_config_errors_naming_the_field(kw, field):
    with pytest.raises(ConfigError, match=field):
        core(**kw)


def test_goal_region_reachability_is_the_proof():
    from nerf_nav.planning.astar import goal_region_reachable

    walled = grid(wall_col=15)
    assert not goal_region_reachable(walled, (2.5, 10.5), (25.5, 10.5), 10.0)  # across the wall
    assert goal_region_reachable(walled, (2.5, 10.5), (25.5, 10.5), 11.0)  # 11 m reaches this side
    assert goal_region_reachable(grid(wall_col=15, gap_row=3), (2.5, 10.5), (25.5, 10.5), 0.0)  # a gap
    assert goal_region_reachable(walled, (15.5, 10.5), (25.5, 10.5), 0.0)  # a lethal start proves nothing


def test_a_goal_in_a_pocket_walled_off_from_the_rover_is_unreachable():
    data = np.zeros((20, 30), np.float32)
    data[5:16, 18] = data[5:16, 28] = LETHAL  # a closed box around the goal
    data[5, 18:29] = data[15, 18:29] = LETHAL
    r = core(unreachable_after_replans=2, goal_tolerance_m=2.0)
    r.set_goal((23.5, 10.5))
    outs = [r.step(Grid2D(data, 1.0), (2.5, 10.5), float(t)) for t in (1, 2)]
    assert "NoPathFoundError" in outs[0].failure and not outs[0].unreachable and outs[1].unreachable


def test_step_without_a_goal_is_an_error():
    with pytest.raises(ConfigError, match="set_goal"):
        core().step(grid(), (2.5, 10.5), 1.0)


def boxed_in(ring_radius: int = 3, h: int = 20, w: int = 30) -> Grid2D:
    """A ring of lethal cells ring_radius cells round the rover at (5.5, 10.5): its own map
    shuts it in (the goal at (25.5, 10.5) is open ground beyond)."""
    data = np.zeros((h, w), np.float32)
    i, j = np.mgrid[0:h, 0:w]
    d = np.maximum(abs(i - 10), abs(j - 5))
    data[d == ring_radius] = LETHAL
    return Grid2D(data, 1.0)


def test_clearing_around_the_rover_lets_it_out_of_a_ring_of_its_own_lethal_cells():
    off = core(unreachable_after_replans=2)
    off.set_goal((25.5, 10.5))
    outs = [off.step(boxed_in(), (5.5, 10.5), float(t)) for t in (1, 2)]
    assert outs[0].path is None and outs[1].unreachable  # without the recovery: declared unreachable

    r = core(unreachable_after_replans=2, clear_radius_m=4.0)
    r.set_goal((25.5, 10.5))
    outs = [r.step(boxed_in(), (5.5, 10.5), float(t)) for t in (1, 2, 3)]
    assert all(o.replanned and o.path is not None and not o.failure and not o.unreachable for o in outs)
    assert "the 20 lethal cells within 4 m of the rover cleared to 9.9" in outs[0].cleared  # not the 4 corners at 4.2 m
    assert r.clear_events == 3 and "clear #1" in outs[0].cleared

    cells = outs[0].path.cells
    crossed = boxed_in().data[cells[:, 0], cells[:, 1]] >= LETHAL
    assert crossed.sum() == 1  # the way out crosses the ring once, at its cheapest, then goes to the goal
    assert r.step(grid(), (5.5, 10.5), 4.0).cleared == ""  # an open map needs no clearing


def test_clearing_does_not_reach_a_wall_beyond_its_radius_nor_hide_a_real_proof():
    r = core(unreachable_after_replans=2, clear_radius_m=2.0)  # the ring is 3 cells away: out of reach
    r.set_goal((25.5, 10.5))
    outs = [r.step(boxed_in(), (5.5, 10.5), float(t)) for t in (1, 2)]
    assert outs[0].path is None and outs[0].cleared == "" and outs[1].unreachable
    far = core(unreachable_after_replans=2, clear_radius_m=4.0)  # a wall far from the rover stays a wall
    far.set_goal((25.5, 10.5))
    outs = [far.step(grid(wall_col=15), (2.5, 10.5), float(t)) for t in (1, 2)]
    assert all(o.path is None and o.cleared == "" for o in outs) and outs[1].unreachable
    near = core(unreachable_after_replans=2, clear_radius_m=4.0)  # a wall within reach, the goal cut off anyway
    data = grid(wall_col=4).data
    data[:, 15] = LETHAL
    near.set_goal((25.5, 10.5))
    outs = [near.step(Grid2D(data, 1.0), (2.5, 10.5), float(t)) for t in (1, 2)]
    assert "no path then either (NoPathFoundError)" in outs[0].cleared and outs[1].unreachable


def test_clearing_gets_a_rover_standing_in_a_lethal_cell_moving_but_not_over_a_spent_budget():
    r = core(clear_radius_m=1.5)
    r.set_goal((25.5, 10.5))
    out = r.step(grid(wall_col=15), (15.5, 10.5), 1.0)  # in the wall: StartOccupied, the wall cleared near it
    assert out.path is not None and "StartOccupiedError" in out.cleared
    budget = Replanner(AStarConfig(lethal_cost=LETHAL, max_expansions=3), NO_INFLATION,
                       ReplannerConfig(clear_radius_m=4.0))
    budget.set_goal((25.5, 10.5))
    out = budget.step(boxed_in(), (5.5, 10.5), 1.0)
    assert "SearchBudgetError" in out.failure and out.cleared == ""


def test_a_cleared_search_that_spends_its_budget_leaves_the_uncleared_proof_standing():
    data = boxed_in().data
    data[:, 20] = LETHAL  # and a wall across the map in front of the goal
    walled = Grid2D(data, 1.0)
    for r in (0.0, 4.0):
        p = Replanner(AStarConfig(lethal_cost=LETHAL, max_expansions=60), NO_INFLATION,
                      ReplannerConfig(unreachable_after_replans=2, clear_radius_m=r))
        p.set_goal((25.5, 10.5))
        outs = [p.step(walled, (5.5, 10.5), float(t)) for t in (1, 2)]
        assert outs[0].path is None and not outs[0].unreachable and outs[1].unreachable, r
        assert ("SearchBudgetError" in outs[0].cleared) == (r > 0)


def test_a_lethal_goal_next_to_passable_ground_clears_nothing():
    r = core(unreachable_after_replans=1, clear_radius_m=30.0)
    r.set_goal((15.5, 10.5))
    out = r.step(grid(wall_col=15), (2.5, 10.5), 1.0)
    assert "GoalOccupiedError" in out.failure and out.cleared == "" and out.path is None and not out.unreachable


def test_clearing_reaches_past_the_footprint_inflation_and_keeps_hysteresis():
    inflation = InflationConfig(radius_m=1.2, decay_radius_m=0.0, decay_cost=0.0, halo_slope_per_m=0.0,
                                halo_radius_m=0.0)
    ring = boxed_in(ring_radius=5)
    r = Replanner(AStarConfig(lethal_cost=LETHAL), inflation, ReplannerConfig(clear_radius_m=5.0))
    r.set_goal((25.5, 10.5))
    first = r.step(ring, (5.5, 10.5), 1.0)
    assert first.path is not None and "within 6.2 m" in first.cleared  # the ring's grown cells do not close it
    kept = r.step(ring, (5.5, 10.5), 2.0)  # the same frame again: cleared again, near-equal, the path kept
    assert kept.replanned and kept.cleared and kept.path is first.path and not kept.changed


@pytest.mark.parametrize("field", ["clear_radius_m", "clear_cost"])
@pytest.mark.parametrize("bad", [-1.0, float("nan"), True])
def test_bad_clear_parameters_are_config_errors_naming_the_field(field, bad):
    with pytest.raises(ConfigError, match=field):
        ReplannerConfig(**{field: bad})


def test_clear_cost_must_be_passable():
    with pytest.raises(ConfigError, match="clear_cost"):
        core(clear_radius_m=3.0, clear_cost=LETHAL)
    core(clear_cost=LETHAL)  # irrelevant while the recovery is off
    with pytest.raises(ConfigError, match="clear_radius_m"):
        core(clear_radius_m=-1.0)
