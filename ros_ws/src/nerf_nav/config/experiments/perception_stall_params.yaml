# Parameter overrides of the `stall_pilot` experiment (config/experiments/stall_pilot.yaml):
# the blocked pilot's profile (perception_blocked_params.yaml: the perception profile plus
# the no-progress recovery) and its stall-lethal option: when the check fires, the cells
# within 20 m of where the rover stalled that the global map prices at the observed-cost cap
# (9.9: stereo saw them lethal) are lethal for the planner for the rest of the goal
# (docs/planning.md "No-progress recovery").
stereo_costmap:
  ros__parameters:
    # image-contrast cost term: up to 6 cost units at full grey-level contrast
    w_contrast: 6.0
    # contrast >= 0.15 together with a step >= 0.3 x the lethal step makes a cell lethal
    contrast_lethal: 0.15
arc_selector:
  ros__parameters:
    # one command holds for one 2 s sensor period: cap the speed by the seen-clear distance
    sensor_period_s: 2.0
costmap_updater:
  ros__parameters:
    # stereo's lethal cells are costly, not walls, in the global map
    max_observed_cost: 9.9
global_planner:
  ros__parameters:
    # no progress: within progress_radius_m for this long (sim time) blocks the way ahead [s]
    progress_timeout_s: 40.0
    progress_radius_m: 5.0
    # the blocked stretch: from 4 m to 12 m ahead along the path, cells within 3 m of it
    blocked_start_m: 4.0
    blocked_length_m: 8.0
    blocked_radius_m: 3.0
    # near a stall, the capped cells (>= 9.9) within 20 m are lethal for the planner
    stall_lethal_radius_m: 20.0
    stall_lethal_cost: 9.9
