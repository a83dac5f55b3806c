# MC: scripted manual control (baselines.mc.policy.ManualControlPolicy; docs/ASSUMPTIONS.md "Baselines").
# Plans a coverage route from the ground-truth plan and drives it n_laps times at a constant speed.
# Defaults from the paper's own operator (Table 4: 0.109 / 0.097 / 0.066 m/s, mean 0.09 m/s;
# 1.14 / 0.50 / 0.72 m of path per m^2): one lap, closed unless the world's calibration opens it
# (docs/ASSUMPTIONS.md "MC: speed and laps", "Worlds v3"),
# its length per world set by the world's coverage calibration (conf/env/envK.yaml).
_target_: baselines.mc.policy.ManualControlPolicy
name: mc
method: MC
speed_m_s: 0.09                # "low and constant speed" (paper §4.2): the operator's mean speed
n_laps: 1                      # v1: 2 (a second lap); one closed lap keeps the reference map
costmap:
  lethal_radius_m: 0.2         # robot radius 0.105 m + clearance
  inflation_radius_m: 0.6
  cost_scaling: 6.0
  inflation_weight: 6.0
  unknown_cost: 1.0
coverage:                      # null: the world's `calibration:` block (conf/env/envK.yaml), else
                               # baselines.mc.coverage.CoverageConfig's default (2.5 m, 0.995, closed)
  view_range_m: null           # every explorable cell within this of a viewpoint (lidar 3.5 m);
                               # smaller: more viewpoints, a longer lap
  n_rays: 360
  candidate_spacing_m: 0.4
  target_coverage: null        # share of explorable cells the viewpoints must see; lower drops
                               # the costliest corners
  min_gain_cells: 4
  max_viewpoints: 200
  two_opt_rounds: 50
  return_to_start: null        # null: the world's, else true, a closed lap (its return closes a
                               # loop); false: open, shorter (docs "MC: speed and laps")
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
  prior_cost_m2: 2.5e-5        # motion prior (Cartographer's delta-cost weights): residual m^2 at a
                               # full window's offset; 0 reproduces the prior-less v1 matcher
