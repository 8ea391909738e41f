"""Arc geometry and arc selection."""
import dataclasses
import math

import numpy as np
import pytest

from nerf_nav.errors import ConfigError, InputError
from nerf_nav.planning.arcs import (ArcSelector, ArcSelectorConfig, arc_points, goal_reached,
                                    local_goal_from_path)
from nerf_nav.planning.grid import Grid2D


def _euler(v, omega, horizon, dt, x, y, yaw, sub=1000):
    h = dt / sub
    out = []
    for _ in range(int(round(horizon / dt))):
        for _ in range(sub):
            # midpoint (RK2) step of x' = v cos(yaw), y' = v sin(yaw), yaw' = omega
            ym = yaw + 0.5 * h * omega
            x += h * v * math.cos(ym)
            y += h * v * math.sin(ym)
            yaw += h * omega
        out.append((x, y))
    return np.array(out)


@pytest.mark.parametrize("omega", [-0.3, -0.05, 0.0, 1e-12, 0.2])
def test_arc_points_closed_form_matches_integration(omega):
    p = arc_points(3.5, omega, 5.0, 0.1, 1.0, -2.0, 0.4)
    ref = _euler(3.5, omega, 5.0, 0.1, 1.0, -2.0, 0.4, sub=50)
    assert p.shape == (50, 2)
    assert np.max(np.abs(p - ref)) < 1e-6


def test_arc_points_batched_matches_scalar():
    om = np.linspace(-0.3, 0.3, 7)
    batch = arc_points(2.0, om, 3.0, 0.5, 0.0, 0.0, 1.0)
    for k, o in enumerate(om):
        assert np.allclose(batch[k], arc_points(2.0, float(o), 3.0, 0.5, 0.0, 0.0, 1.0))


def _local_map(pose, cost=0.1):
    """A 40 x 40 m map-frame local grid around the pose with uniform cost."""
    return Grid2D(np.full((40, 40), cost, np.float32), 1.0, pose[0] - 20.0, pose[1] - 20.0, 0.0)


def test_arc_selector_goes_straight_to_a_goal_ahead():
    sel = ArcSelector()
    ch = sel.select(_local_map((0, 0)), (0.0, 0.0, 0.0), (17.5, 0.0))
    assert ch.index == 7 and ch.omega_rad_s == pytest.approx(0.0) and ch.v_m_s == 3.5 and ch.reason == ""


def test_arc_selector_turns_toward_off_axis_goal():
    sel = ArcSelector()
    ch = sel.select(_local_map((0, 0)), (0.0, 0.0, 0.0), (10.0, 10.0))
    assert ch.omega_rad_s > 0.1  # left turn (counter-clockwise) toward +y
    ch = sel.select(_local_map((0, 0)), (0.0, 0.0, 0.0), (10.0, -10.0))
    assert ch.omega_rad_s < -0.1


def test_arc_selector_avoids_lethal_cell_ahead():
    cfg = ArcSelectorConfig()
    m = _local_map((0, 0))
    d = m.data.copy()
    # lethal block x in [6, 9) m ahead, y in [-1, 1) m (rows 19..20 = y -1..1, cols 26..28 = x 6..9)
    d[19:21, 26:29] = cfg.lethal_cost
    m = m.with_data(d)
    ch = ArcSelector(cfg).select(m, (0.0, 0.0, 0.0), (17.5, 0.0))
    straight = cfg.n_arcs // 2
    assert not ch.admissible[straight]
    assert ch.index != straight and ch.v_m_s > 0
    chosen = ch.arcs_xy[ch.index]
    assert np.all(m.sample(chosen) < cfg.lethal_cost)


def test_arc_selector_none_admissible_turns_in_place():
    cfg = ArcSelectorConfig(rotate_in_place_rad=0.0)
    m = _local_map((0, 0), cost=cfg.lethal_cost)
    ch = ArcSelector(cfg).select(m, (0.0, 0.0, 0.0), (0.0, 10.0))
    assert ch.index == -1 and ch.v_m_s == 0.0 and ch.mode == "blocked"
    assert ch.omega_rad_s == pytest.approx(cfg.omega_max_rad_s)
    assert "no admissible arc" in ch.reason and "turning" in ch.reason
    stop = ArcSelector(ArcSelectorConfig(no_arc_action="stop", rotate_in_place_rad=0.0)).select(
        m, (0.0, 0.0, 0.0), (0.0, 10.0))
    assert stop.omega_rad_s == 0.0 and "stopping" in stop.reason


