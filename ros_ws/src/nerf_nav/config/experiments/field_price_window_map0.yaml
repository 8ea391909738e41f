# The control of the exploratory field_price_map0 run: the window floor at the same price (9 at full
# share; perception_field_price_window_params.yaml), each window's share read off its own observed
# cells, krr_nerf on the same units (generated_102_medium map 0, seeds 0-9). It pairs with
# field_price_map0 (the NeRF's part) and field_evidence_map0 (the same floor at 6: the price's part).
# Written before any of its runs; it chooses nothing.
name: field_price_window_map0
description: >
  The window floor at the break-even price (9 at full share), krr_nerf, held-out
  generated_102_medium map 0, seeds 0-9: the control of field_price_map0.
out: docs/results/experiment_field_price_window_map0
methods: [krr_nerf]
seeds: 10
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 102, rocks: medium}
params: ros_ws/src/nerf_nav/config/experiments/perception_field_price_window_params.yaml
timeout_s: 1800
record: none
workers: 2
