# A pilot on the tune set: the pooled-contrast pilot (pooled_contrast_pilot.yaml) with the
# prior's calibration quantile raised from 0.95 to 0.975 (perception_pooled_prior_params.yaml),
# which gives unseen terrain at least the price it had without pooling. It tests whether the pooled
# pilot's rover drove into the field because unseen ground got cheaper. krr_nerf on maps 1
# and 2 of small_rocks, seeds 0-4, paired with the pooled pilot and the perception spec on
# the same (site, map, seed) units; tune set only, so it chooses, it does not report.
name: pooled_prior_pilot
description: >
  prior_calibration_quantile 0.975 on top of the pooled-contrast pilot, krr_nerf, small_rocks
  maps 1-2, 5 seeds; compared with the pooled-contrast pilot's and the perception spec's runs.
out: docs/results/experiment_pooled_prior_pilot
methods: [krr_nerf]
seeds: 5
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_pooled_prior_params.yaml
timeout_s: 1800
record: none
workers: 2
