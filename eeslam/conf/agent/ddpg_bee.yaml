# Ours: DDPG (Lillicrap et al. 2016) + the BEE reward (Zhao & Hwang 2024, §3, Table 2).
# Evaluation loads `checkpoint` (eeslam.agents.policy.DdpgPolicy); `eeslam-train agent=ddpg_bee
# env=env2` runs `trainer` with the `train` node. Choices: docs/ASSUMPTIONS.md "DDPG agent and BEE reward".
_target_: eeslam.agents.policy.DdpgPolicy
name: ddpg_bee
method: Ours
checkpoint: pkg://eeslam/checkpoints/ddpg_bee/policy.pt
explore_threshold: 0.95        # exploration phase ends at this completeness (§3.2.1's 95 %)
exploit_done_threshold: 0.99   # exploitation phase ends the run at this completeness ...
exploit_max_steps: 1000        # ... or after this many control steps in that phase (C = 1000)
trainer: eeslam.training.run.train
algorithm: eeslam.agents.ddpg_algorithm.build
obs:                           # the observation the network was trained on (Eq. 20)
  _target_: eeslam.env.observation.ObsConfig
  n_scan: 180
  map_crop_cells: 64
  map_crop_resolution_m: 0.1
  unknown_value: 0.5
  too_close: open              # v10 was trained with too-close beams reading 1 (open); blocked: 0
  map_channels: []             # []: one map channel (v10); [free, occupied, unknown, frontier,
                               # visited]: binary layers (eeslam/env/map_layers.py, issue #17)
  global_cells: 0              # > 0: a g x g max-pooled global view (needs map_channels)
  extras: []                   # [completeness, phase]: scalars in the state
  phase_threshold: 0.95        # the "phase" extra turns 1 at this completeness
train:                         # shared knobs: eeslam.training.knobs.TrainKnobs
  total_env_steps: 6000000     # Table 2: T = 6e6 time steps
  num_envs: 16                 # BatchActiveSlamEnv copies stepped together
  updates_per_env_step: 0.0625 # update-to-data ratio: one update per vector step of 16, so that
                               # T = 6e6 fits 85 min (3.75e5 updates; docs/ASSUMPTIONS.md, issue #16)
  learning_starts: 2000        # env steps of uniform random actions first
  checkpoint_every_steps: 100000  # exact-resume checkpoint (holds the replay, ~1.75 GB / 1e6)
  eval_every_steps: 200000     # deterministic validation on validation_worlds (conf/train.yaml)
  wall_time_s: null            # time box of one call (s); null: none
  collision_window: 100        # episodes per collision-rate window (Fig. 7)
  max_episode_steps: 1000      # §4.1.2: an episode ends on collision or after 1000 steps (C)
  worlds: null                 # per-episode training worlds: null = cfg.env every episode; or
                               # {fixed_share: 0.5, area_m2: [20, 150]}: cfg.env with that share,
                               # else a new generated plan (eeslam.world.sampler)
  random_start_clearance_m: 0.3  # each episode starts at a random explorable cell this far from
                               # obstacles, random yaw (ours; null: the world's start every time)
  map_done_threshold: null     # training episodes do not end on map completion
  plateau_steps: null          # no plateau stop rule in training
  plateau_min_gain: 0.01
  log_every_updates: 200
  progress: true
  resume: true                 # continue from <run dir>/checkpoint.pt when it exists
  ship_dir: null               # copy policy.pt, config, logs and curves here at the end
  collector: worker            # inline | worker (envs stepped in a forked process beside the learner)
  device: auto
  validation: ${oc.select:validation_worlds,[]}  # conf/train.yaml
  eval_max_steps: 3000
  eval_done_threshold: 0.95
  eval_collision_penalty: 0.5
  buffer_size: 2000000         # replay capacity: a 2e6-step run evicts nothing (paper: not
                               # given; Lillicrap et al.: 10^6); ~3.5 GB when full
  noise:                       # OU exploration noise
    sigma: 0.15                # Table 2
    theta: 0.15                # Lillicrap et al.
    dt: 1.0                    # one control step
  # The shipped run DEVIATES from Table 2 (docs/ASSUMPTIONS.md, "DDPG agent and BEE reward"):
  # Lillicrap's learning-rate order, tau 0.005, no critic L2, a pre-activation penalty, and TD3's
  # clipped double-Q, delayed actor and target smoothing (Fujimoto et al. 2018). Table 2's
  # values: agent.train.preset=table2 (eeslam.agents.ddpg.TABLE2, written over the node below).
  preset: null
  ddpg:
    actor_lr: 1.0e-4           # Lillicrap et al. (Table 2: 1e-3)
    critic_lr: 1.0e-3          # Lillicrap et al. (Table 2: 1e-4)
    critic_l2: 0.0             # Fujimoto et al. 2018 drop it (Table 2: 1e-2 as Adam weight_decay)
    gamma: 0.99
    tau: 0.005                 # Fujimoto et al. 2018 (Table 2: 0.001)
    actor_preact_l2: 1.0e-3    # lambda_z mean(z^2) on the head pre-activations (not in the paper)
    batch_size: 64
    fused_adam: true
    twin_critic: true          # TD3 clipped double-Q (two Q heads, shared encoder); false: DDPG
    policy_delay: 2            # TD3: actor + target updates every 2nd critic update; 1: DDPG
    target_noise_std: 0.2      # TD3 target policy smoothing (normalised action units); 0: DDPG
    target_noise_clip: 0.5
    net:
      n_scan: 180
      n_action: 2
      map_cells: 64
      map_pool: 4              # 64x64 crop at 0.1 m -> 16x16 at 0.4 m
      map_pool_mode: mean      # mean (v10) | max (map layers: a one-cell wall survives pooling)
      conv_kernels: [4, 2]
      conv_channels: [16, 32]
      map_features: 64
      hidden: 256
