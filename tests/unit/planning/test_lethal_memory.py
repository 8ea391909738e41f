"""The arc selector's lethal memory: near marks kept for some frames, cleared by a nearer view, not by a turn."""
from __future__ import annotations

import numpy as np
import pytest

from nerf_nav.errors import InputError
from nerf_nav.planning.arc_cycle import ArcCycle
from nerf_nav.planning.arcs import GLOBAL_LAYER_INFLATION, LOCAL_LAYER_INFLATION, ArcSelectorConfig
from nerf_nav.planning.grid import Grid2D
from nerf_nav.planning.lethal_memory import LethalMemory

LETHAL = 10.0


def frame(cost: float = 1.0, lethal_xy: tuple[float, float] | None = None, unknown_xy=None, yaw: float = 0.0,
          origin=(20.0, 10.0)) -> Grid2D:
    """A 20 x 20 m local costmap in map (1 m cells), optionally rotated, one lethal and one unknown point."""
    g = Grid2D(np.full((20, 20), cost, np.float32), 1.0, origin[0], origin[1], yaw)
    data = g.data.copy()
    for xy, v in ((lethal_xy, LETHAL), (unknown_xy, np.nan)):
        if xy is not None:
            i, j, inside = g.world_to_cell(np.array([xy]))
            assert inside[0]
            data[i[0], j[0]] = v
    return g.with_data(data)


def memory(frames=3, range_m=6.0, clear_m=1.0) -> LethalMemory:
    return LethalMemory(frames, range_m, clear_m, LETHAL)


def test_a_near_mark_survives_a_frame_that_misses_it_and_expires_after_its_frames():
    m = memory(frames=3)
    rock = (25.5, 15.5)
    m.update(frame(lethal_xy=rock), pose=(22.0, 15.0))  # 3.5 m away: remembered
    assert len(m) == 1
    for k in range(2):  # turned in place: the same range, seen below lethal; kept
        m.update(frame(cost=3.0), pose=(22.0, 15.0))
        assert m.apply(frame(cost=3.0)).sample(np.array([rock]))[0] == LETHAL, k
    m.update(frame(cost=3.0), pose=(22.0, 15.0))  # the third frame since the mark: forgotten
    assert len(m) == 0
    out = m.apply(frame(cost=3.0))
    assert out.sample(np.array([rock]))[0] == 3.0


def test_a_nearer_view_below_lethal_clears_a_mark_a_lethal_view_renews_it():
    m = memory(frames=3, clear_m=1.0)
    rock = (25.5, 15.5)
    m.update(frame(lethal_xy=rock), pose=(20.5, 15.5))  # marked from 5 m
    m.update(frame(cost=3.0), pose=(21.0, 15.5))  # 4.5 m: not 1 m nearer, kept
    assert len(m) == 1
    m.update(frame(lethal_xy=rock), pose=(21.0, 15.5))  # lethal again: renewed (its range 4.5 m now)
    m.update(frame(cost=3.0), pose=(21.0, 15.5))
    m.update(frame(cost=3.0), pose=(21.0, 15.5))
    assert len(m) == 1  # two frames since the renewal
    m.update(frame(cost=3.0), pose=(22.0, 15.5))  # 3.5 m, 1 m nearer than 4.5 m, below lethal: cleared
    assert len(m) == 0


def test_unknown_or_unseen_cells_neither_clear_nor_renew():
    m = memory(frames=2)
    rock = (25.5, 15.5)
    m.update(frame(lethal_xy=rock), pose=(22.0, 15.5))
    m.update(frame(unknown_xy=rock), pose=(25.0, 15.5))  # nearer but unknown there (the blind zone)
    assert len(m) == 1
    m.update(frame(origin=(60.0, 60.0)), pose=(25.0, 15.5))  # the grid does not hold it: kept until expiry
    assert len(m) == 0  # two frames since the mark


def test_far_marks_are_not_kept_and_a_rotated_grid_renews_the_same_point():
    m = memory(frames=5, range_m=6.0)
    m.update(frame(lethal_xy=(35.5, 15.5)), pose=(22.0, 15.5))  # 13.5 m: a far mark, not kept
    assert len(m) == 0
    rock = (25.5, 15.5)
    m.update(frame(lethal_xy=rock), pose=(22.0, 15.5))
    rotated = frame(lethal_xy=rock, yaw=0.3, origin=(20.0, 8.0))
    m.update(rotated, pose=(22.0, 15.5))
    assert len(m) <= 2  # one lattice point per half cell: the rotated view lands on or next to it
    out = m.apply(frame(cost=1.0, yaw=0.3, origin=(20.0, 8.0)))
    assert out.sample(np.array([rock]))[0] == LETHAL


def test_off_leaves_the_grid_alone_and_bad_parameters_are_refused():
    off = memory(frames=0)
    g = frame(lethal_xy=(25.5, 15.5))
    off.update(g, pose=(22.0, 15.5))
    assert len(off) == 0 and off.apply(frame()) is not None
    assert np.array_equal(off.apply(frame()).data, frame().data)
    for kw in ({"frames": -1}, {"frames": 1.5}, {"range_m": float("nan")}, {"clear_m": -1.0}):
        with pytest.raises(InputError):
            memory(**kw)
    with pytest.raises(InputError):
        memory().update(g, pose=(float("nan"), 0.0))
    with pytest.raises(ValueError):
        ArcSelectorConfig(lethal_memory_frames=-2)


def _cycle(frames: int) -> ArcCycle:
    c = ArcCycle(ArcSelectorConfig(lethal_memory_frames=frames, global_layer="none", rotate_in_place_rad=0.0),
                 LOCAL_LAYER_INFLATION, GLOBAL_LAYER_INFLATION, lockstep=False)
    c.set_goal((60.0, 15.5))
    return c


def _ahead(rock_x: float, cost: float) -> Grid2D:
    """The rover at (20.5, 15.5) facing +x; a lethal wall across the way at rock_x (or below lethal)."""
    g = Grid2D(np.full((30, 30), 1.0, np.float32), 1.0, 20.0, 0.5)
    data = g.data.copy()
    data[:, int(rock_x - 20.0)] = cost
    return g.with_data(data)


@pytest.mark.parametrize("frames,blocked", [(0, False), (3, True)])
def test_the_cycle_keeps_a_wall_seen_lethal_one_frame_before(frames, blocked):
    c = _cycle(frames)
    c.add_pose(1, (20.5, 15.5, 0.0))
    first = c.command(1, _ahead(24.5, LETHAL))
    assert first.log == "blocked" and first.v_m_s == 0.0  # every arc crosses the wall
    c.add_pose(2, (20.5, 15.5, 0.0))
    second = c.command(2, _ahead(24.5, 3.0))  # the next view, from the same place, misses it
    assert (second.log == "blocked") == blocked
    assert (second.v_m_s == 0.0) == blocked


def test_a_replay_from_the_start_clears_the_memory():
    c = _cycle(5)
    c.add_pose(1, (20.5, 15.5, 0.0))
    c.command(1, _ahead(24.5, LETHAL))
    c.add_pose(2, (20.5, 15.5, 0.0))
    c.command(2, _ahead(24.5, 3.0))
    assert len(c.memory) > 0
    c.command(1, _ahead(24.5, 3.0))  # frame 1 again: time went back
    assert len(c.memory) == 0
