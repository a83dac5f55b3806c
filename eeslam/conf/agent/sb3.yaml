# A Stable-Baselines3 model (eeslam.sb3.policy.Sb3Policy), e.g. one trained by
#   python examples/train_sb3.py --algo td3 --steps 50000 --out results/sb3/td3.zip
# and evaluated with `eeslam-run agent=sb3 agent.path=results/sb3/td3.zip` (table row SB3).
# Needs the sb3 extra: pip install 'eeslam[sb3]'.
_target_: eeslam.sb3.policy.Sb3Policy
name: sb3
method: SB3
path: ???                      # the model zip (required)
algo: auto                     # ppo | sac | td3 | ddpg | a2c; auto: read from the zip
deterministic: true
obs:                           # the observation the registered env ids give (ObsConfig defaults)
  _target_: eeslam.env.observation.ObsConfig
  n_scan: 180
  map_crop_cells: 64
  map_crop_resolution_m: 0.1
  unknown_value: 0.5
