# The paper's "small rocks" scenario (docs/method.md section 8): a field of 0.1-0.2 m rocks
# (passable, but each contact counts as a collision and costs) between start and goal.
# Map frame: x east, y north [m]. Schema: docs/sim.md.
name: small_rocks
description: >
  Lunar plain, start and goal 345 m apart on y = 150; a 65 m x 110 m field of small
  rocks (0.1-0.2 m, passable but costly) straddles the straight route halfway.
terrain_seed: 11
seed: 0
region: {x_min: 0.0, y_min: 0.0, x_max: 600.0, y_max: 300.0}
start: {x: 127.5, y: 150.0, yaw_rad: 0.0}
goal: {x: 472.5, y: 150.0}
goal_tolerance_m: 10.0
terrain:
  resolution_m: 0.25
  coarse_resolution_m: 2.0
  fine_margin_m: 40.0
  coarse_margin_m: 600.0
  relief_rms_m: 2.5
  relief_max_wavelength_m: 400.0
  hurst: 0.8
  detail_rms_m: 0.01
  albedo_mean: 0.32
  albedo_variation: 0.04
  rock_height_ratio: 0.6
craters:
  density_per_km2: 600.0
  min_diameter_m: 2.0
  max_diameter_m: 60.0
  sfd_exponent: 2.0
  depth_ratio: 0.12
  rim_height_ratio: 0.03
  keep_out_m: 15.0
rock_fields:
  - name: small_rock_field
    polygon: [[272, 98], [318, 92], [336, 130], [333, 176], [312, 208], [280, 204], [266, 160], [270, 124]]
    density_per_m2: 1.0
    diameter_m: [0.1, 0.2]
background_rocks: {density_per_m2: 0.003, diameter_m: [0.05, 0.18]}
rock_keep_out_m: 3.0
sun: {azimuth_deg: 120.0, elevation_deg: 12.0, irradiance: 3.2, ambient: 0.04}
