"""No-progress check and the blocked way ahead (planning/progress.py, planning/replanner.py)."""
from __future__ import annotations

import numpy as np
import pytest

from nerf_nav.errors import ConfigError
from nerf_nav.planning.astar import AStarConfig
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.inflation import InflationConfig
from nerf_nav.planning.progress import ProgressChecker, blocked_way, near
from nerf_nav.planning.replanner import Replanner, ReplannerConfig

LETHAL = 10.0
NO_INFLATION = InflationConfig(radius_m=0.0, decay_radius_m=0.0, decay_cost=0.0, halo_slope_per_m=0.0,
                               halo_radius_m=0.0)
START, GOAL = (2.5, 10.5), (27.5, 10.5)


def core(**kw) -> Replanner:
    r = Replanner(AStarConfig(lethal_cost=LETHAL), NO_INFLATION, ReplannerConfig(**kw))
    r.set_goal(GOAL)
    return r


def band_map(cost: float = 9.0) -> Grid2D:
    """20 x 30 open cells with a costly but passable band across the whole site (col 15)."""
    data = np.zeros((20, 30), np.float32)
    data[:, 15] = cost
    return Grid2D(data, 1.0)


def test_the_check_fires_once_per_timeout_while_the_rover_stays_and_never_while_it_moves():
    p = ProgressChecker(radius_m=2.0, timeout_s=10.0)
    assert [p.stalled((0.0, 0.0), t) for t in (0, 5, 9.9)] == [False] * 3
    assert p.stalled((1.0, 0.0), 10.0)  # within 2 m of the mark for 10 s
    assert not p.stalled((1.0, 0.0), 15.0) and p.stalled((1.0, 0.0), 20.0)  # the mark moved: another 10 s
    moving = ProgressChecker(radius_m=2.0, timeout_s=10.0)
    assert not any(moving.stalled((3.0 * t, 0.0), 2.0 * t) for t in range(20))  # 1.5 m/s: always progress
    back = ProgressChecker(radius_m=2.0, timeout_s=10.0)
    back.stalled((0.0, 0.0), 100.0)
    assert not back.stalled((0.0, 0.0), 112.0 - 100.0)  # time went back (replay restarted): re-marked
    assert not back.stalled((0.0, 0.0), 21.0) and back.stalled((0.0, 0.0), 22.0)


def test_the_blocked_way_is_the_stretch_ahead_grown_by_the_radius():
    g = band_map(0.0)
    path = np.stack([np.full(26, 10), np.arange(2, 28)], axis=1)  # row 10, cols 2..27
    way = blocked_way(g, path, start_m=4.0, length_m=6.0, radius_m=2.0)
    rows, cols = np.nonzero(way)
    assert cols.min() == 6 - 2 and cols.max() == 12 + 2 and rows.min() == 8 and rows.max() == 12
    assert not way[10, 2:4].any() and not way[10, 15:].any()  # not at the rover, not beyond the stretch
    assert not blocked_way(g, path, start_m=40.0, length_m=6.0, radius_m=2.0).any()  # past the path's end
    assert not blocked_way(g, np.zeros((0, 2), int), 0.0, 6.0, 2.0).any()
    assert near(g, (10.5, 10.5), 1.0).sum() == 5  # the cell and its 4 neighbours


def test_a_stalled_rover_gets_a_plan_around_the_way_ahead_at_once():
    r = core(progress_timeout_s=10.0, progress_radius_m=3.0, blocked_start_m=2.0, blocked_length_m=6.0,
             blocked_radius_m=2.0, max_rate_hz=0.01)  # the rate limit would keep the path for 100 s
    first = r.step(band_map(), START, 0.0)
    assert first.path is not None and set(first.path.cells[:, 0]) == {10}  # straight through the band
    at_band = (13.5, 10.5)
    outs = [r.step(band_map(), at_band, float(t)) for t in range(1, 12)]
    fired = [o for o in outs if o.blocked]
    assert len(fired) == 1 and "no progress" in fired[0].blocked and r.blocked_events == 1
    assert fired[0].replanned and fired[0].changed
    crossing = fired[0].path.cells[fired[0].path.cells[:, 1] == 15, 0]
    assert len(crossing) and np.all((crossing < 8) | (crossing > 12))  # it crosses the band beside the block
    assert r.blocked[10, 13] and r.blocked[10, 15]  # the block reaches back to the rover's cell ...
    assert r.costmap.data[10, 13] < LETHAL and r.costmap.data[10, 15] >= LETHAL  # ... which the planner keeps open


def test_blocks_that_wall_the_rover_in_are_dropped_and_never_declare_the_goal_unreachable():
    data = np.full((20, 30), LETHAL, np.float32)
    data[9:12, :] = 0.0  # a 3-cell corridor, the only way to the goal
    corridor = Grid2D(data, 1.0)
    r = core(progress_timeout_s=10.0, progress_radius_m=3.0, blocked_start_m=2.0, blocked_length_m=6.0,
             blocked_radius_m=2.0, unreachable_after_replans=1)
    r.step(corridor, (5.5, 10.5), 0.0)
    outs = [r.step(corridor, (6.5, 10.5), float(t)) for t in range(1, 12)]
    fired = [o for o in outs if o.blocked]
    assert len(fired) == 1 and "dropped" in fired[0].blocked and fired[0].path is not None
    assert r.blocked is None and not any(o.unreachable for o in outs)


