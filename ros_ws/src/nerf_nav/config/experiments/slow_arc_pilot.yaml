# A pilot of the arc selector's slower arcs on the tune set: the perception profile plus
# slow_arc_tiers 2 (perception_slow_arc_params.yaml), for krr_nerf and its position-only
# control on maps 1 and 2 of small_rocks, seeds 0-4. In the perception spec the runs that
# time out there stand at a field edge with every 17.5 m arc lethal. It pairs with the
# perception spec's runs of the same (site, map, seed) units (nerf_nav/experiment/compare.py);
# tune set only, so it chooses, it does not report.
name: slow_arc_pilot
description: >
  slow_arc_tiers 2 (fans at 1.75 and 0.875 m/s when none is admissible at 3.5 m/s) on top
  of the perception profile, krr_nerf and krr_position, small_rocks maps 1-2, 5 seeds;
  compared with the perception spec's runs on the same units.
out: docs/results/experiment_slow_arc_pilot
methods: [krr_nerf, krr_position]
seeds: 5
maps:
  seeds: [1, 2]
  preset: default
  threads: 1
sites:
  tune: [small_rocks]
  report: []
params: ros_ws/src/nerf_nav/config/experiments/perception_slow_arc_params.yaml
timeout_s: 1800
record: none
workers: 2
