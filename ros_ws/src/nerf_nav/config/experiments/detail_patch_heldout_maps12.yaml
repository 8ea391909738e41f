# The detail patch's held-out check on the other two maps of generated_102_medium (maps 1 and 2, rebuilt with
# the patch from the same capture and training seeds as the perception_heldout spec's maps 1 and 2; only the
# model differs), so that the site is read over three maps with detail_patch_heldout's map 0.
# krr_nerf and krr_position under the perception profile, 12 paired seeds per map (0-11: what one sitting on
# 2 cores allows beside its map builds). Pairs with perception_heldout's runs of the same site, map seed and
# seed (another build of each map: the comparison drops the map hash).
# Reading, fixed with this file before any run: the patch carries over to these maps if krr_nerf reaches
# significantly more units than on the plain maps, pooled over maps 1-2 (McNemar p < 0.05); the NeRF gets the
# credit only if krr_nerf also reaches more units than krr_position on the same patched maps. Whatever the
# reading, the site's reach over its three patched maps is reported against the >= 95 % target.
name: detail_patch_heldout_maps12
description: >
  The perception profile on generated_102_medium's maps 1 and 2 rebuilt with the NeRF's detail patch (0.2 m
  colour, 0.25 m elevation over the central 45 %), krr_nerf and krr_position, 12 seeds per map.
out: docs/results/experiment_detail_patch_heldout_maps12
methods: [krr_nerf, krr_position]
seeds: 12
maps:
  seeds: [1, 2]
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
