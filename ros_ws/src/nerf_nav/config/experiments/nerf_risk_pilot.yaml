# A pilot of the NeRF-spread field-evidence floor on the tune set
# (perception_nerf_risk_params.yaml: the field-evidence profile with the floor's lethal share
# predicted from the NeRF's 5 m roughness for every cell, field_evidence_model nerf_roughness).
# krr_nerf only (krr_position has no NeRF raster, so it cannot use it), small_rocks maps 1-2,
# seeds 0-9. It pairs with the perception spec's runs (krr_nerf and krr_position, no floor) and
# with the field_evidence_pilot's runs (the same floor read off each window) of the same units.
# Tune set only, so it chooses, it does not report. The rule for going held out is in
# docs/planning.md ("The stop risk spread by the NeRF"), committed with this file.
name: nerf_risk_pilot
description: >
  The perception profile with the field-evidence floor (3 m, cost 6, share 0.1) whose share
  is an isotonic function of the NeRF's 5 m roughness, krr_nerf, small_rocks maps 1-2, seeds 0-9.
out: docs/results/experiment_nerf_risk_pilot
methods: [krr_nerf]
seeds: 10
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_nerf_risk_params.yaml
timeout_s: 1800
record: none
workers: 2
