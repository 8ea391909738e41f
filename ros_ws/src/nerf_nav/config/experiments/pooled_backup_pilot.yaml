# A pilot of the arc selector's back-up recovery on the tune set: the pooled-contrast
# pilot (pooled_contrast_pilot.yaml, whose two failures spun in place inside the field)
# with backup_distance_m 4 (perception_pooled_backup_params.yaml), for krr_nerf on maps 1
# and 2 of small_rocks, seeds 0-4. It pairs with the pooled-contrast pilot and the
# perception spec on the same (site, map, seed) units (nerf_nav/experiment/compare.py);
# tune set only, so it chooses, it does not report.
name: pooled_backup_pilot
description: >
  backup_distance_m 4 on top of the pooled-contrast pilot, krr_nerf, small_rocks maps 1-2,
  5 seeds; compared with the pooled-contrast pilot's and the perception spec's runs.
out: docs/results/experiment_pooled_backup_pilot
methods: [krr_nerf]
seeds: 5
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_pooled_backup_params.yaml
timeout_s: 1800
record: none
workers: 2
