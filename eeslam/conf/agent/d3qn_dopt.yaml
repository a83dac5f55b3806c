# DDS: dueling double DQN + prioritised replay + D-optimality reward (Placed & Castellanos 2020).
# Evaluation loads `checkpoint`. The shipped checkpoint was trained with
#   eeslam-train agent=d3qn_dopt env=env2 slam=graph seed=0 agent.train.export_dir=results/checkpoints/d3qn_dopt
# (graph SLAM: the oracle's covariance is constant, which makes the D-opt reward constant).
# Every constant and its source: docs/ASSUMPTIONS.md "Baselines".
_target_: baselines.d3qn.policy.D3QNPolicy
name: d3qn_dopt
method: DDS
checkpoint: results/checkpoints/d3qn_dopt/policy.pt
epsilon: 0.0
trainer: baselines.d3qn.train.train
train:
  total_steps: 20000               # the wall-time box below ends the shipped run first
  wall_time_limit_s: 840.0        # time box of the shipped run (one core)
  max_episode_steps: 1000         # the paper's episode bound C
  start_yaw_noise_std_rad: 3.14159  # random start heading in training (our choice; eval: none)
  buffer_size: 20000
  batch_size: 64
  gamma: 0.99
  learning_rate: 5.0e-4
  learning_starts: 500
  train_frequency: 1
  target_update_interval: 500     # hard target-network copy (steps)
  epsilon_start: 1.0
  epsilon_end: 0.05
  epsilon_decay_steps: 8000
  per_alpha: 0.6                  # Schaul et al. 2016 proportional variant
  per_beta_start: 0.4
  per_beta_steps: 20000           # beta -> 1 linearly over these steps
  grad_clip_norm: 10.0
  checkpoint_every_steps: 2000
  resume: true
  export_dir: null
  model:
    n_scan: 36                    # 180 obs beams min-pooled to 36 sectors of 10 degrees
    hidden: [256, 256]
    # (v m/s, omega rad/s): forward, left, right; 0.3 m/s is clipped to the Burger's 0.22 m/s
    actions_m_s_rad_s: [[0.3, 0.0], [0.05, 0.3], [0.05, -0.3]]
  reward:
    _target_: baselines.d3qn.reward.DOptimalityReward
    eta: 0.01
    collision_reward: -100.0
    eig_floor: 1.0e-12
