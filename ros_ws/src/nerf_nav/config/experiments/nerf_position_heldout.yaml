# A held-out run of krr_nerf_position, outside its rule: the tune-set pilot (nerf_position_pilot)
# missed the rule in docs/planning.md ("The rays and the position together"), so this is not the
# rule's held-out check but an exploratory run, started after the pilot's results were read, to
# learn whether the position part is what let krr_position reach the goal on the two held-out map
# builds where krr_nerf was stopped or boxed in (perception_heldout: generated_102_medium map 0 and
# generated_101_small map 0). The perception profile, seeds 0-9; it pairs with perception_heldout's
# krr_nerf and krr_position runs of the same units. It chooses nothing.
name: nerf_position_heldout
description: >
  The perception profile with krr_nerf_position, held-out generated_102_medium and
  generated_101_small map 0, seeds 0-9.
out: docs/results/experiment_nerf_position_heldout
methods: [krr_nerf_position]
seeds: 10
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 102, rocks: medium}
    - {generate: 101, rocks: small}
params: ros_ws/src/nerf_nav/config/experiments/perception_params.yaml
timeout_s: 1800
record: none
workers: 2
