# The baseline of rock_model_medium on the same rebuilt map: the perception profile
# (perception_params.yaml, the fused rule, no rock classifier) on generated_102_medium
# map 0, seeds 0-9. The map rebuilt on this host does not have the hash of the map the
# perception spec's runs used, so rock_model_medium is paired with these runs instead.
name: rock_model_medium_base
description: >
  The perception profile on the held-out generated_102_medium (the rebuilt map 0),
  krr_nerf and krr_position, seeds 0-9: the pairing baseline of rock_model_medium.
out: docs/results/experiment_rock_model_medium_base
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
params: ros_ws/src/nerf_nav/config/experiments/perception_params.yaml
timeout_s: 1800
record: none
workers: 2
