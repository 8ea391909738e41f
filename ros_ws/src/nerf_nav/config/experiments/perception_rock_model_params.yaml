# Parameter overrides of the `rock_model_pilot` experiment (config/experiments/rock_model_pilot.yaml):
# the perception profile (perception_params.yaml) with the stereo costmap's rock classifier
# deciding lethal cells instead of the step and fused rules (its fitted weights are the
# stereo_costmap defaults; scripts/bench_rock_model.py, docs/planning.md "The rock classifier").
stereo_costmap:
  ros__parameters:
    # image-contrast cost term: up to 6 cost units at full grey-level contrast
    w_contrast: 6.0
    # the logistic rock score decides lethal (the fused rule, contrast_lethal, stays 0)
    rock_model: true
arc_selector:
  ros__parameters:
    # one command holds for one 2 s sensor period: cap the speed by the seen-clear distance
    sensor_period_s: 2.0
costmap_updater:
  ros__parameters:
    # stereo's lethal cells are costly, not walls, in the global map (the fused rule's
    # false positives walled the rover in: rejected_goal in 2 of 8 tune runs without it)
    max_observed_cost: 9.9
