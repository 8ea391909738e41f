# Parameters of the simulator core (nerf_nav.sim.simulation.SimulationConfig), one per
# dataclass field; nested configs become dotted parameters (stereo.baseline_m). The
# defaults below equal the dataclass defaults; units are in the names. The rig's
# geometry (stereo.width .. stereo.pitch_down_rad) lives in rover.yaml, shared with
# stereo_costmap, so the two can never disagree. scenario_path, seed and lockstep are
# set per run by the launcher.
sim_node:
  ros__parameters:
    replan_period_s: 2.0          # sim time between sensor frames / planning cycles [s] (paper: 5)
    lockstep_timeout_s: 60.0      # wall time to wait for the command answering a frame [s]
    physics_dt_s: 0.05            # rover integration step [s]
    cost_cell_m: 1.0              # cell of the true-cost grid C* integrated along the path [m]
    stop_at_goal: true            # freeze the rover within goal_tolerance_m of the goal
    max_sim_time_s: 900.0         # sim-time budget, state "timeout" after it [s] (0 = none); 3x the paper's runs
    render_depth: true            # render the left z-depth with every frame
    shadow_map_size: 1024         # sun shadow map side [texels]
    shadow_max_distance_m: 40.0   # shadows computed up to this distance from the camera [m]
    rock_max_distance_m: 120.0    # rocks farther away are not drawn [m]
    stereo:                       # geometry: rover.yaml
      noise_std_dn: 2.0           # Gaussian image noise [8-bit DN]
      left_frame_id: stereo_left_optical
      right_frame_id: stereo_right_optical
    rover:
      max_speed_m_s: 3.5          # paper's arc speed [m/s]
      min_speed_m_s: -1.0         # reverse limit [m/s]
      max_yaw_rate_rad_s: 0.5     # [rad/s] (paper's arcs: +-0.3)
      clearance_m: 0.12           # rocks protruding more are untraversable [m]
      footprint_radius_m: 0.6     # rover footprint disk [m]
      attitude_baseline_m: 0.6    # half-distance of the terrain samples for pitch/roll [m]
      rock_contact_cost: 1.0      # true cost per passable-rock contact [cost*m]
