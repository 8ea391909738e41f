# The quick experiment (CI: tests/system/test_experiment_quick.py): the two tiny sites,
# baseline vs NeRF replanning, three paired seeds, 1 s cycles (tests/system/tiny_cycle.yaml),
# on a 2-worker LocalCluster. Schema: nerf_nav/experiment/spec.py.
name: quick
description: >
  The tiny medium-rocks (tiny) and small-rocks (tiny_small_rocks) sites with their
  unseeded tiny-preset maps; tiny_cycle.yaml was chosen on them, so both are tune sites.
out: docs/results/experiment_quick
methods: [none, krr_nerf]
seeds: [0, 1, 2]
maps:
  seeds: [null]     # the unseeded map data/maps/<site>.nerfmap
  preset: tiny
sites:
  tune: [tiny, tiny_small_rocks]
params: tests/system/tiny_cycle.yaml
timeout_s: 600
record: all       # every run's bag: the test reads each for its terminal status
workers: 2
