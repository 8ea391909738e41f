# Parameter overrides of the exploratory `field_price_window_map0` run (its control): the window
# floor (perception_field_evidence_params.yaml, each window's share read off its own observed
# cells) at the same break-even price as perception_field_price_params.yaml (9 at full share).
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
    # ... but their density prices the field around them: half-width 3 m (a 7 m window)
    field_evidence_radius_m: 3.0
    # the floor at full share [cost units]: the break-even field price, not the mean seen cost
    field_evidence_cost: 9.0
    # full floor at 10 % lethal marks among the window's observed cells
    field_evidence_share: 0.1
