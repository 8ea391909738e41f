# A held-out run of the NeRF-spread field-evidence floor (perception_nerf_risk_params.yaml),
# outside its rule: the tune-set pilot (nerf_risk_pilot.yaml) missed the rule docs/planning.md
# states for it, so this is not the rule's held-out check but an exploratory run, started in a
# later round after the pilot's results were read, to measure what the pilot could not: whether
# the floor prevents the held-out stops. krr_nerf on map 0 of both held-out generated sites (the
# full spec's builds: the medium site on which a rock stopped krr_nerf where the map priced the
# field like its ring, and the small site on which it was boxed in inside the field), seeds 0-9;
# it pairs with the perception_heldout spec's krr_nerf and krr_position runs of the same units.
# No parameter was chosen on these sites, and this run chooses nothing.
name: nerf_risk_heldout
description: >
  The perception profile with the NeRF-spread field-evidence floor, krr_nerf, held-out
  generated_102_medium and generated_101_small map 0, seeds 0-9.
out: docs/results/experiment_nerf_risk_heldout
methods: [krr_nerf]
seeds: 10
maps:
  seeds: [0]
  preset: default
  threads: 1
sites:
  tune: []
  report:
    - {generate: 102, rocks: medium}
    - {generate: 101, rocks: small}
params: ros_ws/src/nerf_nav/config/experiments/perception_nerf_risk_params.yaml
timeout_s: 1800
record: none
workers: 2
