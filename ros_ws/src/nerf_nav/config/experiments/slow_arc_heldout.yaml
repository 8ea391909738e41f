# The held-out check of the arc selector's slower arcs (perception_slow_arc_params.yaml),
# run only if the tune-set pilot (slow_arc_pilot.yaml) met the rule docs/planning.md states
# for it. krr_nerf and krr_position on the held-out generated small-rock site, map 0 (the
# full spec's build, on which krr_nerf with the perception profile was boxed in inside the
# field), seeds 0-9; it pairs with the perception_heldout spec's runs of the same units.
# No parameter was chosen on this site.
name: slow_arc_heldout
description: >
  The perception profile with slow_arc_tiers 2, krr_nerf and krr_position, held-out
  generated_101_small map 0, seeds 0-9.
out: docs/results/experiment_slow_arc_heldout
methods: [krr_nerf, krr_position]
seeds: 10
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 101, rocks: small}
params: ros_ws/src/nerf_nav/config/experiments/perception_slow_arc_params.yaml
timeout_s: 1800
record: none
workers: 2
