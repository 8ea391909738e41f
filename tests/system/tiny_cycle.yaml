# Parameter overrides for runs on the tiny test sites (scripts/launch.py --params).
# The tiny site compresses the paper's approach to the rock field from ~140 m to
# 27 m. At the paper-like 2 s cycle the rover would see the field in only ~4 cycles
# before reaching it (the paper: ~8 cycles of 17.5 m); a 1 s cycle keeps ~8.
sim_node:
  ros__parameters:
    replan_period_s: 1.0