def test_off_by_default_a_stalled_rover_keeps_its_path():
    r = core(max_rate_hz=0.01)
    first = r.step(band_map(), START, 0.0).path
    outs = [r.step(band_map(), (13.5, 10.5), float(t)) for t in range(1, 200, 5)]
    assert not any(o.blocked for o in outs) and r.blocked is None and r.blocked_events == 0
    assert all(o.path is first for o in outs)


def gapped_edge_map() -> Grid2D:
    """40 x 30: a field edge of capped cells (9.9, stereo's lethal) at col 15, rows 4-35, with
    one-cell gaps of unknown-priced ground (0) every 3 rows; the open way around is rows < 4."""
    data = np.zeros((40, 30), np.float32)
    data[4:36, 15] = 9.9
    data[6:36:3, 15] = 0.0
    return Grid2D(data, 1.0)


def stalled_plans(**kw):
    footprint = InflationConfig(radius_m=1.0, decay_radius_m=1.0, decay_cost=0.0, halo_slope_per_m=0.0,
                                halo_radius_m=0.0)
    r = Replanner(AStarConfig(lethal_cost=LETHAL), footprint, ReplannerConfig(
        progress_timeout_s=10.0, progress_radius_m=3.0, blocked_start_m=1.0, blocked_length_m=3.0,
        blocked_radius_m=0.5, max_rate_hz=0.01, **kw))
    r.set_goal((27.5, 20.5))
    g = gapped_edge_map()
    r.step(g, (2.5, 20.5), 0.0)
    outs = [r.step(g, (13.5, 20.5), float(t)) for t in range(1, 12)]
    fired = [o for o in outs if o.blocked]
    assert len(fired) == 1 and fired[0].path is not None
    return r, fired[0]


def test_a_stall_makes_the_capped_cells_near_it_lethal_so_the_plan_leaves_the_edge_not_only_the_gap():
    # the tube shuts the gap ahead; the planner takes the next gap a few cells along the same edge
    tube, out = stalled_plans()
    rows = out.path.cells[out.path.cells[:, 1] == 15, 0]
    assert len(rows) and 4 <= rows.min() <= 35 and not tube.stalls
    # with the stall points: the capped cells within 40 m are walls, they grow by the 1 m footprint and close
    # the one-cell gaps, so the plan crosses col 15 only around the edge's end
    wall, out = stalled_plans(stall_lethal_radius_m=40.0, stall_lethal_cost=9.9)
    rows = out.path.cells[out.path.cells[:, 1] == 15, 0]
    assert len(rows) and np.all((rows < 4) | (rows > 35)) and wall.stalls == [(13.5, 20.5)]
    assert "the 22 cells >= 9.9 within 40 m of it lethal now" in out.blocked  # rows 4-35 less the 10 gaps
    assert wall.costmap.data[10, 15] >= LETHAL and wall.costmap.data[20, 13] < LETHAL  # not the rover's cell
    # beyond the radius the capped cells stay as the map prices them
    near_only, out = stalled_plans(stall_lethal_radius_m=5.0, stall_lethal_cost=9.9)
    assert near_only.costmap.data[4, 15] < LETHAL and near_only.costmap.data[20, 15] >= LETHAL
    near_only.set_goal((27.5, 20.5))
    assert not near_only.stalls and near_only.blocked is None  # a new goal forgets them


def test_stall_points_that_wall_the_rover_in_are_dropped_with_the_blocks():
    data = np.full((20, 30), 9.9, np.float32)
    data[9:12, :] = 0.0  # the capped cells all round a corridor; the corridor leads to the goal
    r = core(progress_timeout_s=10.0, progress_radius_m=3.0, blocked_start_m=20.0, blocked_length_m=1.0,
             blocked_radius_m=0.5, stall_lethal_radius_m=50.0, stall_lethal_cost=9.9, unreachable_after_replans=1)
    g = Grid2D(data, 1.0)
    r.step(g, (5.5, 10.5), 0.0)
    outs = [r.step(g, (6.5, 10.5), float(t)) for t in range(1, 12)]
    fired = [o for o in outs if o.blocked]
    assert len(fired) == 1 and "dropped" in fired[0].blocked and fired[0].path is not None
    assert not r.stalls and r.blocked is None and not any(o.unreachable for o in outs)


@pytest.mark.parametrize("field", ["progress_timeout_s", "progress_radius_m", "blocked_start_m", "blocked_length_m",
                                   "blocked_radius_m", "stall_lethal_radius_m", "stall_lethal_cost"])
@pytest.mark.parametrize("bad", [-1.0, float("nan"), True])
def test_bad_progress_parameters_are_config_errors_naming_the_field(field, bad):
    with pytest.raises(ConfigError, match=field):
        ReplannerConfig(**{field: bad})
