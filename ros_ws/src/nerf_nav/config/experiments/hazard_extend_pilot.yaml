# A pilot of krr_nerf_hazard's isotonic model extended beyond its support (hazard_extend_params.yaml:
# ground rougher than any seen costs what the roughest seen ground cost, not the calibrated prior),
# under the perception profile, on small_rocks map 0, seeds 0-9. Only the variant runs: it is read
# against the isotonic pilot's krr_nerf and krr_position runs (same profile, map build and seeds;
# docs/planning.md). Tune set only, so it chooses, it does not report.
name: hazard_extend_pilot
description: >
  krr_nerf_hazard, isotonic in the NeRF's 5 m roughness and extended beyond the seen roughness,
  perception profile, small_rocks map 0, seeds 0-9; read against the isotonic pilot.
out: docs/results/experiment_hazard_extend_pilot
methods: [krr_nerf_hazard]
seeds: 10
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/hazard_extend_params.yaml
timeout_s: 1800
record: none
workers: 2
