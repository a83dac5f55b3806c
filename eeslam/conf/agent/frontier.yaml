# FD: explore_lite + move_base, TurtleBot3 Burger configuration (baselines.frontier.policy.FrontierExplorer;
# docs/ASSUMPTIONS.md "FD = explore_lite + move_base").
# explore_lite explore.launch: potential_scale 3.0, gain_scale 1.0, min_frontier_size 0.75 m,
# planner_frequency 0.33 Hz, progress_timeout 30 s; cost = frontierCost exactly (with its
# resolution factor on the distance).
_target_: baselines.frontier.policy.FrontierExplorer
name: frontier
method: FD
potential_scale: 3.0
gain_scale: 1.0
min_frontier_size_m: 0.75
planner_frequency_hz: 0.33
path_replan_period_s: 1.0          # global re-planning period (our choice; TB3 move_base: 5 Hz)
progress_timeout_s: 30.0
blacklist_radius_m: 0.25           # explore_lite: 5 cells at 0.05 m
goal_snap_m: 0.5                   # goal = reachable cell nearest the frontier centroid, within this
goal_yaw_rad: 0.0                  # explore_lite sends orientation w = 1 (yaw 0)
initial_spin_s: 12.0               # turn on the spot while no free cell is known, then stop
costmap:                           # global planner's inflated costmap (ours)
  lethal_radius_m: 0.2             # robot radius 0.105 m + clearance
  inflation_radius_m: 0.6
  cost_scaling: 6.0
  inflation_weight: 6.0
  unknown_cost: 2.0                # A* may cross unknown cells (navfn allow_unknown), at 2x cost
move_base:                         # turtlebot3_navigation/param/move_base_params.yaml
  controller_patience_s: 15.0
  oscillation_timeout_s: 10.0
  oscillation_distance_m: 0.2
  max_recoveries: 2                # move_base's default list: two rotate recoveries
  recovery_yaw_rate_rad_s: 1.0     # rotate_recovery max_rotational_vel
  rotate_to_goal_yaw: true
  search_window: 12
dwa:                               # turtlebot3_navigation/param/dwa_local_planner_params_burger.yaml
  max_vel_x: 0.22
  min_vel_x: 0.0                   # Burger: -0.22; the env's action has no reverse
  min_vel_trans: 0.11
  max_vel_theta: 2.75
  min_vel_theta: 1.37
  acc_lim_x: 2.5
  acc_lim_theta: 3.2
  sim_time_s: 1.5
  vx_samples: 20
  vth_samples: 40
  n_sim_points: 10
  path_distance_bias: 32.0
  goal_distance_bias: 20.0
  occdist_scale: 0.02
  forward_point_distance_m: 0.325
  xy_goal_tolerance_m: 0.05
  yaw_goal_tolerance_rad: 0.17
  inscribed_radius_m: 0.105
  footprint_padding_m: 0.1         # ours: keeps DWA out of the global planner's 0.2 m lethal band
  inflation_radius_m: 1.0          # costmap_common_params_burger.yaml
  cost_scaling: 3.0
  local_window_m: 1.5              # 3 m x 3 m rolling local costmap
