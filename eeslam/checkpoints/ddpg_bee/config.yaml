env:
  _target_: eeslam.world.load.plan_world
  name: env2
  plan: env2
  resolution_m: 0.05
  margin_m: 0.25
  start: null
  start_clearance_m: 0.2
  seed: 0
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
  _target_: eeslam.agents.policy.DdpgPolicy
  name: ddpg_bee
  method: Ours
  checkpoint: results/checkpoints/ddpg_bee/policy.pt
  explore_threshold: 0.95
  exploit_done_threshold: 0.99
  exploit_max_steps: 1000
  trainer: eeslam.agents.train.train
  obs:
    _target_: eeslam.env.observation.ObsConfig
    n_scan: 180
    map_crop_cells: 64
    map_crop_resolution_m: 0.1
    unknown_value: 0.5
  train:
    total_env_steps: 1000000
    wall_time_s: null
    num_envs: 4
    updates_per_step: 1
    learning_starts: 2000
    buffer_size: 2000000
    checkpoint_every_steps: 100000
    collision_window: 100
    noise_sigma: 0.15
    noise_theta: 0.15
    noise_dt: 1.0
    log_every_updates: 200
    progress: false
    max_episode_steps: 1000
    map_done_threshold: null
    random_start_clearance_m: 0.3
    resume: true
    ship_dir: results/checkpoints/ddpg_bee
    preset: null
    ddpg:
      actor_lr: 0.0001
      critic_lr: 0.001
      critic_l2: 0.0
      gamma: 0.99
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
        conv_kernels:
        - 4
        - 2
        conv_channels:
        - 16
        - 32
        map_features: 64
        hidden: 256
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
seed: 0
run_dir: results/train/ddpg_bee/v10_seed0
experiment: train
method: Ours
