# A third pilot of the global planner's no-progress recovery on the tune set: the blocked
# pilot (blocked_pilot.yaml), whose remaining failures moved from one gap of a field edge
# to the next one beside it, plus the stall-lethal option: the capped cells near the stall
# become walls (perception_stall_params.yaml), seeds 0-4 of the same units. It pairs with
# the perception spec's and the blocked pilot's runs of the same (site, map, seed) units;
# tune set only, so it chooses, it does not report.
name: stall_pilot
description: >
  The blocked pilot with stall_lethal_radius_m 20 (capped cells near a stall lethal),
  krr_nerf and krr_position, small_rocks maps 1-2, seeds 0-4.
out: docs/results/experiment_stall_pilot
methods: [krr_nerf, krr_position]
seeds: 5
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_stall_params.yaml
timeout_s: 1800
record: none
workers: 2
