# The isotonic pilot's variant on a medium-rock site, where the gap is the reach rate, not
# the detour: krr_nerf_hazard with the isotonic shared model, beside the paper's krr_nerf and
# the position-only control krr_position, all under the perception profile
# (hazard_isotonic_params.yaml), on medium_rocks map 2 (the full spec's map 2 build), seeds
# 0-9. Tune set only, so it chooses, it does not report; its rule (docs/planning.md) was
# committed before it ran.
name: hazard_isotonic_medium_pilot
description: >
  krr_nerf_hazard with cost an isotonic function of the NeRF's 5 m roughness, against
  krr_nerf and krr_position, perception profile, medium_rocks map 2, seeds 0-9.
out: docs/results/experiment_hazard_isotonic_medium_pilot
methods: [krr_nerf, krr_nerf_hazard, krr_position]
seeds: 10
maps:
  seeds: [2]
  preset: default
  threads: 1
sites:
  tune: [medium_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/hazard_isotonic_params.yaml
timeout_s: 1800
record: none
workers: 2