def test_arc_selector_rotates_in_place_toward_a_goal_behind():
    cfg = ArcSelectorConfig()  # rotate_in_place_rad 1.2
    m = _local_map((0, 0))
    behind_right = ArcSelector(cfg).select(m, (0.0, 0.0, 0.0), (-10.0, -5.0))
    assert behind_right.mode == "rotate" and behind_right.v_m_s == 0.0
    assert behind_right.omega_rad_s == pytest.approx(-cfg.omega_max_rad_s)  # clockwise: the short way round
    ahead_left = ArcSelector(cfg).select(m, (0.0, 0.0, 0.0), (10.0, 10.0))  # bearing 0.79 rad < 1.2: drive an arc
    assert ahead_left.mode == "arc" and ahead_left.v_m_s > 0 and ahead_left.omega_rad_s > 0
    off = ArcSelector(ArcSelectorConfig(rotate_in_place_rad=0.0)).select(m, (0.0, 0.0, 0.0), (-10.0, -5.0))
    assert off.mode == "arc" and off.v_m_s > 0


def test_arc_selector_global_layer_steers_around_hazards_the_stereo_map_missed():
    cfg = ArcSelectorConfig()
    local = _local_map((0, 0))  # stereo sees nothing ahead
    big = Grid2D(np.full((100, 100), 0.05, np.float32), 1.0, -50.0, -50.0, 0.0)
    d = big.data.copy()
    d[48:52, 56:59] = 6.0  # KRR-spread high cost 6..9 m ahead, y in [-2, 2)
    d[49:51, 62:64] = cfg.lethal_cost  # and a lethal rock 12..14 m ahead
    glob = big.with_data(d)
    straight = cfg.n_arcs // 2
    alone = ArcSelector(cfg).select(local, (0.0, 0.0, 0.0), (17.5, 0.0))
    assert alone.index == straight  # the local map alone drives straight in
    fused = ArcSelector(cfg).select(local, (0.0, 0.0, 0.0), (17.5, 0.0), glob)
    assert not fused.admissible[straight] and fused.index != straight and fused.v_m_s > 0
    assert np.all(glob.sample(fused.arcs_xy[fused.index]) < cfg.lethal_cost)
    assert fused.trav_costs[fused.index] < fused.trav_costs[straight]  # the global cost counted
    # 'none' ignores the global map (the paper's arc selector)
    off = ArcSelector(ArcSelectorConfig(global_layer="none")).select(local, (0.0, 0.0, 0.0), (17.5, 0.0), glob)
    assert off.index == straight
    # a never-updated near-zero prior (the 'none' baseline) changes nothing
    prior = big.with_data(np.full((100, 100), 0.05, np.float32))
    base = ArcSelector(cfg).select(local, (0.0, 0.0, 0.0), (17.5, 0.0), prior)
    assert base.index == straight and np.allclose(base.scores, alone.scores)
    with pytest.raises(ConfigError):
        ArcSelectorConfig(global_layer="min")


def test_arc_selector_unknown_policies():
    m = _local_map((0, 0))
    d = m.data.copy()
    d[:, 21:] = np.nan  # everything ahead unknown
    m = m.with_data(d)
    rej = ArcSelector(ArcSelectorConfig(unknown_policy="reject")).select(m, (0.5, 0.5, 0.0), (17.5, 0.0))
    assert rej.index == -1
    allow = ArcSelector(ArcSelectorConfig(unknown_policy="allow")).select(m, (0.5, 0.5, 0.0), (17.5, 0.0))
    assert allow.index >= 0 and np.all(allow.trav_costs < 0.2)
    cost = ArcSelector(ArcSelectorConfig(unknown_policy="cost", unknown_cost=2.0)).select(m, (0.5, 0.5, 0.0), (17.5, 0.0))
    assert cost.index >= 0 and cost.trav_costs[7] > 2.0 * 3.5 * 0.1 * 40


def test_arc_selector_score_formula():
    cfg = ArcSelectorConfig(n_arcs=3, w_steer=2.0, w_trav=0.5, w_goal=1.5)
    ch = ArcSelector(cfg).select(_local_map((0, 0), cost=0.2), (0.0, 0.0, 0.0), (5.0, 5.0))
    # trav = sum of 50 samples of 0.2 * v dt = 50 * 0.2 * 0.35 = 3.5
    assert ch.trav_costs == pytest.approx([3.5, 3.5, 3.5])
    end = ch.arcs_xy[:, -1]
    expect = 2.0 * np.abs(ch.omegas_rad_s) + 0.5 * 3.5 + 1.5 * np.hypot(end[:, 0] - 5, end[:, 1] - 5)
    assert ch.scores == pytest.approx(expect)


