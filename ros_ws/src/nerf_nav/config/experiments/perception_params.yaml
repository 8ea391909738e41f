# Parameter overrides of the `perception` experiment (config/experiments/perception.yaml):
# the options that let the rover see a rock field at range and not drive into what it has
# not seen (docs/planning.md, "Seeing a hazard at range"). Off in the shipped defaults;
# this spec measures them against the same methods and seeds.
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
