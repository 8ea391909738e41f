# Exploratory, outside any pilot's rule: is the early fall of the field cluster's price, fitted on a
# few of that cluster's cells far from the field, what sends krr_nerf into the held-out medium field?
# The perception profile with min_samples_to_fit 200 (perception_cluster_support_params.yaml),
# krr_nerf and its position-only control krr_position (the same NeRF clusters, no NeRF regressors)
# on generated_102_medium map 0, seeds 0-9. It pairs unit by unit with perception_heldout. Written
# before any of its runs; it chooses nothing.
name: cluster_support_map0
description: >
  The perception profile with a cluster predicted only once 200 of its cells are observed,
  krr_nerf and krr_position, held-out generated_102_medium map 0, seeds 0-9.
out: docs/results/experiment_cluster_support_map0
methods: [krr_nerf, krr_position]
seeds: 10
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 102, rocks: medium}
params: ros_ws/src/nerf_nav/config/experiments/perception_cluster_support_params.yaml
timeout_s: 1800
record: none
workers: 2
