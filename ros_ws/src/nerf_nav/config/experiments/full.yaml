# The full experiment: 3 maps per site, 25 paired seeds. Hours of CPU: run it on a
# cluster (scripts/experiment.sh full --scheduler tcp://HOST:8786, docs/experiment.md).
# Schema: nerf_nav/experiment/spec.py.
name: full
description: >
  The default experiment's sites (tune: the shipped sites; report: two generated
  held-out sites), three seeded NeRF maps per site, every method on 25 paired seeds.
out: docs/results/experiment_full
methods: [none, krr_nerf, naive, krr_position, oracle]
seeds: 25
maps:
  seeds: [0, 1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks, medium_rocks]
  report:
    - {generate: 101, rocks: small}
    - {generate: 102, rocks: medium}
timeout_s: 900
record: none
workers: 2
