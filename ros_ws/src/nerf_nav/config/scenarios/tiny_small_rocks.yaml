# Small, fast scenario for the CI version of the experiment: the tiny site (same
# terrain_seed, start, goal and field outline as tiny.yaml) with small rocks (0.1-0.2 m,
# passable but costly) instead of medium ones. Map frame: x east, y north [m]. Schema: docs/sim.md.
name: tiny_small_rocks
description: >
  CI experiment site: start (25, 40), goal (95, 40); a 16 m x 36 m field of
  0.1-0.2 m rocks (passable, each contact a collision) across the straight route.
terrain_seed: 5
seed: 0
region: {x_min: 0.0, y_min: 0.0, x_max: 120.0, y_max: 80.0}
start: {x: 25.0, y: 40.0, yaw_rad: 0.0}
goal: {x: 95.0, y: 40.0}
goal_tolerance_m: 10.0
terrain:
  resolution_m: 0.25
  coarse_resolution_m: 2.0
  fine_margin_m: 30.0
  coarse_margin_m: 300.0
  relief_rms_m: 1.0
  relief_max_wavelength_m: 150.0
  hurst: 0.8
  detail_rms_m: 0.01
  albedo_mean: 0.32
  albedo_variation: 0.04
  rock_height_ratio: 0.6
craters:
  density_per_km2: 600.0
  min_diameter_m: 2.0
  max_diameter_m: 20.0
  sfd_exponent: 2.0
  depth_ratio: 0.12
  rim_height_ratio: 0.03
  keep_out_m: 8.0
rock_fields:
  - name: small_rock_field
    polygon: [[53, 22], [66, 23], [68, 40], [66, 58], [54, 57], [52, 40]]
    density_per_m2: 1.0
    diameter_m: [0.1, 0.2]
background_rocks: {density_per_m2: 0.003, diameter_m: [0.05, 0.18]}
rock_keep_out_m: 3.0
sun: {azimuth_deg: 120.0, elevation_deg: 12.0, irradiance: 3.2, ambient: 0.04}
