# The control of the exploratory nerf_risk_heldout run: the field-evidence profile
# (perception_field_evidence_params.yaml: the window floor, each window's share read off its own
# observed cells) for krr_nerf on the same units, map 0 of both held-out generated sites, seeds
# 0-9. nerf_risk_heldout differs from it only in where the floor's share comes from (the NeRF's
# 5 m roughness), so the two paired unit by unit measure the NeRF's part of that floor. Written
# and run after nerf_risk_heldout's first results were read; exploratory, it chooses nothing.
name: field_evidence_map0
description: >
  The field-evidence profile (the window floor), krr_nerf, held-out generated_102_medium and
  generated_101_small map 0, seeds 0-9: the control of nerf_risk_heldout.
out: docs/results/experiment_field_evidence_map0
methods: [krr_nerf]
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
params: ros_ws/src/nerf_nav/config/experiments/perception_field_evidence_params.yaml
timeout_s: 1800
record: none
workers: 2
