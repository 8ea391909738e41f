# The arc selector's slower arcs (perception_slow_arc_params.yaml) on a held-out medium-rock
# site, where a crossing of the field is a stop, not a costly pass: krr_nerf and krr_position
# on generated_102_medium map 0, seeds 0-9, paired with the perception_heldout spec's runs of
# the same units. No parameter was chosen on this site.
name: slow_arc_medium_heldout
description: >
  The perception profile with slow_arc_tiers 2, krr_nerf and krr_position, held-out
  generated_102_medium map 0, seeds 0-9.
out: docs/results/experiment_slow_arc_medium_heldout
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
params: ros_ws/src/nerf_nav/config/experiments/perception_slow_arc_params.yaml
timeout_s: 1800
record: none
workers: 2
