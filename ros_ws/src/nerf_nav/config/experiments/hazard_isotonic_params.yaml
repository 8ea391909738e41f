# Parameter overrides of the `hazard_isotonic_pilot` experiment (config/experiments/hazard_isotonic_pilot.yaml):
# the perception profile (perception_params.yaml: stereo's contrast term and fused lethal rule, the
# seen-clear speed cap, capped observed cost) with method krr_nerf_hazard's shared model isotonic in the
# NeRF's 5 m roughness (planning/global_costmap.py, docs/planning.md "An isotonic cost of the NeRF's
# roughness"). Only krr_nerf_hazard reads shared_model.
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
