# The held-out check of the arc selector's lethal memory: the same profile as its pilot
# (perception_lethal_memory_params.yaml), krr_nerf on generated_102_medium map 0, seeds 0-24, the
# units where a rock stopped krr_nerf most often under the perception profile. Pairs with
# perception_heldout's runs of the same units (same map build, 70a03869bfdeb5a3). Read, as fixed with
# this file before any run: the memory carries over if krr_nerf reaches the goal in significantly more
# units (McNemar exact p < 0.05) and no unit is newly stopped by a rock. It runs whatever the pilot's
# outcome; if the pilot missed its rule it is exploratory and chooses nothing.
name: lethal_memory_heldout
description: >
  The perception profile with the arc selector's lethal memory, krr_nerf, held-out
  generated_102_medium map 0, seeds 0-24.
out: docs/results/experiment_lethal_memory_heldout
methods: [krr_nerf]
seeds: 25
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 102, rocks: medium}
params: ros_ws/src/nerf_nav/config/experiments/perception_lethal_memory_params.yaml
timeout_s: 1800
record: none
workers: 2
