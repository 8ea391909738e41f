# The perception experiment: the default spec's sites with the see-at-range options on
# (perception_params.yaml), for the baseline, the NeRF method, its position-only control
# and the oracle. Three seeded NeRF maps per site and 10 paired seeds: about 480 runs, more
# than one sitting on 2 cores. Run it in pieces and commit the summaries as they come:
#   scripts/run_experiment.py --spec perception --resume-committed [--scenarios ...] [--map-seeds ...]
#   scripts/run_experiment.py --spec perception --collect     # runs.csv + tables of what is there
# Schema: nerf_nav/experiment/spec.py; docs/experiment.md.
name: perception
description: >
  The contrast layer, the contrast+step lethal rule, the sensor-limited speed and capped
  observed cost (perception_params.yaml, chosen on medium_rocks krr_nerf runs: the tune
  set) on both medium-rock sites and both small-rock sites; generated sites are the
  report set. Three seeded NeRF maps per site, 10 paired seeds.
out: docs/results/experiment_perception
methods: [none, krr_nerf, krr_position, oracle]
seeds: 10
maps:
  seeds: [0, 1, 2]
  preset: default
  threads: 1
sites:
  tune: [medium_rocks, small_rocks]
  report:
    - {generate: 102, rocks: medium}
    - {generate: 101, rocks: small}
params: ros_ws/src/nerf_nav/config/experiments/perception_params.yaml
timeout_s: 1800
record: none
workers: 2
