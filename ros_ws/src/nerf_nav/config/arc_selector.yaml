# Arc selector (nerf_nav.planning.arcs.ArcSelectorConfig); defaults mirror the dataclass.
arc_selector:
  ros__parameters:
    # forward speed of every candidate arc [m/s] (paper: 3.5)
    v_m_s: 3.5
    # largest turn rate of the arc fan [rad/s] (paper: 0.3)
    omega_max_rad_s: 0.3
    # number of arcs, omega evenly spaced in [-omega_max, omega_max] [count]; odd keeps a straight arc
    n_arcs: 15
    # duration of each arc [s]
    arc_horizon_s: 5.0
    # sample step along an arc [s]
    dt_s: 0.1
    # weight of |omega| [cost per rad/s]
    w_steer: 1.0
    # weight of the cost integral along the arc [per cost unit * m]
    w_trav: 1.0
    # weight of the arc-end to local-goal distance [per m]
    w_goal: 1.0
    # a sample with cost >= this makes the arc inadmissible [cost units]
    lethal_cost: 10.0
    # unknown samples: 'reject' (too many -> inadmissible), 'allow' (cost 0), 'cost' (unknown_cost)
    unknown_policy: cost
    # cost of an unknown sample under 'cost'/'reject' [cost units] (~ rock-free sim terrain, 1.8)
    unknown_cost: 2.0
    # 'reject': an arc with more unknown samples than this fraction is inadmissible [fraction]
    max_unknown_fraction: 0.5
    # when no arc is admissible: 'turn' in place toward the goal, or 'stop'
    no_arc_action: turn
    # 'turn': within this goal bearing the rover turns toward the freer side instead of the goal [rad]
    turn_in_place_tol_rad: 0.1
    # after a blocked turn, frames on admissible arcs before the rotate-in-place shim may turn back toward the goal [count]
    recovery_drive_frames: 3
    # when no arc is admissible, first reverse straight back this far (Nav2 BackUp) before turning; 0: off [m]
    backup_distance_m: 0.0
    # reverse speed of the back-up recovery [m/s]
    backup_speed_m_s: 1.0
    # when no arc is admissible at v_m_s, try the fan at v_m_s * slow_arc_ratio^i, i = 1..this, before any recovery (shorter, tighter arcs); 0: off [count]
    slow_arc_tiers: 0
    # speed ratio between successive slow-arc tiers [fraction]
    slow_arc_ratio: 0.5
    # 'max': sample cost = max(local, global costmap) (Nav2 static layer); 'none': the local costmap alone (the paper)
    global_layer: max
    # halo of the global costmap's lethal cells for arc scoring (planning/inflation.py): no lethal growth,
    # an extra cost falling from decay_cost at the cell to 0 at decay_radius_m
    global_inflation:
      radius_m: 0.0               # [m]
      decay_radius_m: 3.0         # [m]
      decay_cost: 2.0             # [cost units]
      halo_slope_per_m: 1.5       # cone halo of every cost [cost units per m]
      halo_radius_m: 5.0          # [m]
    # local goal bearing beyond which the rover turns in place toward it instead of driving an arc [rad]; 0 disables
    rotate_in_place_rad: 1.2
    # peak cost on the chosen arc's first slow_distance_m above which v and omega are scaled down (same arc, slower); >= lethal_cost disables [cost units]
    slow_cost: 5.0
    # the part of the chosen arc whose peak cost regulates the speed [m]
    slow_distance_m: 10.0
    # speed scale as the peak cost reaches lethal_cost [fraction]
    min_speed_ratio: 0.3
    # time one command holds before the next sensor frame; caps v at the seen-clear distance per period (0: off) [s]
    # (the simulator's replan_period_s, 2.0, to turn it on; off by default, docs/planning.md)
    sensor_period_s: 0.0
    # distance kept short of the first unseen or costly sample [m]
    stop_margin_m: 2.0
    # an unknown local sample (beyond blind_zone_m) ends the seen-clear distance; False: only samples >= slow_cost do [-]
    unknown_ends_clear: true
    # arc length within which unknown local samples count as seen (the stereo near-field blind zone, covered by the previous frame) [m]
    blind_zone_m: 3.0
    # distance along the global path of the local goal [m]
    lookahead_m: 15.0
    # frames a lethal cell stereo saw within lethal_memory_range_m stays lethal for the arcs (planning/lethal_memory.py); 0: off [count]
    lethal_memory_frames: 0
    # only lethal cells this near the rover are remembered [m]
    lethal_memory_range_m: 6.0
    # a remembered cell seen below lethal from this much nearer than its nearest lethal view is forgotten at once [m]
    lethal_memory_clear_m: 1.0
    # the mission goal counts as reached within this distance [m] (paper: 10)
    goal_tolerance_m: 10.0
