# Parameter overrides of the `pooled_contrast_pilot` experiment
# (config/experiments/pooled_contrast_pilot.yaml): the perception profile
# (perception_params.yaml, the same values) plus the contrast cost term pooled over
# 3 x 3 cells (contrast_window_cells, docs/planning.md "Sensor model").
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
costmap_updater:
  ros__parameters:
    # stereo's lethal cells are costly, not walls, in the global map
    max_observed_cost: 9.9
