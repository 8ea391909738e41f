"""Planning cores of nerf-nav (method.md sections 4-7, 9): no rclpy, numpy in, dataclasses out.

Modules:
    grid            Grid2D: cost raster + pose (the container every stage passes).
    occupancy       float cost <-> nav_msgs/OccupancyGrid int8 mapping.
    stereo_costmap  stereo pair -> local costmap (SGBM, plane-fit slope/roughness/step).
    arcs            constant-curvature arc fan scoring and selection (AutoNav).
    clusters        unsupervised terrain clusters of a top-down render.
    krr             linear-kernel ridge regression (primal closed form).
    global_costmap  local-to-global update per cluster (the paper's contribution).
    astar           A* global planner (numba) + replanning hysteresis.
    synthetic       small synthetic terrain/stereo renderer for tests, benchmarks, figures.

See docs/planning.md for every formula and unit.
"""
