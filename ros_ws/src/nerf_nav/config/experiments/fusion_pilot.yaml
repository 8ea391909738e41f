# A pilot of observation fusion on the tune set: the perception profile plus the running
# mean of repeated views of a cell (perception_fusion_params.yaml), for krr_nerf on map 0 of
# both tune sites, seeds 0-7. It pairs with the perception spec's runs of the same
# (site, map, seed) (nerf_nav/experiment/compare.py); tune set only, so it chooses, it does
# not report.
name: fusion_pilot
description: >
  observation_fusion mean on top of the perception profile, krr_nerf, tune sites, map 0,
  8 seeds; compared with the perception spec's krr_nerf runs on the same units.
out: docs/results/experiment_fusion_pilot
methods: [krr_nerf]
seeds: 8
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: [medium_rocks, small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_fusion_params.yaml
timeout_s: 1800
record: none
workers: 2
