# Exploratory, outside any pilot's rule: does a field price that makes the detour win prevent the
# held-out medium-rock stops? The NeRF-spread stop-risk floor at 9 instead of 6
# (perception_field_price_params.yaml), krr_nerf on generated_102_medium map 0, seeds 0-9: the units
# where a rock stopped krr_nerf most. It pairs unit by unit with nerf_risk_heldout (the same floor at
# 6) and perception_heldout (no floor). Written before any of its runs; it chooses nothing.
name: field_price_map0
description: >
  The NeRF-spread stop-risk floor at the break-even price (9 at full share), krr_nerf,
  held-out generated_102_medium map 0, seeds 0-9.
out: docs/results/experiment_field_price_map0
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
params: ros_ws/src/nerf_nav/config/experiments/perception_field_price_params.yaml
timeout_s: 1800
record: none
workers: 2
