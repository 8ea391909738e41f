# Parameter overrides for runs on the tiny test sites (scripts/launch.py --params).
# The tiny site compresses the paper's approach to the rock field from ~140 m to
# 27 m. At the paper-like 2 s cycle the rover would see the field in only ~4 cycles
# before reaching it (the paper: ~8 cycles of 17.5 m); a 1 s cycle keeps ~8.
sim_node:
  ros__parameters:
    replan_period_s: 1.0
# The whole approach is 27 m: the stereo range must cover it (the full sites use 10 m,
# where the 320x240 rig's noise starts to hide rock fields; docs/planning.md).
stereo_costmap:
  ros__parameters:
    max_depth_m: 25.0
# The tiny preset's NeRF (45 s of training at 160x120) resolves no rock relief in its
# depth, so its clusters follow colour texture (the full maps' defaults follow height
# roughness; docs/planning.md, clusters).
costmap_updater:
  ros__parameters:
    clusters:
      n_clusters: 3
      w_albedo: 0.3
      w_texture: 1.0
      w_slope: 0.5
      w_rough: 0.3
