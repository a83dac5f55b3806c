# OursGoal — a hierarchical variant of the paper's agent, NOT the paper's method (issue #17,
# item 6; docs/ASSUMPTIONS.md "Hierarchical variant"): the same DDPG (TD3 settings of ddpg_bee)
# and the same BEE reward R = alpha r1 + beta r2 + gamma r3 per control step, but the actor's
# action is a goal (distance, bearing from the pose estimate) every `goal.decision_steps`
# control steps; a global planner on the inflated SLAM map and move_base (the Burger's DWA, as
# FD) drive to it. One training "env step" is one goal. Its own table row (method OursGoal).
defaults:
  - ddpg_bee
  - _self_

_target_: eeslam.agents.goal.policy.GoalDdpgPolicy
name: ddpg_bee_goal
method: OursGoal
checkpoint: pkg://eeslam/checkpoints/ddpg_bee_goal/policy.pt
obs:                           # state v2 (issue #17 item 2): layers, a global view, extras
  too_close: blocked
  map_channels: [free, occupied, unknown, frontier, visited]
  global_cells: 16
  extras: [completeness, phase]
goal:                          # eeslam.agents.goal.driver.GoalConfig
  decision_steps: 10           # a new goal every 2 s (or on arrival / abort)
  goal_min_m: 0.5
  goal_max_m: 4.0
  replan_period_s: 1.0
  costmap:                     # FD's global costmap (conf/agent/frontier.yaml)
    lethal_radius_m: 0.2
    inflation_radius_m: 0.6
    cost_scaling: 6.0
    inflation_weight: 6.0
    unknown_cost: 2.0
  move_base:                   # FD's move_base, without its turn to explore_lite's yaw 0
    rotate_to_goal_yaw: false
    dwa:
      xy_goal_tolerance_m: 0.2 # a goal is a place to look from, not a pose to dock at
train:
  total_env_steps: 60000       # goals (≈ 6e5 control steps at most)
  num_envs: 8
  updates_per_env_step: 1.0    # one update per goal (a goal is 10 control steps)
  learning_starts: 1000
  checkpoint_every_steps: 10000
  eval_every_steps: 10000
  max_episode_steps: 1500      # control steps (300 s): a 150 m² plan takes FD about 250 s
  worlds: {fixed_share: 0.5, area_m2: [20, 150]}
  buffer_size: 100000
  noise:
    sigma: 0.3                 # OU in goal units: neighbouring goals keep a heading
  ddpg:
    gamma: 0.98                # per goal of 2 s: a 100 s horizon (0.998 per control step)
    net:
      map_pool_mode: max