def test_local_goal_from_path_lookahead_and_final():
    path = np.stack([np.linspace(0, 100, 101), np.zeros(101)], 1)
    assert local_goal_from_path(path, (10.2, 1.0, 0.0), 15.0, (100.0, 0.0)) == pytest.approx((25.0, 0.0))
    assert local_goal_from_path(path, (90.0, 0.0, 0.0), 15.0, (100.0, 0.0)) == (100.0, 0.0)
    assert local_goal_from_path(np.zeros((0, 2)), (0.0, 0.0, 0.0), 15.0, (50.0, 0.0)) == (50.0, 0.0)


def test_goal_reached_tolerance():
    assert goal_reached((0.0, 0.0, 1.0), (6.0, 8.0), 10.0)
    assert not goal_reached((0.0, 0.0, 1.0), (6.0, 8.1), 10.0)


def test_arc_selector_bad_input_and_config():
    with pytest.raises(InputError):
        ArcSelector().select(_local_map((0, 0)), (np.nan, 0.0, 0.0), (1.0, 0.0))
    with pytest.raises(ConfigError, match="unknown_policy"):
        ArcSelectorConfig(unknown_policy="maybe")
    with pytest.raises(ConfigError, match="v_m_s"):
        ArcSelectorConfig(v_m_s=0.0)


def test_arc_selector_blocked_keeps_turning_one_way_until_an_arc_is_free():
    cfg = ArcSelectorConfig()
    sel = ArcSelector(cfg)
    wall = _local_map((0, 0), cost=cfg.lethal_cost)
    # the goal bearing flips sign between frames (the rover overshoots it while turning)
    first = sel.select(wall, (0.0, 0.0, 0.0), (10.0, 3.0))
    second = sel.select(wall, (0.0, 0.0, 0.0), (10.0, -3.0))
    assert first.mode == second.mode == "blocked"
    assert first.omega_rad_s == second.omega_rad_s == pytest.approx(cfg.omega_max_rad_s)  # still left
    # free again: it drives, and for recovery_drive_frames frames does not rotate back toward a goal behind
    free = _local_map((0, 0))
    drives = [sel.select(free, (0.0, 0.0, 0.0), (-10.0, -5.0)) for _ in range(cfg.recovery_drive_frames)]
    assert all(d.mode == "arc" and d.v_m_s > 0 for d in drives)
    assert sel.select(free, (0.0, 0.0, 0.0), (-10.0, -5.0)).mode == "rotate"
    sel.reset()
    again = sel.select(wall, (0.0, 0.0, 0.0), (10.0, -3.0))
    assert again.omega_rad_s == pytest.approx(-cfg.omega_max_rad_s)  # a fresh choice: toward the goal


def test_arc_selector_slows_on_the_same_arc_near_high_cost():
    cfg = ArcSelectorConfig()
    free = ArcSelector(cfg).select(_local_map((0, 0), cost=1.0), (0.0, 0.0, 0.0), (17.5, 0.0))
    assert free.speed_scale == 1.0 and free.v_m_s == cfg.v_m_s and free.reason == ""
    for peak, expect in ((7.5, 1.0 - (1.0 - cfg.min_speed_ratio) * 0.5), (4.0, 1.0)):
        local = _local_map((0, 0), cost=1.0)
        d = local.data.copy()
        d[:, 27] = peak  # a band of cost `peak` 7-8 m ahead, across every arc
        ch = ArcSelector(cfg).select(local.with_data(d), (0.0, 0.0, 0.0), (17.5, 0.0))
        assert ch.mode == "arc" and ch.speed_scale == pytest.approx(expect)
        assert ch.v_m_s == pytest.approx(expect * cfg.v_m_s)
        # omega scales with v: the rover drives the scored arc's curvature, only slower
        assert ch.omega_rad_s == pytest.approx(expect * ch.omegas_rad_s[ch.index])
    beyond = _local_map((0, 0), cost=1.0)
    d = beyond.data.copy()
    d[:, 33] = 9.0  # 13 m ahead: past slow_distance_m
    assert ArcSelector(cfg).select(beyond.with_data(d), (0.0, 0.0, 0.0), (17.5, 0.0)).speed_scale == 1.0
    with pytest.raises(ConfigError, match="min_speed_ratio"):
        ArcSelectorConfig(min_speed_ratio=0.0)


