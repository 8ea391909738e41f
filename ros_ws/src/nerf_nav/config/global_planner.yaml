# Global planner: replan policy (nerf_nav.planning.replanner.ReplannerConfig) and A* (nerf_nav.planning.astar.AStarConfig); defaults mirror the dataclasses.
global_planner:
  ros__parameters:
    # replan policy (nerf_nav.planning.replanner): at most this many replans per second of sim time [Hz]
    max_rate_hz: 1.0
    # keep the current path unless the new one is cheaper by this fraction [-]
    replace_margin: 0.05
    # end the run (REJECTED_GOAL) after this many consecutive replans prove no path; 0 = never [count]
    unreachable_after_replans: 3
    # the goal counts as reached within this distance: unreachable means no passable cell this close [m]
    goal_tolerance_m: 10.0
    # no progress: the rover stayed within progress_radius_m this long (sim time) -> the way ahead on the path is blocked and the planner replans around it; 0 = off [s]
    progress_timeout_s: 0.0
    # no progress means staying within this distance of the mark [m]
    progress_radius_m: 5.0
    # the blocked stretch of the path starts this far ahead of the rover, along the path [m]
    blocked_start_m: 4.0
    # length of the blocked stretch, along the path [m]
    blocked_length_m: 8.0
    # cells within this distance of the blocked stretch are lethal [m]
    blocked_radius_m: 3.0
    # no progress also makes the cells within this distance of the stall lethal for the planner when their cost is >= stall_lethal_cost; 0 = off [m]
    stall_lethal_radius_m: 0.0
    # near a stall, cells with at least this cost (stereo's capped lethal cells) are lethal [cost units]
    stall_lethal_cost: 9.9
    # no path: plan the frame again with the lethal cells within this distance of the rover (plus the footprint inflation radius) at clear_cost before the failure counts (clear-around-robot recovery); 0 = off [m]
    clear_radius_m: 0.0
    # cost of a lethal cell cleared around the rover; below A*'s lethal_cost [cost units]
    clear_cost: 9.9
    # neighbourhood: 4 (paper) or 8 [count]
    connectivity: 4
    # cost per metre of driving on a zero-cost cell [cost units per m]
    base_cost: 0.25
    # cells with cost >= this are impassable [cost units]
    lethal_cost: 10.0
    # cost of an unknown (NaN) cell [cost units]
    unknown_cost: 1.0
    # treat unknown (NaN) cells as impassable instead of unknown_cost [-]
    unknown_impassable: false
    # 'grid' (Manhattan for 4-, octile for 8-connectivity; tightest admissible) or 'euclidean' (paper)
    heuristic: grid
    # multiplier of the admissible heuristic [-]; <= 1 keeps A* optimal
    heuristic_scale: 1.0
    # the output path is thinned to waypoints about this far apart [m]
    waypoint_spacing_m: 2.0
    # search budget: give up (SearchBudgetError) after this many expansions; 0 = unlimited [count]
    max_expansions: 0
    # lethal cells grow by the footprint, then a cost halo keeps paths off hazards (planning/inflation.py):
    # the rover tracks the path with 15 m look-ahead arcs and cuts corners by a few metres
    inflation:
      radius_m: 1.2               # footprint 0.6 m + half a 1 m cell [m]
      decay_radius_m: 5.0         # [m]
      decay_cost: 3.0             # extra cost at radius_m, 0 at decay_radius_m [cost units]
      halo_slope_per_m: 1.5       # every cost casts a cone halo: neighbour cost - this * distance [cost units per m]
      halo_radius_m: 5.0          # [m]
