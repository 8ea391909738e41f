# Parameter overrides of the exploratory `cluster_support_map0` run (config/experiments/cluster_support_map0.yaml):
# the perception profile (perception_params.yaml) with a cluster predicted only once at least 200 of
# its cells have been observed (min_samples_to_fit: 5 in the shipped defaults and the profile).
# On generated_102_medium map 0 the price of the field's purest cluster fell in one update while the rover was still about 100 m
# away (docs/planning.md, "Where the held-out medium runs stop": the largest fall of the field's
# median). If that fall came from a few of that cluster's cells seen far from the field, a cluster
# that keeps its wary prior until more of it is seen keeps the field's interior costly. 200 is about
# three frames' worth of cells (a frame holds about 70 known cells between 4 and 15 m:
# docs/results/perception.json); set once from that, not tuned.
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
    # stereo's lethal cells are costly, not walls, in the global map (the fused rule's
    # false positives walled the rover in: rejected_goal in 2 of 8 tune runs without it)
    max_observed_cost: 9.9
    # a cluster keeps the calibrated prior until this many of its cells are observed [count]
    min_samples_to_fit: 200
