# The rock classifier with the mission's sun (the shipped rock_* defaults since the sun term: the
# fit of scripts/bench_rock_model.py on five training sites under 9.7-19.3 deg suns), closed loop on
# the units of rock_model_medium: krr_nerf and krr_position on the held-out generated_102_medium,
# map 0 (70a03869bfdeb5a3), seeds 0-9. The same parameter file as rock_model_medium; the classifier's
# weights are the code's defaults, so the two specs differ only in the fit (the earlier three-input
# fit there). Report set only, exploratory: nothing is chosen from it. Read, as fixed with this file
# before any run: the sun fit does no harm in closed loop on this site if, per method, it reaches
# the goal in at least as many units as rock_model_medium and its mean true-cost difference against
# rock_model_medium has a 95 % interval not wholly above 0.
name: rock_model_sun_medium
description: >
  The rock classifier with the sun term, krr_nerf and krr_position, held-out
  generated_102_medium map 0, seeds 0-9.
out: docs/results/experiment_rock_model_sun_medium
methods: [krr_nerf, krr_position]
seeds: 10
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 102, rocks: medium}
params: ros_ws/src/nerf_nav/config/experiments/perception_rock_model_params.yaml
timeout_s: 1800
record: none
workers: 2
