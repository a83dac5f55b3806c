# MC: scripted manual control (baselines.mc.policy.ManualControlPolicy; docs/ASSUMPTIONS.md "Baselines").
# Plans a coverage route from the ground-truth plan and drives it n_laps times at a constant speed.
_target_: baselines.mc.policy.ManualControlPolicy
name: mc
method: MC
speed_m_s: 0.1                 # "low and constant speed" (paper §4.2); our choice
n_laps: 2                      # second lap = "repeated traversals" for loop closure
costmap:
  lethal_radius_m: 0.2         # robot radius 0.105 m + clearance
  inflation_radius_m: 0.6
  cost_scaling: 6.0
  inflation_weight: 6.0
  unknown_cost: 1.0
coverage:
  view_range_m: 2.5            # every explorable cell within this of a viewpoint (lidar 3.5 m)
  n_rays: 360
  candidate_spacing_m: 0.4
  target_coverage: 0.995
  min_gain_cells: 4
  max_viewpoints: 200
  two_opt_rounds: 50
follower:
  lookahead_m: 0.25
  turn_in_place_rad: 0.7
  yaw_gain: 2.5
  max_yaw_rate_rad_s: 1.0
  goal_tolerance_m: 0.12
  search_window: 12
localisation: known_map        # steer by the robot's place in the known plan (scan matched), not SLAM
localiser:
  window_m: 0.04               # search half-window around the dead-reckoned pose
  window_rad: 0.03
  n_steps: 5                   # candidates per axis
  n_points: 90                 # scan end points used
  truncate_m: 0.3              # likelihood-field truncation
