# The held-out check of the rock-model pilot (run only because the pilot met its rule,
# docs/planning.md "The rock classifier"): the same profile and units on the held-out
# small-rock site generated_101_small, maps 1-2, seeds 0-4, paired with the perception
# spec's runs. Report set only: nothing is chosen from it.
name: rock_model_heldout
description: >
  The rock-model pilot's profile on the held-out generated_101_small, krr_nerf and
  krr_position, maps 1-2, seeds 0-4.
out: docs/results/experiment_rock_model_heldout
methods: [krr_nerf, krr_position]
seeds: 5
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 101, rocks: small}
params: ros_ws/src/nerf_nav/config/experiments/perception_rock_model_params.yaml
timeout_s: 1800
record: none
workers: 2
