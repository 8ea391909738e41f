# The held-out confirmation of the perception profile (perception_params.yaml, unchanged
# since the perception spec ran): the report sites only, on the full spec's map builds
# and seeds, for the NeRF method and its position-only control. Every unit pairs twice:
# krr_nerf against krr_position under the profile (the NeRF's contribution), and each
# method against the full spec's run of the same unit (the profile against the shipped
# defaults). Its decision rule was committed with this file, before any run
# (docs/planning.md, "Held-out confirmation of the perception profile"). 300 runs, more
# than one sitting on 2 cores: run it in pieces and commit the summaries as they come:
#   scripts/run_experiment.py --spec perception_heldout --resume-committed --scenarios SITE --map-seeds K
#   scripts/run_experiment.py --spec perception_heldout --collect
name: perception_heldout
description: >
  The perception profile on the held-out generated_102_medium and generated_101_small,
  three seeded NeRF maps each (the full spec's builds), krr_nerf and krr_position on
  25 paired seeds.
out: docs/results/experiment_perception_heldout
methods: [krr_nerf, krr_position]
seeds: 25
maps:
  seeds: [0, 1, 2]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 102, rocks: medium}
    - {generate: 101, rocks: small}
params: ros_ws/src/nerf_nav/config/experiments/perception_params.yaml
timeout_s: 1800
record: none
workers: 2
