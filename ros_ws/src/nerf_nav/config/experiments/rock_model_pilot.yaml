# A pilot of the stereo costmap's rock classifier (perception_rock_model_params.yaml: the
# perception profile with rock_model on instead of the fused rule), on the units of the
# no-progress and lethal-rule pilots: krr_nerf and krr_position, small_rocks maps 1-2,
# seeds 0-4. It pairs with the perception spec's runs of the same (site, map, seed) units;
# tune set only, so it chooses, it does not report.
name: rock_model_pilot
description: >
  The perception profile with the rock classifier deciding stereo's lethal cells,
  krr_nerf and krr_position, small_rocks maps 1-2, seeds 0-4.
out: docs/results/experiment_rock_model_pilot
methods: [krr_nerf, krr_position]
seeds: 5
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_rock_model_params.yaml
timeout_s: 1800
record: none
workers: 2
