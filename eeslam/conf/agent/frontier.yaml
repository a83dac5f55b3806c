# FD: frontier exploration with explore_lite's semantics (baselines.frontier.policy.FrontierExplorer).
# explore_lite launch-file values: potential_scale 3.0, gain_scale 1.0, min_frontier_size 0.75 m,
# planner_frequency 0.33 Hz, progress_timeout 30 s (docs/ASSUMPTIONS.md "Baselines").
_target_: baselines.frontier.policy.FrontierExplorer
name: frontier
method: FD
potential_scale: 3.0
gain_scale: 1.0
min_frontier_size_m: 0.75
distance_times_resolution: false   # true = explore_lite's extra "* resolution" on the distance
planner_frequency_hz: 0.33
path_replan_period_s: 1.0          # move_base global re-planning period (our choice)
progress_timeout_s: 30.0
blacklist_radius_m: 0.25           # explore_lite: 5 cells at 0.05 m
goal_snap_m: 0.5                   # goal = reachable cell nearest the frontier centroid, within this
initial_spin_s: 12.0               # turn on the spot while no free cell is known, then stop
costmap:
  lethal_radius_m: 0.2             # robot radius 0.105 m + clearance
  inflation_radius_m: 0.6
  cost_scaling: 6.0
  inflation_weight: 6.0
  unknown_cost: 2.0                # A* may cross unknown cells (navfn allow_unknown), at 2x cost
follower:
  speed_m_s: 0.22
  lookahead_m: 0.3
  turn_in_place_rad: 0.7
  yaw_gain: 2.5
  max_yaw_rate_rad_s: 1.5
  slow_down: true
  slow_dist_m: 0.45
  stop_dist_m: 0.18
  min_speed_fraction: 0.3
  goal_tolerance_m: 0.15
  search_window: 12
