# Parameter overrides of the `fusion_pilot` experiment (config/experiments/fusion_pilot.yaml):
# the perception profile (perception_params.yaml, the same values) plus the running mean of
# repeated views of a cell in the global map (observation_fusion: mean, planning/cell_fusion.py).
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
    # a cell holds the running mean of its non-lethal views (weight 1 / min(views, 4))
    observation_fusion: mean
