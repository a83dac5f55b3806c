env:
  _target_: eeslam.world.load.plan_world
  name: env2
  plan: env2
  resolution_m: 0.05
  margin_m: 0.25
  start: null
  start_clearance_m: 0.2
  seed: 0
  calibration:
    mc_view_range_m: 3.5
    mc_target_coverage: 0.985
sim:
  _target_: eeslam.sim.simulator.SimConfig
  v_max_m_s: 0.22
  w_max_rad_s: 2.84
  dt_s: 0.2
  robot_radius_m: 0.105
  n_beams: 360
  range_min_m: 0.12
  range_max_m: 3.5
  range_noise_std_m: 0.01
  odom_alpha1: 0.005
  odom_alpha2: 0.0005
  odom_alpha3: 0.002
  odom_alpha4: 0.0005
  collision_rule: footprint
  collision_min_range_m: 0.12
slam:
  _target_: eeslam.slam.oracle.OracleSlam
  mapping:
    _target_: eeslam.slam.mapping.LogOddsConfig
    p_hit: 0.7
    p_miss: 0.4
    logodds_min: -4.0
    logodds_max: 4.0
    occupied_thresh: 0.65
    free_thresh: 0.196
    insert_no_return: true
    no_return_range_m: null
  pose_std_m: 0.01
  yaw_std_rad: 0.01
agent:
  _target_: eeslam.agents.goal.policy.GoalDdpgPolicy
  name: ddpg_bee_goal
  method: OursGoal
  checkpoint: pkg://eeslam/checkpoints/ddpg_bee_goal/policy.pt
  explore_threshold: 0.95
  exploit_done_threshold: 0.99
  exploit_max_steps: 1000
  trainer: eeslam.training.run.train
  algorithm: eeslam.agents.ddpg_algorithm.build
  obs:
    _target_: eeslam.env.observation.ObsConfig
    n_scan: 180
    map_crop_cells: 64
    map_crop_resolution_m: 0.1
    unknown_value: 0.5
    too_close: blocked
    map_channels:
    - free
    - occupied
    - unknown
    - frontier
    - visited
    global_cells: 16
    extras:
    - completeness
    - phase
    phase_threshold: 0.95
  train:
    total_env_steps: 60000
    num_envs: 8
    updates_per_env_step: 1.0
    learning_starts: 1000
    checkpoint_every_steps: 10000
    eval_every_steps: 10000
    wall_time_s: 6000
    collision_window: 100
    max_episode_steps: 1500
    worlds:
      fixed_share: 0.5
      area_m2:
      - 20
      - 150
    random_start_clearance_m: 0.3
    map_done_threshold: null
    plateau_steps: null
    plateau_min_gain: 0.01
    log_every_updates: 200
    progress: true
    resume: true
    ship_dir: null
    collector: worker
    device: auto
    validation:
    - _target_: eeslam.world.load.file_world
      name: tb3_world
      path: ../shared/data/turtlebot3_worlds/geometry/turtlebot3_world.geometry.json
    - _target_: eeslam.world.load.file_world
      name: tb3_house
      path: ../shared/data/turtlebot3_worlds/geometry/turtlebot3_house.geometry.json
    - _target_: eeslam.world.load.file_world
      name: tb3_dqn_stage4
      path: ../shared/data/turtlebot3_worlds/geometry/turtlebot3_dqn_stage4.geometry.json
    - _target_: eeslam.world.load.file_world
      name: houseexpo_1451
      path: ../shared/data/houseexpo_sample/house_expo_room_1451.json
    eval_max_steps: 3000
    eval_done_threshold: 0.95
    eval_collision_penalty: 0.5
    buffer_size: 100000
    noise:
      sigma: 0.3
      theta: 0.15
      dt: 1.0
    preset: null
    ddpg:
      actor_lr: 0.0001
      critic_lr: 0.001
      critic_l2: 0.0
      gamma: 0.98
      tau: 0.005
      actor_preact_l2: 0.001
      batch_size: 64
      fused_adam: true
      twin_critic: true
      policy_delay: 2
      target_noise_std: 0.2
      target_noise_clip: 0.5
      net:
        n_scan: 180
        n_action: 2
        map_cells: 64
        map_pool: 4
        map_pool_mode: max
        conv_kernels:
        - 4
        - 2
        conv_channels:
        - 16
        - 32
        map_features: 64
        hidden: 256
  goal:
    decision_steps: 10
    goal_min_m: 0.5
    goal_max_m: 4.0
    replan_period_s: 1.0
    costmap:
      lethal_radius_m: 0.2
      inflation_radius_m: 0.6
      cost_scaling: 6.0
      inflation_weight: 6.0
      unknown_cost: 2.0
    move_base:
      rotate_to_goal_yaw: false
      dwa:
        xy_goal_tolerance_m: 0.2
reward:
  name: bee
  _target_: eeslam.env.reward.BeeReward
  alpha: 100.0
  beta: 1.0
  gamma: 1.0
  alpha_exploit: null
  beta_exploit: null
  gamma_exploit: null
  r_mapdone: 0.1
  r_crash: -0.1
  map_done_threshold: 0.95
  explore_threshold: 0.95
  shaping_until: 0.96
  tau: 0.5
  rho: 0.5
  dis_min_m: 0.3
  exclude_recent_steps: 10
  heading_source: action
  w_max_rad_s: 2.84
  tolerance_beams: 0
  too_close: blocked
seed: 1
run_dir: /work/runs/goal_s1
experiment: train
method: OursGoal
validation_worlds:
- _target_: eeslam.world.load.file_world
  name: tb3_world
  path: ../shared/data/turtlebot3_worlds/geometry/turtlebot3_world.geometry.json
- _target_: eeslam.world.load.file_world
  name: tb3_house
  path: ../shared/data/turtlebot3_worlds/geometry/turtlebot3_house.geometry.json
- _target_: eeslam.world.load.file_world
  name: tb3_dqn_stage4
  path: ../shared/data/turtlebot3_worlds/geometry/turtlebot3_dqn_stage4.geometry.json
- _target_: eeslam.world.load.file_world
  name: houseexpo_1451
  path: ../shared/data/houseexpo_sample/house_expo_room_1451.json
