# A re-run of some of the full spec's earliest runs with the code its last pieces ran:
# generated_102_medium map 0 ran as the full spec's second piece, before the commits that
# changed runtime code between the pieces (frame 0's subscriber gate by name, the CPU
# accounting, options off by default). Lockstep runs are a function of code, scenario,
# seed and map, so if those commits did not change what a run drives, these runs repeat
# the committed ones exactly (read against them per site, map, method and seed).
name: full_recheck
description: >
  The full spec's generated_102_medium map 0 units for krr_nerf and krr_position,
  seeds 0-4, re-run with the current code.
out: docs/results/experiment_full_recheck
methods: [krr_nerf, krr_position]
seeds: 5
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 102, rocks: medium}
timeout_s: 900
record: none
workers: 2
