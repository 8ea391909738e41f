# A pilot of krr_nerf_hazard with the isotonic shared model, beside the paper's krr_nerf and the
# position-only control krr_position, all under the perception profile (hazard_isotonic_params.yaml),
# on small_rocks map 0, seeds 0-9. The isotonic model sees the field only through stereo's cost, so
# it runs with the profile, whose contrast term is what makes stereo see a small-rock field.
# Tune set only, so it chooses, it does not report.
name: hazard_isotonic_pilot
description: >
  krr_nerf_hazard with cost an isotonic function of the NeRF's 5 m roughness, against
  krr_nerf and krr_position, perception profile, small_rocks map 0, seeds 0-9.
out: docs/results/experiment_hazard_isotonic_pilot
methods: [krr_nerf, krr_nerf_hazard, krr_position]
seeds: 10
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/hazard_isotonic_params.yaml
timeout_s: 1800
record: none
workers: 2
