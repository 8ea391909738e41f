# A pilot of the global planner's clear-around-the-rover recovery on the tune set: the full
# spec's shipped defaults plus clear_radius_m 5 (clear_params.yaml), krr_nerf and
# krr_position on small_rocks maps 1-2 (map 2 holds the full spec's one run whose goal was
# declared unreachable), 25 seeds: the full spec's units, so each run pairs with the full
# spec's run of the same site, map, method and seed. Tune set only: it chooses, it does
# not report.
name: clear_pilot
description: >
  The shipped defaults with clear_radius_m 5 (the lethal cells near a shut-in rover
  cleared for the frame's plan), krr_nerf and krr_position, small_rocks maps 1-2, seeds 0-24.
out: docs/results/experiment_clear_pilot
methods: [krr_nerf, krr_position]
seeds: 25
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/clear_params.yaml
timeout_s: 900
record: none
workers: 2
