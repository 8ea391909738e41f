# The held-out check of the field-evidence floor (perception_field_evidence_params.yaml), run
# only if the tune-set pilot (field_evidence_pilot.yaml) met the rule docs/planning.md states
# for it. krr_nerf and krr_position on the held-out generated small-rock site, maps 1-2,
# seeds 0-9; it pairs with the perception spec's runs of the same (site, map, seed) units.
# No parameter was chosen on this site.
name: field_evidence_heldout
description: >
  The perception profile with the field-evidence floor (3 m, cost 6, share 0.1),
  krr_nerf and krr_position, held-out generated_101_small maps 1-2, seeds 0-9.
out: docs/results/experiment_field_evidence_heldout
methods: [krr_nerf, krr_position]
seeds: 10
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 101, rocks: small}
params: ros_ws/src/nerf_nav/config/experiments/perception_field_evidence_params.yaml
timeout_s: 1800
record: none
workers: 2
