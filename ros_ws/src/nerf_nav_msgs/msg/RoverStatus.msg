# State of the simulated rover and of the run, published by sim_node once per
# sensor frame (lockstep) or once per replan period (real time). Frame: map (REP-103).

std_msgs/Header header          # stamp: sim time of this status; frame_id: map
geometry_msgs/Pose pose         # rover base_link pose in map [m, quaternion]
float64 speed_m_s               # current forward speed [m/s]
float64 yaw_rate_rad_s          # current turn rate [rad/s]

float64 distance_m              # path length driven since start [m]
float64 true_cost               # sum of the simulator's true cell cost C* along the driven path [cost * m]
float64 perceived_cost          # sum of the local costmap cost under the rover along the driven path (paper's metric) [cost * m]
uint32 collisions               # rock collision events (entering a rock footprint counts once)
uint32 field_collisions         # of those, with rocks of a rock field (the rest: background rocks scattered everywhere)
uint32 frames                   # sensor frames published so far
uint32 commands                 # velocity commands received so far
uint32 command_timeouts         # lockstep frames that got no command within the timeout

float64 distance_to_goal_m      # planar distance from the rover to /goal_pose [m]; -1 if no goal yet
bool stuck                      # rover blocked (rock taller than clearance or no progress)
bool goal_reached               # rover within goal_tolerance_m of the goal

# Overall state: one of the constants below.
uint8 state
uint8 STATE_WAITING = 0         # no goal yet or graph not ready
uint8 STATE_DRIVING = 1
uint8 STATE_GOAL_REACHED = 2
uint8 STATE_STUCK = 3
uint8 STATE_TIMEOUT = 4         # sim-time budget exhausted
uint8 STATE_REJECTED_GOAL = 5   # the goal was non-finite or outside the map: the run ends, the rover never drives
string message                  # human-readable detail of the state (why stuck, which timeout)
