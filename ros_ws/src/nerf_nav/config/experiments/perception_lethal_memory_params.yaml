# Parameter overrides of the lethal-memory pilot and held-out check (lethal_memory_pilot.yaml,
# lethal_memory_heldout.yaml): the perception profile (perception_params.yaml) with the arc
# selector's lethal memory on. In recorded held-out runs a rock that stopped the rover had been
# marked lethal by stereo at about 3 m one frame before, and the next frame, after a turn in place,
# saw its cell below lethal (docs/planning.md, "Lethal memory"). The three values are set once,
# before any run, not tuned: 5 frames (10 s at the 2 s sensor period), marks within 6 m (the near
# field where stereo's step is reliable), cleared by a view 1 m nearer (one cell).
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
    # stereo's near lethal cells stay lethal for the arcs for 5 frames
    lethal_memory_frames: 5
    lethal_memory_range_m: 6.0
    lethal_memory_clear_m: 1.0
costmap_updater:
  ros__parameters:
    # stereo's lethal cells are costly, not walls, in the global map
    max_observed_cost: 9.9
