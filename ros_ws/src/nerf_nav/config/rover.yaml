# The rover's description shared by every node that needs it (`/**` = all nodes;
# a node ignores what it does not declare). Stands in for the robot description
# and /tf_static of a full ROS install (tf2 is not on PyPI).
/**:
  ros__parameters:
    # Cost of an untraversable cell; the float cost <-> OccupancyGrid 0..100 scale
    # of every costmap topic (planning/occupancy.py) [cost units].
    lethal_cost: 10.0
    # Stereo rig (nerf_nav.sim.camera.StereoRig): sim_node renders with it,
    # stereo_costmap projects points with its mount.
    stereo:
      width: 320                  # [px] (paper: 720)
      height: 240                 # [px] (paper: 480)
      hfov_deg: 70.0              # horizontal field of view [deg]
      baseline_m: 1.0             # paper's rig: 1 m
      mount_x_m: 0.4              # rig centre ahead of base_link [m]
      mount_height_m: 1.5         # optical centres above the ground [m]
      pitch_down_rad: 0.25        # optical axes pitched down [rad] (~14 deg)
