# Parameter overrides of the `slow_arc_pilot` and `slow_arc_heldout` experiments: the
# perception profile (perception_params.yaml) plus the arc selector's slower arcs. When no
# arc of the fan is admissible at 3.5 m/s, the fan is tried at 1.75 m/s and then at
# 0.875 m/s (arcs 8.75 m and 4.4 m long instead of 17.5 m) before the rover turns in place
# (docs/planning.md "Arc selection"). The two values were set once, not swept.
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
    # no admissible arc at full speed: try the fan at half and at a quarter of it
    slow_arc_tiers: 2
    slow_arc_ratio: 0.5
costmap_updater:
  ros__parameters:
    # stereo's lethal cells are costly, not walls, in the global map
    max_observed_cost: 9.9
