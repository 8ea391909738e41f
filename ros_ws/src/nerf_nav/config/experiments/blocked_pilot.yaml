# A pilot of the global planner's no-progress recovery on the tune set: the perception
# profile plus the blocked way ahead (perception_blocked_params.yaml), for krr_nerf and its
# position-only control on maps 1 and 2 of small_rocks, seeds 0-9. In the perception spec
# most runs that time out there dither in front of a field edge for hundreds of seconds
# while the global plan keeps leading into it. It pairs with the perception spec's runs of
# the same (site, map, seed) units (nerf_nav/experiment/compare.py); tune set only, so it
# chooses, it does not report.
name: blocked_pilot
description: >
  progress_timeout_s 40 (the way ahead blocked for the planner) on top of the perception
  profile, krr_nerf and krr_position, small_rocks maps 1-2, 10 seeds; compared with the
  perception spec's runs on the same units.
out: docs/results/experiment_blocked_pilot
methods: [krr_nerf, krr_position]
seeds: 10
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_blocked_params.yaml
timeout_s: 1800
record: none
workers: 2
