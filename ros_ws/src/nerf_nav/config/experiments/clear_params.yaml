# Parameter overrides of the `clear_pilot` experiment (config/experiments/clear_pilot.yaml):
# the shipped defaults plus the global planner's clear-around-the-rover recovery
# (docs/planning.md "Clear-around-the-rover recovery").
global_planner:
  ros__parameters:
    # a frame with no path is planned again with the lethal cells within 5 m of the rover at 9.9
    clear_radius_m: 5.0
    clear_cost: 9.9
