# A pilot of the global map's field-evidence floor (perception_field_evidence_params.yaml):
# stereo's capped lethal marks stay costly single cells, and their density raises the whole
# window around them, so the planner sees a field as one expensive patch instead of 9.9-cost
# cells with cheap gaps between them. krr_nerf and krr_position, small_rocks maps 1-2,
# seeds 0-9 (twice the units of the other no-progress pilots, for power); it pairs with the perception spec's runs of the same (site, map, seed) units.
# Tune set only, so it chooses, it does not report.
name: field_evidence_pilot
description: >
  The perception profile with the field-evidence floor (3 m, cost 6, share 0.1),
  krr_nerf and krr_position, small_rocks maps 1-2, seeds 0-9.
out: docs/results/experiment_field_evidence_pilot
methods: [krr_nerf, krr_position]
seeds: 10
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_field_evidence_params.yaml
timeout_s: 1800
record: none
workers: 2
