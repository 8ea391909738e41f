# The held-out check of the NeRF's detail patch (detail_patch_pilot.yaml): generated_102_medium map 0, the
# held-out medium map where the perception profile's krr_nerf was stopped by a rock most, rebuilt with the patch
# from the same capture and training seed as the perception_heldout spec's map 0 (only the model differs).
# krr_nerf and krr_position under the perception profile, 25 paired seeds. Pairs with the perception_heldout
# spec's runs of the same site, map seed and seed (another build of the map: the comparison drops the map hash).
# Reading, fixed with this file before any run: the patch carries over if krr_nerf reaches significantly more
# units than on the plain map (McNemar p < 0.05); the NeRF gets the credit only if krr_nerf also reaches more
# units than krr_position on the same patched map.
name: detail_patch_heldout
description: >
  The perception profile on generated_102_medium's map 0 rebuilt with the NeRF's detail patch (0.2 m colour,
  0.25 m elevation over the central 45 %), krr_nerf and krr_position, 25 seeds.
out: docs/results/experiment_detail_patch_heldout
methods: [krr_nerf, krr_position]
seeds: 25
maps:
  seeds: [0]
  preset: default
  threads: 1
  detail_fraction: 0.45
sites:
  tune: []
  report:
    - {generate: 102, rocks: medium}
params: ros_ws/src/nerf_nav/config/experiments/perception_params.yaml
timeout_s: 1800
record: none
workers: 2
