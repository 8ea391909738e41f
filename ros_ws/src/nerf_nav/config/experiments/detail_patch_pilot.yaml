# A pilot of the NeRF's detail patch (maps.detail_fraction 0.45: one finer colour level, 0.2 m, and one finer
# elevation level, 0.25 m, over the region's central 45 % where the low capture rings look). Its map of
# generated_102_medium (same capture and training seed as that site's map 0) raised the capture-band-matched
# field AUC of the NeRF's 5 m relief from 0.81 to 0.87, the rule for taking it closed loop, while its 5 m
# roughness fell (0.80 to 0.74) and its held-out PSNR and SSIM fell a little. Tune set only: medium_rocks maps 1-2
# (the perception spec's captures and training seeds, another model), krr_nerf and krr_position under the
# perception profile, seeds 0-9. Pairs with the perception spec's runs of the same site, map seed and seed
# (another build of the map: the comparison drops the map hash from the pairing).
# Rule, fixed with this file before any run: krr_nerf reaches at least as many of the 20 units as in the
# perception spec (17), the 95 % interval of its mean true-cost difference there is not wholly above 0, and it
# reaches at least as many units as krr_position on the same detail maps.
name: detail_patch_pilot
description: >
  The perception profile on NeRF maps with a detail patch (0.2 m colour, 0.25 m elevation over the central
  45 %), krr_nerf and krr_position, medium_rocks maps 1-2, seeds 0-9.
out: docs/results/experiment_detail_patch_pilot
methods: [krr_nerf, krr_position]
seeds: 10
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
  detail_fraction: 0.45
sites:
  tune: [medium_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_params.yaml
timeout_s: 1800
record: none
workers: 2
