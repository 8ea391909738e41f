# The detail patch's tune-set pilot (detail_patch_pilot.yaml, maps 1-2) completed on medium_rocks map 0, so that
# the tune site is read over three patched maps like the held-out one. The same design: map 0 rebuilt with the
# patch (this host renders the capture again: the caveat of the pilot, another capture than the perception
# spec's map 0), krr_nerf and krr_position under the perception profile, seeds 0-9, paired with the perception
# spec's runs of the same site, map seed and seed (another build of the map: the comparison drops the map hash).
# Reading, fixed with this file before any run: the pilot's rule, on map 0 alone (krr_nerf reaches at least as
# many of the 10 units as in the perception spec, the 95 % interval of its mean true-cost difference there is
# not wholly above 0, and it reaches at least as many units as krr_position on the same patched map); and the
# site's reach over its three patched maps (both pilot specs read as one) against the >= 95 % target.
name: detail_patch_pilot_map0
description: >
  The perception profile on medium_rocks map 0 rebuilt with the NeRF's detail patch (0.2 m colour, 0.25 m
  elevation over the central 45 %), krr_nerf and krr_position, seeds 0-9.
out: docs/results/experiment_detail_patch_pilot_map0
methods: [krr_nerf, krr_position]
seeds: 10
maps:
  seeds: [0]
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
