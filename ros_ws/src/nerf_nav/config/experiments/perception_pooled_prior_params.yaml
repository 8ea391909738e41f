# Parameter overrides of the `pooled_prior_pilot` experiment
# (config/experiments/pooled_prior_pilot.yaml): the pooled-contrast pilot's values
# (perception_pooled_params.yaml) with the unseen-ground price restored. Pooling lowers
# the upper tail of the observed open-ground cost (docs/planning.md, "Why the pooled rover
# drove into the field"), so the calibrated prior of unseen terrain fell with it; the
# unpooled 0.95-quantile lies between the pooled 0.95- and 0.975-quantiles.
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
    # unseen terrain priced at the 0.975-quantile of the observed costs (pooled: at least the unpooled 0.95)
    prior_calibration_quantile: 0.975
