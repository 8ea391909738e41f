# A pilot of the fused lethal rule chosen on the tune sites by scripts/bench_lethal_rule.py
# (perception_lethal_rule_params.yaml: fused_step_ratio 0.5), on the units of the
# no-progress pilots: krr_nerf and krr_position, small_rocks maps 1-2, seeds 0-4. Fewer
# false lethal marks should mean fewer stalls at a passable field's edge. It pairs with the
# perception spec's runs of the same (site, map, seed) units; tune set only, so it
# chooses, it does not report.
name: lethal_rule_pilot
description: >
  The perception profile with fused_step_ratio 0.5 (the lethal rule chosen on the tune
  sites), krr_nerf and krr_position, small_rocks maps 1-2, seeds 0-4.
out: docs/results/experiment_lethal_rule_pilot
methods: [krr_nerf, krr_position]
seeds: 5
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_lethal_rule_params.yaml
timeout_s: 1800
record: none
workers: 2
