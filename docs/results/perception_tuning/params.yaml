# The overrides of this tuning sweep (the perception profile before max_observed_cost)
stereo_costmap:
  ros__parameters:
    w_contrast: 6.0
    contrast_lethal: 0.15
arc_selector:
  ros__parameters:
    sensor_period_s: 2.0
