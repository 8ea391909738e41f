# Parameter overrides of the `blocked_wide_pilot` experiment (config/experiments/blocked_wide_pilot.yaml):
# the blocked pilot's values (perception_blocked_params.yaml) with a wider, longer block:
# 12 m of the path from 4 m ahead, grown by 6 m, so that the next plan does not take the
# gap beside the last one (docs/planning.md "No-progress recovery").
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
    # the blocked stretch: from 4 m to 16 m ahead along the path, cells within 6 m of it
    blocked_start_m: 4.0
    blocked_length_m: 12.0
    blocked_radius_m: 6.0
