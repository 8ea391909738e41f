# A pilot of the arc selector's lethal memory (perception_lethal_memory_params.yaml: the perception
# profile with lethal_memory_frames 5), krr_nerf on small_rocks map 1, seeds 0-9: tune set only, so it
# chooses, it does not report. Its rocks are below the clearance, so every remembered mark there is a
# false wall: the pilot measures what the memory costs where it cannot help. Pairs with the perception
# spec's runs of the same units (same map build). Rule, fixed with this file before any run: krr_nerf
# reaches at least as many units as in the perception spec, and the 95 % interval of its mean
# true-cost difference is not wholly above 0.
name: lethal_memory_pilot
description: >
  The perception profile with the arc selector's lethal memory (5 frames, marks within 6 m),
  krr_nerf, small_rocks map 1, seeds 0-9.
out: docs/results/experiment_lethal_memory_pilot
methods: [krr_nerf]
seeds: 10
maps:
  seeds: [1]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_lethal_memory_params.yaml
timeout_s: 1800
record: none
workers: 2
