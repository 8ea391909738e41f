# Global A* planner (nerf_nav.planning.astar.AStarConfig); defaults mirror the dataclass.
global_planner:
  ros__parameters:
    # neighbourhood: 4 (paper) or 8 [count]
    connectivity: 4
    # cost per metre of driving on a zero-cost cell [cost units per m]
    base_cost: 0.25
    # cells with cost >= this are impassable [cost units]
    lethal_cost: 10.0
    # cost of an unknown (NaN) cell [cost units]
    unknown_cost: 1.0
    # treat unknown (NaN) cells as impassable instead of unknown_cost [-]
    unknown_impassable: false
    # 'grid' (Manhattan for 4-, octile for 8-connectivity; tightest admissible) or 'euclidean' (paper)
    heuristic: grid
    # multiplier of the admissible heuristic [-]; <= 1 keeps A* optimal
    heuristic_scale: 1.0
    # the output path is thinned to waypoints about this far apart [m]
    waypoint_spacing_m: 2.0
    # search budget: give up (NoPathFoundError) after this many expansions; 0 = unlimited [count]
    max_expansions: 0
