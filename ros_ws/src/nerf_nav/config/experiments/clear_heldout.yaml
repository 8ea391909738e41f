# The held-out check of the clear-around-the-rover recovery (clear_params.yaml, chosen
# before any run: clear_radius_m 5, clear_cost 9.9), on the report site whose full-spec
# map 0 holds two runs whose goal was declared unreachable (krr_position, seeds 19 and
# 21): the full spec's units of generated_102_medium map 0 for krr_position, 25 seeds,
# each paired with the full spec's run of the same unit (krr_nerf, with no declared-
# unreachable goal there, was left out to fit the session's CPU).
name: clear_heldout
description: >
  The shipped defaults with clear_radius_m 5 on the held-out generated_102_medium map 0,
  krr_position, seeds 0-24.
out: docs/results/experiment_clear_heldout
methods: [krr_position]
seeds: 25
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 102, rocks: medium}
params: ros_ws/src/nerf_nav/config/experiments/clear_params.yaml
timeout_s: 900
record: none
workers: 2