def test_arc_selector_never_drives_further_per_frame_than_it_has_seen_clear():
    cfg = ArcSelectorConfig(sensor_period_s=2.0)
    local = _local_map((0, 0), cost=1.0)
    d = local.data.copy()
    d[:, 26:] = np.nan  # seen only up to 6 m ahead
    d[:, 20:22] = np.nan  # the blind zone right in front: seen by the previous frame
    ch = ArcSelector(cfg).select(local.with_data(d), (0.0, 0.0, 0.0), (17.5, 0.0))
    v_expect = (6.0 - cfg.stop_margin_m) / cfg.sensor_period_s  # d_clear ~ 6 m
    assert ch.mode == "arc" and ch.v_m_s == pytest.approx(v_expect, abs=0.2) and "seen clear" in ch.reason
    assert ch.v_m_s * cfg.sensor_period_s <= 6.0 - cfg.stop_margin_m + 1e-6
    off = ArcSelector(ArcSelectorConfig(sensor_period_s=0.0)).select(local.with_data(d), (0.0, 0.0, 0.0), (17.5, 0.0))
    assert off.v_m_s == cfg.v_m_s
    # never below min_speed_ratio: a rover that sees nothing still creeps (it stops only for lethal cells)
    d[:, 23:] = np.nan
    slow = ArcSelector(cfg).select(local.with_data(d), (0.0, 0.0, 0.0), (17.5, 0.0))
    assert slow.v_m_s == pytest.approx(cfg.min_speed_ratio * cfg.v_m_s)
    assert ArcSelectorConfig().sensor_period_s == 0.0  # off by default (docs/planning.md)


def test_arc_selector_backs_up_straight_before_it_turns_when_blocked():
    cfg = ArcSelectorConfig(backup_distance_m=3.0, backup_speed_m_s=1.0, sensor_period_s=2.0, rotate_in_place_rad=0.0)
    sel = ArcSelector(cfg)
    wall = _local_map((0, 0), cost=cfg.lethal_cost)
    poses = [(0.0, 0.0), (-2.0, 0.0), (-3.0, 0.0)]  # where each command left the rover
    modes = [sel.select(wall, (px, py, 0.0), (10.0, 0.0)) for px, py in poses]
    assert [m.mode for m in modes] == ["backup", "backup", "blocked"]
    assert modes[0].v_m_s == pytest.approx(-1.0) and modes[0].omega_rad_s == 0.0
    assert modes[1].v_m_s == pytest.approx(-0.5)  # 1 m left, one 2 s sensor period: no further than that
    assert "backing up" in modes[0].reason
    assert modes[2].v_m_s == 0.0 and modes[2].omega_rad_s != 0.0  # distance reached: the spin takes over
    # once per episode: still blocked, it keeps turning; an admissible arc ends the episode
    assert sel.select(wall, (-3.0, 0.0, 0.0), (10.0, 0.0)).mode == "blocked"
    assert sel.select(_local_map((0, 0)), (-3.0, 0.0, 0.0), (10.0, 0.0)).mode == "arc"
    assert sel.select(wall, (-3.0, 0.0, 0.0), (10.0, 0.0)).mode == "backup"
    # off by default: the spin only
    assert ArcSelector(ArcSelectorConfig(rotate_in_place_rad=0.0)).select(wall, (0.0, 0.0, 0.0), (10.0, 0.0)).mode \
        == "blocked"


def test_arc_selector_back_up_ends_when_the_rover_does_not_move_or_the_global_map_is_lethal_behind():
    cfg = ArcSelectorConfig(backup_distance_m=3.0, rotate_in_place_rad=0.0)
    wall = _local_map((0, 0), cost=cfg.lethal_cost)
    sel = ArcSelector(cfg)
    assert sel.select(wall, (0.0, 0.0, 0.0), (10.0, 0.0)).mode == "backup"
    assert sel.select(wall, (-0.01, 0.0, 0.0), (10.0, 0.0)).mode == "blocked"  # did not move back: stuck
    globe = Grid2D(np.ones((40, 40), np.float32), 1.0, -20.0, -20.0, 0.0)
    d = globe.data.copy()
    d[20, 17] = cfg.lethal_cost  # the cell 2-3 m behind the rover
    behind = ArcSelector(cfg).select(wall, (0.0, 0.0, 0.0), (10.0, 0.0), globe.with_data(d))
    assert behind.mode == "blocked"
    ahead_only = globe.data.copy()
    ahead_only[20, 23] = cfg.lethal_cost
    assert ArcSelector(cfg).select(wall, (0.0, 0.0, 0.0), (10.0, 0.0), globe.with_data(ahead_only)).mode == "backup"
    with pytest.raises(ConfigError, match="backup_distance_m"):
        ArcSelectorConfig(backup_distance_m=-1.0)
    with pytest.raises(ConfigError, match="backup_speed_m_s"):
        ArcSelectorConfig(backup_speed_m_s=0.0)


