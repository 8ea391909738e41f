# The default experiment: what scripts/experiment.sh runs with no argument.
# Sized to finish in <= 90 min on 2 cores from a fresh clone (set-up, 4 map builds,
# 160 lockstep runs, 2 at a time); docs/experiment.md. Schema: nerf_nav/experiment/spec.py.
name: default
description: >
  Both shipped sites (the planning parameters were chosen on them: the tune set) and two
  generated held-out sites nobody tuned on (the report set), one seeded NeRF map each,
  every method on 8 paired seeds.
out: docs/results/experiment
methods: [none, krr_nerf, naive, krr_position, oracle]
seeds: 8
maps:
  seeds: [0]        # one map per site, training seed 0: data/maps/<site>_seed0.nerfmap
  preset: default
  threads: 1        # torch threads per build (one build per single-threaded worker)
sites:
  tune: [small_rocks, medium_rocks]
  report:
    - {generate: 101, rocks: small}
    - {generate: 102, rocks: medium}
timeout_s: 900
record: first_seed
workers: 2
