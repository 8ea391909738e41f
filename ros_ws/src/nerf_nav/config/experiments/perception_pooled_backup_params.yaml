# Parameter overrides of the `pooled_backup_pilot` experiment
# (config/experiments/pooled_backup_pilot.yaml): the pooled-contrast pilot's values
# (perception_pooled_params.yaml) plus the arc selector's back-up recovery: a blocked
# rover first reverses 4 m straight back along its track before it turns in place
# (backup_distance_m, docs/planning.md "Back-up recovery").
stereo_costmap:
  ros__parameters:
    # image-contrast cost term: up to 6 cost units at full grey-level contrast
    w_contrast: 6.0
    # contrast >= 0.15 together with a step >= 0.3 x the lethal step makes a cell lethal
    contrast_lethal: 0.15
    # the contrast term uses the mean contrast of the known cells in a 3 x 3 window
    contrast_window_cells: 3
arc_selector:
  ros__parameters:
    # one command holds for one 2 s sensor period: cap the speed by the seen-clear distance
    sensor_period_s: 2.0
    # no admissible arc: reverse 4 m straight back before turning in place
    backup_distance_m: 4.0
costmap_updater:
  ros__parameters:
    # stereo's lethal cells are costly, not walls, in the global map
    max_observed_cost: 9.9