def _marks_ahead(x_m: float, pose=(0.0, 0.0)):
    """A local map with a lethal wall across the whole fan x_m ahead (one cell thick, y -20..20)."""
    m = _local_map(pose)
    d = m.data.copy()
    d[:, int(x_m + 20.0)] = ArcSelectorConfig().lethal_cost
    return m.with_data(d)


def test_arc_selector_slow_tiers_drive_the_clear_first_metres_of_a_blocked_fan():
    wall = _marks_ahead(10.0)  # every 17.5 m arc meets it; the 8.75 m arcs of half speed do not
    off = ArcSelector(ArcSelectorConfig(rotate_in_place_rad=0.0)).select(wall, (0.0, 0.0, 0.0), (30.0, 0.0))
    assert off.mode == "blocked" and off.v_m_s == 0.0
    cfg = ArcSelectorConfig(rotate_in_place_rad=0.0, slow_arc_tiers=2, slow_arc_ratio=0.5)
    ch = ArcSelector(cfg).select(wall, (0.0, 0.0, 0.0), (30.0, 0.0))
    assert ch.mode == "slow" and ch.v_m_s == pytest.approx(1.75) and ch.index == cfg.n_arcs // 2
    assert ch.speed_scale == pytest.approx(0.5) and "1.75 m/s arc" in ch.reason
    reach = np.hypot(*(ch.arcs_xy[:, -1, :] - 0.0).T)  # the tier's arcs, as scored: 8.75 m long
    assert reach.max() == pytest.approx(8.75, abs=0.05)
    assert np.all(wall.sample(ch.arcs_xy[ch.index]) < cfg.lethal_cost)
    # nearer marks: the half-speed fan (tightest arc reaching 5.8 m ahead) is blocked too, the quarter-speed one not
    near = ArcSelector(cfg).select(_marks_ahead(5.0), (0.0, 0.0, 0.0), (30.0, 0.0))
    assert near.mode == "slow" and near.v_m_s == pytest.approx(0.875)
    # one tier only: blocked there, and the recovery reports the full-speed fan
    one = ArcSelector(dataclasses.replace(cfg, slow_arc_tiers=1)).select(_marks_ahead(5.0), (0.0, 0.0, 0.0),
                                                                         (30.0, 0.0))
    assert one.mode == "blocked" and one.v_m_s == 0.0 and "no admissible arc (15/15 lethal" in one.reason


def test_arc_selector_slow_tiers_change_nothing_when_the_full_speed_fan_is_free():
    m = _local_map((0, 0))
    d = m.data.copy()
    d[19:21, 26:29] = ArcSelectorConfig().lethal_cost  # blocks the straight arc only
    m = m.with_data(d)
    base = ArcSelector(ArcSelectorConfig()).select(m, (0.0, 0.0, 0.0), (17.5, 0.0))
    tiers = ArcSelector(ArcSelectorConfig(slow_arc_tiers=2)).select(m, (0.0, 0.0, 0.0), (17.5, 0.0))
    assert (tiers.index, tiers.v_m_s, tiers.omega_rad_s, tiers.reason, tiers.mode) == (
        base.index, base.v_m_s, base.omega_rad_s, base.reason, "arc")
    np.testing.assert_array_equal(tiers.scores, base.scores)


def test_arc_selector_slow_tier_keeps_the_seen_clear_cap_and_rejects_bad_tiers():
    cfg = ArcSelectorConfig(rotate_in_place_rad=0.0, slow_arc_tiers=1, sensor_period_s=2.0, stop_margin_m=2.0)
    m = _marks_ahead(10.0)
    d = m.data.copy()
    d[:, 20 + 6] = 6.0  # costly (>= slow_cost 5) 6 m ahead: seen clear ~5.9 m, so at most ~1.95 m/s: tier speed holds
    ch = ArcSelector(cfg).select(m.with_data(d), (0.0, 0.0, 0.0), (30.0, 0.0))
    assert ch.mode == "slow" and ch.v_m_s <= 1.75 + 1e-9
    d[:, 20 + 3] = 6.0  # costly 3 m ahead: the cap's floor, min_speed_ratio * v_m_s = 1.05 m/s
    ch = ArcSelector(cfg).select(m.with_data(d), (0.0, 0.0, 0.0), (30.0, 0.0))
    assert ch.v_m_s == pytest.approx(1.05) and "seen clear" in ch.reason
    for bad in ({"slow_arc_tiers": -1}, {"slow_arc_tiers": 1.5}, {"slow_arc_ratio": 1.0}, {"slow_arc_ratio": 0.0}):
        with pytest.raises(ConfigError):
            ArcSelectorConfig(**bad)
