# The held-out check of hazard_isotonic_medium_pilot: only krr_nerf_hazard (isotonic) on the
# held-out generated_102_medium, map 0, seeds 0-9, under the same profile. It is read against
# rock_model_medium_base's krr_nerf and krr_position runs (the perception profile on the same
# map build and seeds; shared_model is read by krr_nerf_hazard only, so those runs are what
# this file's parameters give them). Report set only: nothing is chosen from it. The pilot's
# rule said this check would not run after a miss; the pilot missed it by one seed, and the
# check was run anyway as an exploratory measurement outside the rule (docs/planning.md): it
# cannot promote the variant, and this map has now been seen by it.
name: hazard_isotonic_medium_heldout
description: >
  krr_nerf_hazard (isotonic), perception profile, held-out generated_102_medium map 0,
  seeds 0-9; read against rock_model_medium_base.
out: docs/results/experiment_hazard_isotonic_medium_heldout
methods: [krr_nerf_hazard]
seeds: 10
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 102, rocks: medium}
params: ros_ws/src/nerf_nav/config/experiments/hazard_isotonic_params.yaml
timeout_s: 1800
record: none
workers: 2
