# A pilot of krr_nerf_position (per-cluster KRR on the NeRF rays and the cell position together)
# on the tune set, under the perception profile (perception_params.yaml), small_rocks maps 1-2,
# seeds 0-9. It pairs with the perception spec's krr_nerf and krr_position runs of the same units.
# Tune set only, so it chooses, it does not report. The rule for going held out is in
# docs/planning.md ("The rays and the position together"), committed with this file.
name: nerf_position_pilot
description: >
  The perception profile with krr_nerf_position (krr_nerf's ray regressors with the cell centre
  appended), small_rocks maps 1-2, seeds 0-9.
out: docs/results/experiment_nerf_position_pilot
methods: [krr_nerf_position]
seeds: 10
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_params.yaml
timeout_s: 1800
record: none
workers: 2
