# Parameter overrides of the `hazard_extend_pilot` experiment (config/experiments/hazard_extend_pilot.yaml):
# hazard_isotonic_params.yaml (the perception profile with krr_nerf_hazard's isotonic shared model in the
# NeRF's 5 m roughness) with one change: ground rougher than any the rover has seen costs what the roughest
# seen ground cost (isotonic_beyond_support: extend) instead of the calibrated prior (docs/planning.md,
# "An isotonic cost of the NeRF's roughness"). Only krr_nerf_hazard reads the shared-model keys.
stereo_costmap:
  ros__parameters:
    w_contrast: 6.0
    contrast_lethal: 0.15
arc_selector:
  ros__parameters:
    sensor_period_s: 2.0
costmap_updater:
  ros__parameters:
    max_observed_cost: 9.9
    shared_model: isotonic
    isotonic_beyond_support: extend
