# Parameter overrides of the `lethal_rule_pilot` experiment (config/experiments/lethal_rule_pilot.yaml):
# the perception profile (perception_params.yaml) with the fused lethal rule that
# scripts/bench_lethal_rule.py chose on the tune sites: fused_step_ratio 0.5 instead of 0.3,
# which keeps medium_rocks' lethal-rock precision and recall >= 0.6 with fewer false lethal
# marks per frame (docs/planning.md "Sensor model", the lethal rule).
stereo_costmap:
  ros__parameters:
    # image-contrast cost term: up to 6 cost units at full grey-level contrast
    w_contrast: 6.0
    # contrast >= 0.15 together with a step >= 0.3 x the lethal step makes a cell lethal
    contrast_lethal: 0.15
    # the step that strong contrast makes lethal: 0.5 x the lethal step (the profile: 0.3)
    fused_step_ratio: 0.5
arc_selector:
  ros__parameters:
    # one command holds for one 2 s sensor period: cap the speed by the seen-clear distance
    sensor_period_s: 2.0
costmap_updater:
  ros__parameters:
    # stereo's lethal cells are costly, not walls, in the global map (the fused rule's
    # false positives walled the rover in: rejected_goal in 2 of 8 tune runs without it)
    max_observed_cost: 9.9
