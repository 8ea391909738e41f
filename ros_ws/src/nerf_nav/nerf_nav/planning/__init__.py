"""Planning cores of nerf-nav (docs/method.md sections 4-7, 9): no rclpy, numpy in, dataclasses out.

Modules:
    grid            Grid2D: cost raster + pose (the container every stage passes).
    occupancy       float cost <-> nav_msgs/OccupancyGrid int8 mapping.
    stereo_costmap  stereo pair -> local costmap (SGBM, plane-fit slope/roughness/step).
    arcs            constant-curvature arc fan scoring and selection (AutoNav).
    clusters        unsupervised terrain clusters of a top-down render.
    krr             linear-kernel ridge regression (primal closed form).
    global_costmap  local-to-global update per cluster (the paper's contribution).
    astar           A* global planner (numba) + the hysteresis rule.
    replanner       the global planner's policy: rate limit, hysteresis, unreachable goals.
    arc_cycle       the arc selector's per-frame policy: inflation, fallback map, command.
    costmap_updater the updater's start-up, NeRF answer checks, backoff and clusters.
    camera_mount    the stereo camera's mount on the rover (optical -> base_link).
    inflation       lethal-cell growth by the footprint plus the cost halo.
    hazard_features NeRF roughness / relief / texture features for the hazard regression.

See docs/planning.md for every formula and unit.
"""
