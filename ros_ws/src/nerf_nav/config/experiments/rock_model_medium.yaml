# The rock classifier on a held-out medium-rock site, where stuck runs are common
# (docs/planning.md "The rock classifier"): the rock-model profile on
# generated_102_medium, map 0 (one map build fits a sitting; map 0 is the perception
# spec's first), seeds 0-9, paired with rock_model_medium_base (the perception profile on
# the same rebuilt map). Report set only: nothing is chosen from it. Its rule was
# committed before it ran.
name: rock_model_medium
description: >
  The rock-model pilot's profile on the held-out generated_102_medium, krr_nerf and
  krr_position, map 0, seeds 0-9.
out: docs/results/experiment_rock_model_medium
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
params: ros_ws/src/nerf_nav/config/experiments/perception_rock_model_params.yaml
timeout_s: 1800
record: none
workers: 2
