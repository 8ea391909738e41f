# A pilot of the pooled contrast term on the tune set: the perception profile with the
# contrast cost term pooled over 3 x 3 cells (perception_pooled_params.yaml), for krr_nerf
# on maps 1 and 2 of small_rocks, seeds 0-4. It pairs with the perception spec's runs of
# the same (site, map, seed) (nerf_nav/experiment/compare.py); tune set only, so it
# chooses, it does not report.
name: pooled_contrast_pilot
description: >
  contrast_window_cells 3 on top of the perception profile, krr_nerf, small_rocks maps 1-2,
  5 seeds; compared with the perception spec's krr_nerf runs on the same units.
out: docs/results/experiment_pooled_pilot
methods: [krr_nerf]
seeds: 5
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_pooled_params.yaml
timeout_s: 1800
record: none
workers: 2
